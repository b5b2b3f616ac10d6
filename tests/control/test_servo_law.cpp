// servo_step: the integrator the design discretised (the loop's poles are the designed ones),
// zero steady-state error under a disturbance, anti-windup.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include <tiltctl/control/servo_law.hpp>
#include <tiltctl/control/servo_lqt.hpp>

#include "tiltctl_test/json.hpp"

namespace {
// The thesis altitude servo (§8.5.2): plant x = [theta2, theta2_dot], u = [f1, f2].
struct AltitudeServo {
  Eigen::Matrix2d Ad, Bd;
  tiltctl::ServoLaw<double, 2, 2, 1> law;
  tiltctl::ServoGains<double, 2, 2, 1> gains;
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
  auto law = tiltctl::make_servo_law<2, 2, 1>(g.value());
  REQUIRE(law.ok());
  return {plant.value().A, plant.value().B, law.value(), g.value()};
}
}  // namespace

TEST_CASE("servo_step from bare gains integrates by forward Euler", "[control][servo_law]") {
  Eigen::Matrix<double, 1, 1> Ki(2.0);
  Eigen::Matrix<double, 1, 2> Kx(1.0, 0.5), C(1.0, 0.0);
  auto law = tiltctl::make_servo_law<2, 1, 1>(Ki, Kx, C, 0.1);
  REQUIRE(law.ok());
  CHECK(law.value().M.isZero(0.0));
  tiltctl::ServoState<double, 1> st;
  st.xi << 0.3;
  Eigen::Matrix<double, 1, 1> u;
  const Eigen::Vector2d x(1.0, -2.0);
  const Eigen::Matrix<double, 1, 1> r(0.25);
  REQUIRE(tiltctl::servo_step(law.value(), st, x, r, u) == tiltctl::Status::Ok);
  CHECK(u(0) == Approx(-2.0 * 0.3 - (1.0 * 1.0 + 0.5 * -2.0)));
  CHECK(st.xi(0) == 0.3);  // the first sample opens the interval
  const Eigen::Vector2d x1(0.5, 1.0);
  REQUIRE(tiltctl::servo_step(law.value(), st, x1, r, u) == tiltctl::Status::Ok);
  CHECK(st.xi(0) == Approx(0.3 + 0.1 * (1.0 - 0.25)));  // xi(k) = xi(k-1) + Ts e(k-1)
  CHECK(u(0) == Approx(-2.0 * st.xi(0) - (0.5 + 0.5)));
}

namespace servo_loop {
// The loop's transition matrix z(k) -> z(k+1), z = [xi; x], from unit responses: the plant is
// the x part of the augmented ZOH model, the law is servo_step, r = 0, no limits.
Eigen::MatrixXd loop_matrix(const tiltctl::ServoLaw<double, 2, 2, 1>& law,
                            const Eigen::Matrix2d& Phi, const Eigen::Matrix2d& Gamma) {
  Eigen::MatrixXd F(3, 3);
  for (int j = 0; j < 3; ++j) {
    Eigen::Vector3d z0 = Eigen::Vector3d::Unit(j);
    tiltctl::ServoState<double, 1> st;
    st.xi << z0(0);
    Eigen::Vector2d x = z0.tail<2>(), u;
    const Eigen::Matrix<double, 1, 1> r(0.0);
    REQUIRE(tiltctl::servo_step(law, st, x, r, u) == tiltctl::Status::Ok);
    CHECK(st.xi(0) == z0(0));  // u(0) is computed from xi(0)
    x = Phi * x + Gamma * u;
    REQUIRE(tiltctl::servo_step(law, st, x, r, u) == tiltctl::Status::Ok);
    F.col(j) << st.xi(0), x;
  }
  return F;
}

Eigen::VectorXcd sorted_eigenvalues(const Eigen::MatrixXd& M) {
  Eigen::EigenSolver<Eigen::MatrixXd> es(M, false);
  Eigen::VectorXcd v = es.eigenvalues();
  std::sort(v.data(), v.data() + v.size(), [](auto a, auto b) {
    return std::abs(a) != std::abs(b) ? std::abs(a) > std::abs(b) : a.imag() > b.imag();
  });
  return v;
}
}  // namespace servo_loop

TEST_CASE("the loop that runs has the designed closed-loop poles; forward Euler's differ",
          "[control][servo_law]") {
  const AltitudeServo a = altitude_servo();
  const auto& g = a.gains;
  const Eigen::Matrix2d Phi = g.augmented.A.bottomRightCorner<2, 2>();
  const Eigen::Matrix2d Gamma = g.augmented.B.bottomRows<2>();
  CHECK((Phi - a.Ad).norm() < 1e-14);  // the x part of the augmented model is the plant
  const Eigen::MatrixXd F = servo_loop::loop_matrix(a.law, Phi, Gamma);
  const Eigen::MatrixXd Fdesign =
      Eigen::MatrixXd(g.augmented.A) - Eigen::MatrixXd(g.augmented.B) * Eigen::MatrixXd(g.K);
  CHECK((F - Fdesign).norm() <= 1e-12 * Fdesign.norm());
  const auto poles = servo_loop::sorted_eigenvalues(F);
  double worst = 0.0;
  for (int i = 0; i < 3; ++i) worst = std::max(worst, std::abs(poles(i) - g.closed_loop_poles(i)));
  INFO("loop poles vs designed: " << worst);
  CHECK(worst < 1e-10);
  // The same gains with the forward-Euler integrator run another loop.
  const auto euler = tiltctl::make_servo_law<2, 2, 1>(g.K_i, g.K_x, g.Cc, 0.02);
  REQUIRE(euler.ok());
  const auto euler_poles =
      servo_loop::sorted_eigenvalues(servo_loop::loop_matrix(euler.value(), Phi, Gamma));
  double moved = 0.0;
  for (int i = 0; i < 3; ++i)
    moved = std::max(moved, std::abs(euler_poles(i) - g.closed_loop_poles(i)));
  INFO("forward-Euler loop poles vs designed: " << moved);
  CHECK(moved > 1e-4);
  // M is close to the trapezoidal rule's Ts/2 Cc at 50 Hz.
  CHECK(std::abs(a.law.M(0, 0) - 0.01) < 1e-3);
}

TEST_CASE("the designed integrator on the thesis LQT plants (6 states, 2 and 4 inputs)",
          "[control][servo_law]") {
  for (const char* name : {"lqt_fixed_rotor_sec7_3_3", "lqt_tilt_rotor_sec7_3_3"}) {
    const auto c = tiltctl_test::thesis_case(name);
    const auto g =
        tiltctl::design_servo_lqt(c["A_plant"].matrix(), c["B_plant"].matrix(), c["C"].matrix(),
                                  c["Q"].matrix(), c["R"].matrix(), c["Ts"].number);
    REQUIRE(g.ok());
    const auto& s = g.value();
    const Eigen::Index nu = s.K.rows();
    const Eigen::MatrixXd Phi = s.augmented.A.bottomRightCorner(6, 6);
    const Eigen::MatrixXd Gamma = s.augmented.B.bottomRows(6);
    Eigen::MatrixXd F(8, 8);
    INFO(name);
    if (nu == 2) {
      const auto law = tiltctl::make_servo_law<6, 2, 2>(s);
      REQUIRE(law.ok());
      for (int j = 0; j < 8; ++j) {
        tiltctl::ServoState<double, 2> st;
        const Eigen::VectorXd z0 = Eigen::VectorXd::Unit(8, j);
        st.xi = z0.head<2>();
        Eigen::Matrix<double, 6, 1> x = z0.tail<6>();
        Eigen::Vector2d u;
        const Eigen::Vector2d r = Eigen::Vector2d::Zero();
        REQUIRE(tiltctl::servo_step(law.value(), st, x, r, u) == tiltctl::Status::Ok);
        x = Phi * x + Gamma * u;
        REQUIRE(tiltctl::servo_step(law.value(), st, x, r, u) == tiltctl::Status::Ok);
        F.col(j) << st.xi, x;
      }
    } else {
      const auto law = tiltctl::make_servo_law<6, 4, 2>(s);
      REQUIRE(law.ok());
      for (int j = 0; j < 8; ++j) {
        tiltctl::ServoState<double, 2> st;
        const Eigen::VectorXd z0 = Eigen::VectorXd::Unit(8, j);
        st.xi = z0.head<2>();
        Eigen::Matrix<double, 6, 1> x = z0.tail<6>();
        Eigen::Vector4d u;
        const Eigen::Vector2d r = Eigen::Vector2d::Zero();
        REQUIRE(tiltctl::servo_step(law.value(), st, x, r, u) == tiltctl::Status::Ok);
        x = Phi * x + Gamma * u;
        REQUIRE(tiltctl::servo_step(law.value(), st, x, r, u) == tiltctl::Status::Ok);
        F.col(j) << st.xi, x;
      }
    }
    const Eigen::MatrixXd Fdesign = s.augmented.A - s.augmented.B * s.K;
    CHECK((F - Fdesign).norm() <= 1e-10 * Fdesign.norm());
  }
}

TEST_CASE("make_servo_law(gains) refuses an augmented model that is not the design's",
          "[control][servo_law]") {
  AltitudeServo a = altitude_servo();
  auto g = a.gains;
  g.augmented.B(0, 0) += 1e-3;  // the integrator row no longer matches [0 Cc; 0 Ac]
  const auto bad = tiltctl::make_servo_law<2, 2, 1>(g);
  CHECK(bad.status() == tiltctl::Status::InvalidArgument);
  CHECK(std::string(bad.message()).find("not the ZOH") != std::string::npos);
  const auto f = tiltctl::make_servo_law<2, 2, 1, float>(a.gains);
  REQUIRE(f.ok());
  CHECK((f.value().M.cast<double>() - a.law.M).norm() <= 1e-6 * a.law.M.norm());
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
