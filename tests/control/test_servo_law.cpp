// servo_step: the integrator, zero steady-state error under a disturbance, anti-windup.

#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include <tiltctl/control/servo_law.hpp>
#include <tiltctl/control/servo_lqt.hpp>

#include "tiltctl_test/json.hpp"

namespace {
// The thesis altitude servo (§8.5.2): plant x = [theta2, theta2_dot], u = [f1, f2].
struct AltitudeServo {
  Eigen::Matrix2d Ad, Bd;
  tiltctl::ServoLaw<double, 2, 2, 1> law;
};

AltitudeServo altitude_servo() {
  const auto c = tiltctl_test::thesis_case("alt_lqt_sec8_5_2");
  const Eigen::Matrix2d A = c["A_plant"].matrix(), B = c["B_plant"].matrix();
  const Eigen::Matrix<double, 1, 2> C = c["C"].matrix();
  const auto g = tiltctl::design_servo_lqt(A, B, C, Eigen::Matrix3d(c["Q"].matrix()),
                                           Eigen::Matrix2d(c["R"].matrix()), 0.02);
  REQUIRE(g.ok());
  const auto plant = tiltctl::c2d_zoh(A, B, 0.02);
  REQUIRE(plant.ok());
  auto law = tiltctl::make_servo_law<2, 2, 1>(g.value().K_i, g.value().K_x, C, 0.02);
  REQUIRE(law.ok());
  return {plant.value().A, plant.value().B, law.value()};
}
}  // namespace

TEST_CASE("servo_step integrates forward and applies u = -K_i xi - K_x x", "[control][servo_law]") {
  Eigen::Matrix<double, 1, 1> Ki(2.0);
  Eigen::Matrix<double, 1, 2> Kx(1.0, 0.5), C(1.0, 0.0);
  auto law = tiltctl::make_servo_law<2, 1, 1>(Ki, Kx, C, 0.1);
  REQUIRE(law.ok());
  tiltctl::ServoState<double, 1> st;
  st.xi << 0.3;
  Eigen::Matrix<double, 1, 1> u;
  const Eigen::Vector2d x(1.0, -2.0);
  const Eigen::Matrix<double, 1, 1> r(0.25);
  REQUIRE(tiltctl::servo_step(law.value(), st, x, r, u) == tiltctl::Status::Ok);
  CHECK(u(0) == Approx(-2.0 * 0.3 - (1.0 * 1.0 + 0.5 * -2.0)));
  CHECK(st.xi(0) == Approx(0.3 + 0.1 * (1.0 - 0.25)));  // xi(k+1) = xi(k) + Ts e(k)
}

TEST_CASE("servo_step tracks a step with zero steady-state error under a disturbance",
          "[control][servo_law]") {
  const AltitudeServo a = altitude_servo();
  tiltctl::ServoState<double, 1> st;
  Eigen::Vector2d x = Eigen::Vector2d::Zero(), u;
  const Eigen::Matrix<double, 1, 1> r(0.2);         // rad
  const Eigen::Vector2d disturbance(-0.05, -0.05);  // N on each rotor
  for (int k = 0; k < 3000; ++k) {                  // 60 s
    REQUIRE(tiltctl::servo_step(a.law, st, x, r, u) == tiltctl::Status::Ok);
    x = a.Ad * x + a.Bd * (u + disturbance);
  }
  CHECK(x(0) == Approx(0.2).margin(1e-9));
  CHECK(x(1) == Approx(0.0).margin(1e-9));
}

TEST_CASE("servo_step clamp anti-windup bounds the integral and the overshoot",
          "[control][servo_law]") {
  AltitudeServo a = altitude_servo();
  // Tight input limits (0.05 N per rotor) keep the inputs saturated for seconds after a step.
  a.law.u_min = Eigen::Vector2d::Constant(-0.05);
  a.law.u_max = Eigen::Vector2d::Constant(0.05);
  auto run = [&](tiltctl::AntiWindup mode, double& overshoot, double& max_xi) {
    tiltctl::ServoLaw<double, 2, 2, 1> law = a.law;
    law.anti_windup = mode;
    // The steady state needs xi = -K_x(:,0) 0.5 / K_i = -1.08: bounds of 1.5 leave room for it.
    law.xi_min << -1.5;
    law.xi_max << 1.5;
    tiltctl::ServoState<double, 1> st;
    Eigen::Vector2d x = Eigen::Vector2d::Zero(), u;
    const Eigen::Matrix<double, 1, 1> r(0.5);
    overshoot = 0.0;
    max_xi = 0.0;
    for (int k = 0; k < 4000; ++k) {
      tiltctl::servo_step(law, st, x, r, u);
      REQUIRE((u.array() <= 0.05).all());
      REQUIRE((u.array() >= -0.05).all());
      x = a.Ad * x + a.Bd * u;
      overshoot = std::max(overshoot, x(0) - 0.5);
      max_xi = std::max(max_xi, std::abs(st.xi(0)));
    }
    return x(0);
  };
  double os_none = 0, os_clamp = 0, xi_none = 0, xi_clamp = 0;
  const double final_none = run(tiltctl::AntiWindup::None, os_none, xi_none);
  const double final_clamp = run(tiltctl::AntiWindup::Clamp, os_clamp, xi_clamp);
  CHECK(final_none == Approx(0.5).margin(1e-6));
  CHECK(final_clamp == Approx(0.5).margin(1e-6));
  INFO("overshoot none " << os_none << " clamp " << os_clamp << "; max |xi| none " << xi_none
                          << " clamp " << xi_clamp);
  CHECK(xi_clamp <= 1.5);
  CHECK(xi_clamp < xi_none);
  CHECK(os_clamp < os_none);
}

TEST_CASE("servo_step on a non-finite state holds the integrator", "[control][servo_law]") {
  const AltitudeServo a = altitude_servo();
  tiltctl::ServoState<double, 1> st;
  st.xi << 0.1;
  Eigen::Vector2d u;
  const Eigen::Vector2d x(std::nan(""), 0.0);
  CHECK(tiltctl::servo_step(a.law, st, x, Eigen::Matrix<double, 1, 1>(0.0), u) ==
        tiltctl::Status::InvalidArgument);
  CHECK(st.xi(0) == 0.1);
  CHECK(u.allFinite());
  CHECK((u - (-a.law.K_i * st.xi)).norm() < 1e-15);
}

TEST_CASE("make_servo_law refuses wrong dimensions", "[control][servo_law]") {
  const auto bad = tiltctl::make_servo_law<2, 2, 1>(
      Eigen::MatrixXd::Ones(2, 2), Eigen::MatrixXd::Ones(2, 2), Eigen::MatrixXd::Ones(1, 2), 0.02);
  CHECK(bad.status() == tiltctl::Status::InvalidArgument);
  CHECK(std::string(bad.message()).find("K_i is 2x2 but must be 2x1") != std::string::npos);
  CHECK(tiltctl::make_servo_law<2, 2, 1>(Eigen::MatrixXd::Ones(2, 1), Eigen::MatrixXd::Ones(2, 2),
                                         Eigen::MatrixXd::Ones(1, 2), 0.0)
            .status() == tiltctl::Status::InvalidArgument);
}
