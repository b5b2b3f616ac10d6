// Motor and servo models: docs/model.md §4 T9 (thesis poles, limits, ZOH against the series).

#include <catch2/catch.hpp>

#include <complex>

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
