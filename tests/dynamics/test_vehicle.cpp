// Vehicle description: builders, validation messages, the five example vehicles, scalar casts.

#include <catch2/catch.hpp>

#include <string>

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

TEST_CASE("rotor_from_arm is the thesis form d = (L cos g, L sin g, z), R0 = Rz(g)", "[dynamics]") {
  const double g = 0.7, L = 0.3, z = -0.05;
  const auto r = tiltctl::rotor_from_arm(g, L, z, -1);
  REQUIRE(r.ok());
  CHECK(r.value().position.isApprox(Eigen::Vector3d(L * std::cos(g), L * std::sin(g), z), 1e-15));
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(g, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  CHECK((r.value().R_mount - Rz).cwiseAbs().maxCoeff() < 1e-15);
  CHECK(r.value().sigma == -1);
  CHECK_FALSE(tiltctl::rotor_from_arm(0.0, -0.1, 0.0, 1).ok());
}

TEST_CASE("rotor_from_axis builds a mount frame whose z is the axis and x the arm", "[dynamics]") {
  const Eigen::Vector3d p(0.2, 0.1, 0.05), a(0.1, -0.2, 2.0);
  const auto r = tiltctl::rotor_from_axis(p, a, 1);
  REQUIRE(r.ok());
  const Eigen::Matrix3d& R0 = r.value().R_mount;
  CHECK((R0.transpose() * R0 - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-15);
  CHECK(R0.determinant() == Approx(1.0).margin(1e-15));
  CHECK((R0.col(2) - a.normalized()).norm() < 1e-15);
  CHECK(R0.col(0).dot(p) > 0.0);
  CHECK(std::abs(R0.col(0).dot(a)) < 1e-15);
  // A rotor on the CG, or above it, still gets a frame.
  CHECK(tiltctl::rotor_from_axis(Eigen::Vector3d::Zero().eval(), a, 1).ok());
  CHECK(tiltctl::rotor_from_axis(Eigen::Vector3d(0, 0, 0.1), Eigen::Vector3d(0, 0, 1), 1).ok());
  const auto bad = tiltctl::rotor_from_axis(p, Eigen::Vector3d::Zero().eval(), 1);
  CHECK_FALSE(bad.ok());
  CHECK(vehicle_test_contains(bad.message(), "rotor_from_axis: axis (0, 0, 0)"));
  CHECK(vehicle_test_contains(bad.message(), "non-zero length"));
}

TEST_CASE("make_vehicle says what to fix", "[dynamics]") {
  const Eigen::Matrix3d J = Eigen::Vector3d(0.03, 0.03, 0.05).asDiagonal();
  auto rotors = vehicle_test_rotors();
  REQUIRE(tiltctl::make_vehicle(1.5, J, rotors).ok());

  const auto m = tiltctl::make_vehicle(0.0, J, rotors);
  CHECK(m.status() == tiltctl::Status::InvalidArgument);
  CHECK(vehicle_test_contains(m.message(), "make_vehicle: mass = 0 must be > 0"));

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

TEST_CASE("the five vehicles of DESIGN.md build and have the documented structure", "[dynamics]") {
  const auto bi = tiltctl::make_thesis_bicopter();
  REQUIRE(bi.ok());
  CHECK(bi.value().num_tilt_joints() == 2);
  CHECK(bi.value().rotors[0].sigma == 1);
  CHECK(bi.value().rotors[1].sigma == -1);
  CHECK(bi.value().rotors[0].joints[0].q_min == 0.0);
  CHECK(bi.value().rotors[0].joints[0].q_max == Approx(35.0 * 3.141592653589793 / 180.0));
  CHECK(bi.value().rotors[0].joints[0].servo.kind == tiltctl::ServoKind::SecondOrder);
  CHECK(bi.value().rotors[0].position.y() == Approx(0.25));

  const auto ryll = tiltctl::make_ryll_quad();
  REQUIRE(ryll.ok());
  CHECK(ryll.value().num_tilt_joints() == 4);
  CHECK(ryll.value().rotors[1].position.isApprox(Eigen::Vector3d(0, 0.25, 0), 1e-12));

  const auto dual = tiltctl::make_dual_axis_quad();
  REQUIRE(dual.ok());
  CHECK(dual.value().num_tilt_joints() == 8);

  const auto tri = tiltctl::make_tail_tilt_tricopter();
  REQUIRE(tri.ok());
  CHECK(tri.value().num_tilt_joints() == 1);
  CHECK(tri.value().rotors[1].num_joints == 1);
  CHECK(tri.value().rotors[1].position.isApprox(Eigen::Vector3d(-0.25, 0, 0), 1e-12));

  const auto hexa = tiltctl::make_fixed_hexa();
  REQUIRE(hexa.ok());
  CHECK(hexa.value().num_tilt_joints() == 0);
  int sigma_sum = 0;
  for (const auto& r : hexa.value().rotors) sigma_sum += r.sigma;
  CHECK(sigma_sum == 0);

  tiltctl::ExampleVehicleParams<double> p;
  p.mass = -1.0;
  const auto bad = tiltctl::make_fixed_hexa(p);
  CHECK_FALSE(bad.ok());
  CHECK(vehicle_test_contains(bad.message(), "make_fixed_hexa: mass = -1"));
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
