// make_vehicle: validation messages and scalar casts.

#include <catch2/catch.hpp>

#include <string>
#include <utility>

#include <tiltctl/dynamics.hpp>

namespace {

bool vehicle_test_contains(const char* haystack, const char* needle) {
  return std::string(haystack).find(needle) != std::string::npos;
}

std::array<tiltctl::RotorSpec<double>, 2> vehicle_test_rotors() {
  std::array<tiltctl::RotorSpec<double>, 2> r{};
  r[0] = tiltctl::rotor_from_arm(0.0, 0.3, 0.0, 1).value();
  r[1] = tiltctl::rotor_from_arm(3.141592653589793, 0.3, 0.0, -1).value();
  return r;
}

}  // namespace

TEST_CASE("make_vehicle says what to fix", "[dynamics]") {
  const Eigen::Matrix3d J = Eigen::Vector3d(0.03, 0.03, 0.05).asDiagonal();
  auto rotors = vehicle_test_rotors();
  REQUIRE(tiltctl::make_vehicle(1.5, J, rotors).ok());

  const auto m = tiltctl::make_vehicle(0.0, J, rotors);
  CHECK(m.status() == tiltctl::Status::InvalidArgument);
  CHECK(vehicle_test_contains(m.message(),
                              "make_vehicle: mass = 0 kg is outside [0.001, 10000] kg"));

  Eigen::Matrix3d Jbad = J;
  Jbad(2, 2) = -1.0;
  CHECK(vehicle_test_contains(tiltctl::make_vehicle(1.5, Jbad, rotors).message(),
                              "not positive definite"));
  Jbad = J;
  Jbad(0, 1) = 0.01;
  CHECK(vehicle_test_contains(tiltctl::make_vehicle(1.5, Jbad, rotors).message(),
                              "not symmetric"));

  auto r2 = rotors;
  tiltctl::add_tilt_joint(r2[1], tiltctl::TiltJoint<double>::about(Eigen::Vector3d::Zero(), -0.5, 0.5));
  const auto zero_axis = tiltctl::make_vehicle(1.5, J, r2);
  CHECK_FALSE(zero_axis.ok());
  CHECK(vehicle_test_contains(zero_axis.message(), "rotor 2, tilt joint 1: axis (0, 0, 0) has zero length"));

  r2 = rotors;
  tiltctl::add_tilt_joint(r2[0], tiltctl::TiltJoint<double>::about(Eigen::Vector3d::UnitX(), 0.6, -0.6));
  const auto swapped = tiltctl::make_vehicle(1.5, J, r2);
  CHECK(vehicle_test_contains(swapped.message(), "rotor 1, tilt joint 1: limits min = 0.6 > max = -0.6"));

  r2 = rotors;
  r2[1].sigma = 0;
  CHECK(vehicle_test_contains(tiltctl::make_vehicle(1.5, J, r2).message(), "rotor 2: sigma = 0"));
  r2 = rotors;
  r2[0].coefficients.k_f = 0.0;
  CHECK(vehicle_test_contains(tiltctl::make_vehicle(1.5, J, r2).message(), "rotor 1: k_f = 0"));
  r2 = rotors;
  r2[0].coefficients.omega_max = -1.0;
  CHECK(vehicle_test_contains(tiltctl::make_vehicle(1.5, J, r2).message(), "speed limits"));
  r2 = rotors;
  r2[0].coefficients.tau_up = 0.0;
  CHECK(vehicle_test_contains(tiltctl::make_vehicle(1.5, J, r2).message(), "tau_up = 0"));
  r2 = rotors;
  r2[0].R_mount(0, 0) = 2.0;
  CHECK(vehicle_test_contains(tiltctl::make_vehicle(1.5, J, r2).message(), "R_mount is not a rotation"));
  r2 = rotors;
  auto joint = tiltctl::TiltJoint<double>::about(Eigen::Vector3d(0, 2, 0), -0.5, 0.5);
  joint.servo = tiltctl::ServoModel<double>::second_order(5.36, 0.0);
  tiltctl::add_tilt_joint(r2[0], joint);
  CHECK(vehicle_test_contains(tiltctl::make_vehicle(1.5, J, r2).message(), "second-order servo"));
  joint.servo = tiltctl::ServoModel<double>::first_order(0.05);
  joint.gain = 0.0;
  r2 = rotors;
  tiltctl::add_tilt_joint(r2[0], joint);
  CHECK(vehicle_test_contains(tiltctl::make_vehicle(1.5, J, r2).message(), "coupling gain = 0"));
  // A valid joint axis of any length is normalised.
  joint.gain = 1.0;
  r2 = rotors;
  tiltctl::add_tilt_joint(r2[0], joint);
  const auto ok = tiltctl::make_vehicle(1.5, J, r2);
  REQUIRE(ok.ok());
  CHECK((ok.value().rotors[0].joints[0].axis - Eigen::Vector3d::UnitY()).norm() < 1e-15);
  // At most two joints.
  CHECK(tiltctl::add_tilt_joint(r2[0], joint));
  CHECK_FALSE(tiltctl::add_tilt_joint(r2[0], joint));
  CHECK(r2[0].num_joints == 2);
}

TEMPLATE_TEST_CASE("vehicles build in float and double", "[dynamics]", float, double) {
  const auto v = tiltctl::make_dual_axis_quad<TestType>();
  REQUIRE(v.ok());
  const auto vd = tiltctl::make_dual_axis_quad<double>().value().template cast<TestType>();
  for (std::size_t i = 0; i < 4; ++i) {
    CHECK((v.value().rotors[i].position - vd.rotors[i].position).norm() < TestType(1e-6));
  }
  CHECK((v.value().J_inv * v.value().J - Eigen::Matrix<TestType, 3, 3>::Identity())
            .cwiseAbs()
            .maxCoeff() < TestType(1e-5));
}

TEST_CASE("make_vehicle refuses physically meaningless values, with the range",
          "[dynamics]") {
  const Eigen::Matrix3d J = Eigen::Vector3d(0.03, 0.04, 0.05).asDiagonal();
  const auto rotors = vehicle_test_rotors();
  REQUIRE(tiltctl::make_vehicle(1.5, J, rotors).ok());
  const auto says = [](const tiltctl::Result<tiltctl::Vehicle<double, 2>>& v, const char* what) {
    INFO(v.message());
    CHECK(v.status() == tiltctl::Status::InvalidArgument);
    CHECK(vehicle_test_contains(v.message(), what));
  };
  says(tiltctl::make_vehicle(1e-300, J, rotors), "mass = 1e-300 kg is outside [0.001, 10000] kg");
  says(tiltctl::make_vehicle(1e308, J, rotors), "mass = 1e+308 kg is outside [0.001, 10000] kg");
  CHECK(tiltctl::make_vehicle(1e-3, J, rotors).ok());  // the ends of the range are accepted
  CHECK(tiltctl::make_vehicle(1e4, J, rotors).ok());
  says(tiltctl::make_vehicle(1.5, J, rotors, 1e3), "gravity = 1000 m/s^2 is outside [0, 100]");
  CHECK(tiltctl::make_vehicle(1.5, J, rotors, 0.0).ok());  // zero gravity is a place

  // The triangle inequality on the principal moments. A rigid body's moments are
  // J1 = sum m (y^2 + z^2) etc., so J1 + J2 - J3 = 2 sum m z^2 >= 0: a flat body (z = 0) meets
  // it with equality, a thin rod along x has J1 ~ 0 and J2 = J3.
  const Eigen::Matrix3d flat = Eigen::Vector3d(0.02, 0.03, 0.05).asDiagonal();
  CHECK(tiltctl::make_vehicle(1.5, flat, rotors).ok());
  const Eigen::Matrix3d rod = Eigen::Vector3d(1e-6, 0.05, 0.05).asDiagonal();
  CHECK(tiltctl::make_vehicle(1.5, rod, rotors).ok());
  const Eigen::Matrix3d bad = Eigen::Vector3d(0.01, 0.01, 0.05).asDiagonal();
  says(tiltctl::make_vehicle(1.5, bad, rotors),
       "principal moments 0.01, 0.01, 0.05 kg m^2, which violate the triangle inequality");
  // Rotated into the body frame, the same moments are still refused.
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  says(tiltctl::make_vehicle(1.5, Eigen::Matrix3d(R * bad * R.transpose()), rotors),
       "which violate the triangle inequality");
  CHECK(tiltctl::make_vehicle(1.5, Eigen::Matrix3d(R * flat * R.transpose()), rotors).ok());
  says(tiltctl::make_vehicle(1.5, Eigen::Matrix3d(1e-12 * Eigen::Matrix3d::Identity()), rotors),
       "each must be in [1e-09, 100000] kg m^2");

  // Rotors: two at one point, one far away, k_m = 0, tilt limits beyond pi or empty.
  auto r2 = rotors;
  r2[1].position = r2[0].position;
  says(tiltctl::make_vehicle(1.5, J, r2),
       "rotor 2: position is 0 m from rotor 1's; two rotors must be at least 0.001 m apart");
  r2 = rotors;
  r2[1].position = r2[0].position + Eigen::Vector3d(0, 0, 0.05);  // coaxial, 5 cm apart
  CHECK(tiltctl::make_vehicle(1.5, J, r2).ok());
  r2 = rotors;
  r2[1].position *= 1e6;
  says(tiltctl::make_vehicle(1.5, J, r2),
       "rotor 2: position is 300000 m from the CG; at most 100 m");
  r2 = rotors;
  r2[0].coefficients.k_m = 0.0;
  says(tiltctl::make_vehicle(1.5, J, r2), "rotor 1: k_m = 0 must be > 0 [N m s^2]");
  for (const auto& lim : {std::pair<double, double>{-0.5, 1e6}, {-3.2, 0.5}, {0.3, 0.3}}) {
    r2 = rotors;
    tiltctl::add_tilt_joint(r2[0], tiltctl::TiltJoint<double>::about(Eigen::Vector3d::UnitX(),
                                                                     lim.first, lim.second));
    says(tiltctl::make_vehicle(1.5, J, r2), "rotor 1, tilt joint 1: limits [");
    says(tiltctl::make_vehicle(1.5, J, r2), "rad must satisfy -pi <= min < max <= pi");
  }
  r2 = rotors;
  tiltctl::add_tilt_joint(r2[0], tiltctl::TiltJoint<double>::about(
                                     Eigen::Vector3d::UnitX(), -tiltctl::kTiltLimitMax,
                                     tiltctl::kTiltLimitMax));
  CHECK(tiltctl::make_vehicle(1.5, J, r2).ok());
}
