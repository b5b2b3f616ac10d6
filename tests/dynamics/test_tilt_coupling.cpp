// Tilt actuators driving several joints (docs/model.md §2.7): actuator numbering, the maps
// between actuator positions and joint angles, the induced actuator limits, and the chain
// rule ∂w/∂s = (∂w/∂q)(∂q/∂s) against central differences of the nonlinear wrench.

#include <catch2/catch.hpp>

#include <string>

#include <tiltctl/dynamics.hpp>

namespace {

bool coupling_test_contains(const char* haystack, const char* needle) {
  return std::string(haystack).find(needle) != std::string::npos;
}

/// A hexa whose six rotors tilt about their arms, all driven by one motor with alternating
/// sense (FAST-Hex), q_i = (−1)^i s + 0.05 (an assembly offset), |q_i| <= 0.5.
tiltctl::Vehicle<double, 6> coupling_test_fast_hex() {
  std::array<tiltctl::RotorSpec<double>, 6> rotors{};
  for (int i = 0; i < 6; ++i) {
    const double gamma = 3.141592653589793 * (2 * i + 1) / 6.0;
    auto& r = rotors[static_cast<std::size_t>(i)];
    r = tiltctl::rotor_from_arm(gamma, 0.3, 0.0, i % 2 == 0 ? 1 : -1).value();
    auto joint = tiltctl::TiltJoint<double>::about(Eigen::Vector3d::UnitX(), -0.5, 0.5);
    joint.actuator = 0;
    joint.gain = i % 2 == 0 ? 1.0 : -1.0;
    joint.bias = 0.05;
    tiltctl::add_tilt_joint(r, joint);
  }
  return tiltctl::make_vehicle(2.0, Eigen::Matrix3d(Eigen::Vector3d(0.05, 0.05, 0.09).asDiagonal()),
                               rotors)
      .value();
}

}  // namespace

TEST_CASE("one actuator driving six joints: numbering, maps and induced limits", "[dynamics]") {
  const auto v = coupling_test_fast_hex();
  const auto map = tiltctl::make_tilt_actuator_map(v);
  REQUIRE(map.ok());
  CHECK(map.value().num_actuators == 1);
  for (int i = 0; i < 6; ++i) {
    CHECK(map.value().actuator_of_slot[static_cast<std::size_t>(2 * i)] == 0);
    CHECK(map.value().actuator_of_slot[static_cast<std::size_t>(2 * i + 1)] == -1);
  }
  // |±s + 0.05| <= 0.5 for both signs: s in [−0.45, 0.45].
  CHECK(map.value().s_min(0) == Approx(-0.45).margin(1e-15));
  CHECK(map.value().s_max(0) == Approx(0.45).margin(1e-15));

  Eigen::Matrix<double, 12, 1> s = Eigen::Matrix<double, 12, 1>::Zero();
  s(0) = 0.3;
  Eigen::Matrix<double, 6, 2> q;
  tiltctl::joint_angles_from_actuators(map.value(), s, q);
  for (int i = 0; i < 6; ++i) {
    CHECK(q(i, 0) == Approx((i % 2 == 0 ? 0.3 : -0.3) + 0.05).margin(1e-15));
    CHECK(q(i, 1) == 0.0);
  }
  Eigen::Matrix<double, 12, 1> s_back;
  tiltctl::actuators_from_joint_angles(map.value(), q, s_back);
  CHECK(s_back(0) == Approx(0.3).margin(1e-15));

  s(0) = 0.7;
  CHECK(tiltctl::clamp_tilt_actuators(map.value(), s));
  CHECK(s(0) == Approx(0.45).margin(1e-15));
  s(0) = std::numeric_limits<double>::quiet_NaN();
  CHECK(tiltctl::clamp_tilt_actuators(map.value(), s));
  CHECK(s(0) == Approx(0.0).margin(1e-15));
  s(0) = 0.1;
  CHECK_FALSE(tiltctl::clamp_tilt_actuators(map.value(), s));
}

TEST_CASE("shared and dedicated actuators are numbered shared first, then rotor order",
          "[dynamics]") {
  // Dual-axis quad: the four α joints (first joints) share actuator 0, β joints are dedicated.
  auto p = tiltctl::ExampleVehicleParams<double>{};
  auto v = tiltctl::make_dual_axis_quad(p).value();
  for (auto& r : v.rotors) r.joints[0].actuator = 0;
  const auto map = tiltctl::make_tilt_actuator_map(v);
  REQUIRE(map.ok());
  CHECK(map.value().num_actuators == 5);
  for (int i = 0; i < 4; ++i) {
    CHECK(map.value().actuator_of_slot[static_cast<std::size_t>(2 * i)] == 0);
    CHECK(map.value().actuator_of_slot[static_cast<std::size_t>(2 * i + 1)] == 1 + i);
  }
  const Eigen::Matrix<double, 8, 8> D = tiltctl::tilt_coupling_jacobian(map.value());
  CHECK(D.col(0).sum() == 4.0);
  CHECK(D.block(0, 5, 8, 3).isZero(0.0));
  CHECK(D.rowwise().sum().isOnes(0.0));  // every slot has a joint, gain 1
}

TEST_CASE("coupling errors say what to fix", "[dynamics]") {
  auto v = coupling_test_fast_hex();
  SECTION("a gap in the shared indices") {
    for (auto& r : v.rotors) r.joints[0].actuator = 0;
    v.rotors[3].joints[0].actuator = 2;
    const auto map = tiltctl::make_tilt_actuator_map(v);
    REQUIRE_FALSE(map.ok());
    CHECK(map.status() == tiltctl::Status::InvalidArgument);
    CHECK(coupling_test_contains(map.message(), "shared actuator 1 drives no joint"));
  }
  SECTION("joint limits with no common actuator position") {
    v.rotors[2].joints[0].bias = 1.2;  // q = s + 1.2 <= 0.5 needs s <= −0.7, others s >= −0.45
    const auto map = tiltctl::make_tilt_actuator_map(v);
    REQUIRE_FALSE(map.ok());
    CHECK(coupling_test_contains(map.message(), "no common actuator position"));
  }
  SECTION("an index beyond the vehicle's joint slots") {
    v.rotors[0].joints[0].actuator = 12;
    const auto map = tiltctl::make_tilt_actuator_map(v);
    REQUIRE_FALSE(map.ok());
    CHECK(coupling_test_contains(map.message(), "at most 12 tilt actuators"));
  }
}

TEST_CASE("the chain rule through the coupling equals differences of the wrench in s",
          "[dynamics]") {
  const auto v = coupling_test_fast_hex();
  const auto map = tiltctl::make_tilt_actuator_map(v).value();
  tiltctl::RotorState<double, 6> state;
  for (int i = 0; i < 6; ++i) {
    state.Omega(i) = 500.0 + 20.0 * i;
    state.q_dot(i, 0) = 0.0;
  }
  Eigen::Matrix<double, 12, 1> s = Eigen::Matrix<double, 12, 1>::Zero();
  s(0) = 0.2;
  tiltctl::joint_angles_from_actuators(map, s, state.q);
  const Eigen::Vector3d omega(0.1, -0.2, 0.3);
  tiltctl::WrenchJacobians<double, 6> J;
  REQUIRE(tiltctl::wrench_jacobians(v, tiltctl::WrenchTerms{}, state, omega, J) ==
          tiltctl::Status::Ok);
  const Eigen::Matrix<double, 6, 12> dw_ds = J.J_w_q * tiltctl::tilt_coupling_jacobian(map);

  const double h = 1e-6;
  auto wrench_at = [&](double s0) {
    auto st = state;
    Eigen::Matrix<double, 12, 1> sp = s;
    sp(0) = s0;
    tiltctl::joint_angles_from_actuators(map, sp, st.q);
    Eigen::Matrix<double, 6, 1> w;
    tiltctl::rotor_wrench(v, tiltctl::WrenchTerms{}, st, omega, w);
    return w;
  };
  const Eigen::Matrix<double, 6, 1> fd = (wrench_at(0.2 + h) - wrench_at(0.2 - h)) / (2 * h);
  CHECK((dw_ds.col(0) - fd).cwiseAbs().maxCoeff() < 1e-7 * (1.0 + fd.cwiseAbs().maxCoeff()));
  CHECK(dw_ds.rightCols(11).isZero(0.0));
  // The difference is not trivially zero: the tilt moves the yaw moment.
  CHECK(std::abs(fd(2)) > 1e-3);
}
