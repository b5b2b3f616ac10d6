// Tilt joints and their servo models: factories, defaults and scalar casts.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include <tiltctl/dynamics/tilt_joint.hpp>

TEST_CASE("servo factories set only their own model", "[dynamics]") {
  const auto first = tiltctl::ServoModel<double>::first_order(0.05);
  CHECK(first.kind == tiltctl::ServoKind::FirstOrder);
  CHECK(first.tau == 0.05);
  CHECK(first.omega_n == 0.0);
  // Thesis eq 8.13, tilt 1: s² + 8.145 s + 28.695 → ω_n = √28.695, ζ = 8.145 / (2 ω_n).
  const double wn = std::sqrt(28.695), zeta = 8.145 / (2.0 * wn);
  const auto second = tiltctl::ServoModel<double>::second_order(wn, zeta);
  CHECK(second.kind == tiltctl::ServoKind::SecondOrder);
  CHECK(2.0 * second.zeta * second.omega_n == Approx(8.145).epsilon(1e-15));
  CHECK(second.omega_n * second.omega_n == Approx(28.695).epsilon(1e-15));
  CHECK(second.tau == 0.0);
  CHECK(tiltctl::ServoModel<double>{}.kind == tiltctl::ServoKind::None);
}

TEST_CASE("a joint built with about() keeps its fields and casts to float and back",
          "[dynamics]") {
  auto j = tiltctl::TiltJoint<double>::about(Eigen::Vector3d(0, 2, 0), -0.2, 0.7, 3.0,
                                             tiltctl::ServoModel<double>::first_order(0.04));
  CHECK(j.axis == Eigen::Vector3d(0, 2, 0));  // make_vehicle normalises, about() does not
  CHECK(j.q_min == -0.2);
  CHECK(j.q_max == 0.7);
  CHECK(j.qdot_max == 3.0);
  CHECK(j.actuator == -1);  // a dedicated actuator by default
  CHECK(j.gain == 1.0);
  CHECK(j.bias == 0.0);
  CHECK(j.origin_offset.isZero(0.0));
  CHECK(tiltctl::TiltJoint<double>{}.qdot_max == std::numeric_limits<double>::infinity());

  j.origin_offset = Eigen::Vector3d(0.01, 0.0, 0.02);
  j.actuator = 1;
  j.gain = -0.5;
  j.bias = 0.125;
  const auto f = j.cast<float>();
  const auto back = f.cast<double>();
  CHECK(back.servo.kind == tiltctl::ServoKind::FirstOrder);
  CHECK(back.servo.tau == Approx(0.04).epsilon(1e-7));
  CHECK((back.origin_offset - j.origin_offset).norm() < 1e-8);
  CHECK(back.actuator == 1);
  CHECK(back.gain == -0.5);  // exactly representable
  CHECK(back.bias == 0.125);
}
