// Motor and servo models: docs/model.md §4 T9 (thesis poles, limits, ZOH against the series).

#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <limits>

#include <Eigen/Eigenvalues>

#include <tiltctl/dynamics.hpp>

namespace {

tiltctl::TiltJoint<double> actuator_test_thesis_joint() {
  // Thesis eq 8.13 (first servo): s^2 + 8.145 s + 28.695.
  const double wn = std::sqrt(28.695), zeta = 8.145 / (2.0 * wn);
  return tiltctl::TiltJoint<double>::about(Eigen::Vector3d::UnitY(), 0.0, 0.6, 1.0,
                                           tiltctl::ServoModel<double>::second_order(wn, zeta));
}

}  // namespace

TEST_CASE("T9: thesis servo poles -4.07 +- 3.48j and motor pole -9.07 rad/s", "[dynamics][T9]") {
  const auto m = tiltctl::tilt_servo_linear_model(actuator_test_thesis_joint());
  REQUIRE(m.n == 2);
  Eigen::EigenSolver<Eigen::Matrix2d> es(m.A);
  const auto ev = es.eigenvalues();
  const std::complex<double> p = ev(0).imag() > 0 ? ev(0) : ev(1);
  CHECK(p.real() == Approx(-4.07).margin(5e-3));
  CHECK(p.imag() == Approx(3.48).margin(5e-3));
  // The thesis bi-copter's default servo (omega_n = 5.36, zeta = 0.760) has the same poles.
  const auto bi = tiltctl::make_thesis_bicopter().value();
  const auto mb = tiltctl::tilt_servo_linear_model(bi.rotors[0].joints[0]);
  Eigen::EigenSolver<Eigen::Matrix2d> esb(mb.A);
  CHECK(std::abs(esb.eigenvalues()(0).real() - (-4.07)) < 5e-3);
  CHECK(std::abs(std::abs(esb.eigenvalues()(0).imag()) - 3.48) < 5e-3);
  // Motor: dOmega/dOmega = -1/tau = -9.07.
  const double h = 1e-3, Om = 300.0;
  const double dfdO = (tiltctl::motor_speed_rate(bi.rotors[0], Om + h, 310.0) -
                       tiltctl::motor_speed_rate(bi.rotors[0], Om - h, 310.0)) / (2 * h);
  CHECK(dfdO == Approx(-9.07).epsilon(1e-9));
  // Exact step: Omega+ = c + (Omega - c) exp(-dt/tau).
  CHECK(tiltctl::motor_step(bi.rotors[0], 300.0, 400.0, 0.02) ==
        Approx(400.0 - 100.0 * std::exp(-9.07 * 0.02)).epsilon(1e-14));
  CHECK(tiltctl::motor_step(bi.rotors[0], 300.0, 1e6, 10.0) ==
        Approx(bi.rotors[0].coefficients.omega_max));
}

TEST_CASE("T9: servo ZOH equals the series of expm; Ad != Bd (thesis eq 5.44 typo)",
          "[dynamics][T9]") {
  const auto joint = actuator_test_thesis_joint();
  const double Ts = 0.02;
  const auto d = tiltctl::discretize_tilt_servo(joint, Ts);
  REQUIRE(d.ok());
  const auto m = tiltctl::tilt_servo_linear_model(joint);
  Eigen::Matrix2d Ad = Eigen::Matrix2d::Zero(), term = Eigen::Matrix2d::Identity();
  Eigen::Vector2d Bd = Eigen::Vector2d::Zero();
  Eigen::Matrix2d integral_term = Eigen::Matrix2d::Identity() * Ts;  // A^k Ts^(k+1)/(k+1)!
  for (int k = 0; k < 30; ++k) {
    Ad += term;
    Bd += integral_term * m.B;
    term = (term * m.A * Ts / (k + 1)).eval();
    integral_term = (integral_term * m.A * Ts / (k + 2)).eval();
  }
  CHECK((d.value().Ad - Ad).cwiseAbs().maxCoeff() < 1e-13);
  CHECK((d.value().Bd - Bd).cwiseAbs().maxCoeff() < 1e-13);
  CHECK((d.value().Ad.col(0) - d.value().Bd).norm() > 0.5);
  CHECK_FALSE(tiltctl::discretize_tilt_servo(joint, 0.0).ok());
}

TEST_CASE("T9: servo steps respect the rate and position limits", "[dynamics][T9]") {
  auto joint = actuator_test_thesis_joint();  // limits [0, 0.6] rad, 1 rad/s
  const double Ts = 0.02;
  const auto d = tiltctl::discretize_tilt_servo(joint, Ts).value();
  tiltctl::TiltServoState<double> s;
  double max_rate = 0.0, q_hi = -1.0, q_lo = 1.0;
  for (int k = 0; k < 500; ++k) {
    const double prev = s.q;
    REQUIRE(tiltctl::tilt_servo_step(d, s, k < 250 ? 2.0 : -2.0));  // commands beyond the limits
    max_rate = std::max(max_rate, std::abs(s.q - prev) / Ts);
    q_hi = std::max(q_hi, s.q);
    q_lo = std::min(q_lo, s.q);
    CHECK(std::abs(s.q_dot) <= 1.0 + 1e-12);
  }
  CHECK(max_rate <= 1.0 + 1e-12);
  CHECK(q_hi <= 0.6);
  CHECK(q_hi == Approx(0.6));
  CHECK(q_lo >= 0.0);
  CHECK_FALSE(tiltctl::tilt_servo_step(d, s, std::nan("")));
  // First-order servo: continuous rate clamped, exact step reaches the command.
  joint.servo = tiltctl::ServoModel<double>::first_order(0.05);
  joint.qdot_max = std::numeric_limits<double>::infinity();
  const auto d1 = tiltctl::discretize_tilt_servo(joint, Ts).value();
  tiltctl::TiltServoState<double> s1;
  tiltctl::tilt_servo_step(d1, s1, 0.3);
  CHECK(s1.q == Approx(0.3 * (1.0 - std::exp(-Ts / 0.05))).epsilon(1e-13));
  joint.qdot_max = 1.0;
  CHECK(tiltctl::tilt_servo_rate(joint, tiltctl::TiltServoState<double>{}, 0.3)(0) == Approx(1.0));
}

namespace {

/// Largest |q_continuous − q_discrete| over a rate-limited step 0 → 0.4 rad (2 s): the
/// continuous model by RK4 (20 sub-steps per sample) against the discrete step at Ts.
double actuator_test_rate_limited_gap(double Ts, double* max_rate, double* unlimited_peak) {
  tiltctl::TiltJoint<double> joint = actuator_test_thesis_joint();
  joint.q_min = -0.6;
  joint.qdot_max = 0.5;  // [rad/s]; the unlimited response peaks near 0.94 rad/s
  const auto d = tiltctl::discretize_tilt_servo(joint, Ts).value();
  tiltctl::TiltJoint<double> free_joint = joint;
  free_joint.qdot_max = std::numeric_limits<double>::infinity();
  tiltctl::TiltServoState<double> c, dsc, fr;
  const double u = 0.4, h = Ts / 20.0;
  auto rk4 = [&](const tiltctl::TiltJoint<double>& jt, tiltctl::TiltServoState<double>& s) {
    auto f = [&](const Eigen::Vector2d& x) {
      tiltctl::TiltServoState<double> t;
      t.q = x(0);
      t.q_dot = x(1);
      return tiltctl::tilt_servo_rate(jt, t, u);
    };
    const Eigen::Vector2d x(s.q, s.q_dot);
    const Eigen::Vector2d k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2),
                          k4 = f(x + h * k3);
    const Eigen::Vector2d xn = x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    s.q = xn(0);
    s.q_dot = xn(1);
  };
  double gap = 0.0;
  *max_rate = 0.0;
  *unlimited_peak = 0.0;
  for (int k = 0; k < static_cast<int>(2.0 / Ts); ++k) {
    const double q_prev = c.q;
    for (int i = 0; i < 20; ++i) {
      rk4(joint, c);
      rk4(free_joint, fr);
      *unlimited_peak = std::max(*unlimited_peak, fr.q_dot);
    }
    *max_rate = std::max(*max_rate, (c.q - q_prev) / Ts);
    tiltctl::tilt_servo_step(d, dsc, u);
    gap = std::max(gap, std::abs(c.q - dsc.q));
  }
  return gap;
}

}  // namespace

TEST_CASE("servo limits: the continuous second-order model honours qdot_max like the step",
          "[dynamics][T9]") {
  double rate = 0.0, peak = 0.0;
  const double gap = actuator_test_rate_limited_gap(1e-3, &rate, &peak);
  const double gap_half = actuator_test_rate_limited_gap(5e-4, &rate, &peak);
  INFO("max |q_rk4 - q_step|: " << gap << " (Ts = 1 ms), " << gap_half << " (0.5 ms)");
  CHECK(peak > 0.9);               // the limit binds
  CHECK(rate <= 0.5 + 1e-9);       // the continuous model respects it
  CHECK(gap < 1e-3);
  CHECK(gap_half < 0.75 * gap);    // and the two forms converge (first order in Ts)
  // The rate state stops at the limit while the model would push it further.
  tiltctl::TiltJoint<double> joint = actuator_test_thesis_joint();
  joint.qdot_max = 0.5;
  tiltctl::TiltServoState<double> s;
  s.q = 0.1;
  s.q_dot = 0.5;
  const Eigen::Vector2d r = tiltctl::tilt_servo_rate(joint, s, 0.6);
  CHECK(r(0) == 0.5);
  CHECK(r(1) == 0.0);
  s.q_dot = 0.7;  // beyond the limit (not produced by either form): moves at the limit
  CHECK(tiltctl::tilt_servo_rate(joint, s, 0.6)(0) == 0.5);
  s.q = 0.6;      // at the upper position limit, moving outward: held
  s.q_dot = 0.3;
  CHECK(tiltctl::tilt_servo_rate(joint, s, 0.6)(0) == 0.0);
}
