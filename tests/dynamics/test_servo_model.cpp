// The one servo model (servo_model.hpp): the polynomial constructor against the printed eq 8.13
// coefficients, the linear model against the derivative, and its continuous (RK4) and discrete
// (exact ZOH) forms against the closed-form step response and, rate-limited, against the ramp
// the limit imposes.

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <tiltctl/dynamics/servo_model.hpp>

using tiltctl::ServoKind;
using tiltctl::ServoLimits;
using tiltctl::ServoModel;
using tiltctl::TiltServoState;

namespace {

// One RK4 step of servo_rate with the command held.
void servo_test_rk4(const ServoModel<double>& m, const ServoLimits<double>& lim, double u, double h,
                    TiltServoState<double>& s) {
  auto f = [&](const Eigen::Vector2d& x) {
    TiltServoState<double> t;
    t.q = x(0);
    t.q_dot = x(1);
    return tiltctl::servo_rate(m, lim, t, u);
  };
  const Eigen::Vector2d x(s.q, s.q_dot);
  const Eigen::Vector2d k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2),
                        k4 = f(x + h * k3);
  const Eigen::Vector2d xn = x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  s.q = xn(0);
  s.q_dot = xn(1);
}

// Underdamped unit-DC-gain step response from rest: q(t)/u.
double servo_test_step_response(double wn, double zeta, double t) {
  const double wd = wn * std::sqrt(1.0 - zeta * zeta);
  return 1.0 - std::exp(-zeta * wn * t) *
                   (std::cos(wd * t) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * t));
}

}  // namespace

TEST_CASE("servo model: the polynomial form gives back the printed eq 8.13 coefficients",
          "[dynamics][servo]") {
  for (const auto& c : {std::array<double, 2>{28.695, 8.145}, std::array<double, 2>{28.228, 8.033}}) {
    const auto m = ServoModel<double>::from_polynomial(c[0], c[1]);
    CHECK(m.kind == ServoKind::SecondOrder);
    CHECK(std::abs(m.wn2() - c[0]) <= 2 * std::numeric_limits<double>::epsilon() * c[0]);
    CHECK(std::abs(m.two_zeta_wn() - c[1]) <= 2 * std::numeric_limits<double>::epsilon() * c[1]);
    const auto lin = tiltctl::servo_linear_model(m);
    REQUIRE(lin.n == 2);
    CHECK(lin.A(0, 0) == 0.0);
    CHECK(lin.A(0, 1) == 1.0);
    CHECK(std::abs(lin.A(1, 0) + c[0]) <= 1e-15 * c[0]);
    CHECK(std::abs(lin.A(1, 1) + c[1]) <= 1e-15 * c[1]);
    CHECK(std::abs(lin.B(1) - c[0]) <= 1e-15 * c[0]);
    CHECK(lin.B(0) == 0.0);
    // Thesis servo 1: ωn = 5.357 rad/s, ζ = 0.760.
    const auto f = m.cast<float>();
    CHECK(static_cast<double>(f.omega_n) == Approx(std::sqrt(c[0])).epsilon(1e-7));
    CHECK(f.kind == ServoKind::SecondOrder);
  }
  const auto m = ServoModel<double>::from_polynomial(28.695, 8.145);
  CHECK(m.omega_n == Approx(5.3568).margin(1e-4));
  CHECK(m.zeta == Approx(0.7603).margin(1e-4));
}

TEST_CASE("servo model: without limits the derivative is the linear model's A x + B u",
          "[dynamics][servo]") {
  const ServoLimits<double> none{};
  const ServoModel<double> models[] = {ServoModel<double>::from_polynomial(28.695, 8.145),
                                       ServoModel<double>::first_order(0.05)};
  for (const auto& m : models) {
    const auto lin = tiltctl::servo_linear_model(m);
    for (const double q : {-0.3, 0.0, 0.25}) {
      for (const double qd : {-2.0, 0.0, 1.5}) {
        TiltServoState<double> s;
        s.q = q;
        s.q_dot = m.kind == ServoKind::SecondOrder ? qd : 0.0;
        const Eigen::Vector2d x(s.q, s.q_dot);
        const Eigen::Vector2d want = lin.A * x + lin.B * 0.4;
        const Eigen::Vector2d got = tiltctl::servo_rate(m, none, s, 0.4);
        CHECK((got - want).cwiseAbs().maxCoeff() <= 1e-14 * (1.0 + want.cwiseAbs().maxCoeff()));
      }
    }
  }
  CHECK(tiltctl::servo_linear_model(ServoModel<double>{}).n == 0);
}

TEST_CASE("servo model: a step inside the limits, continuous and discrete, is the closed form",
          "[dynamics][servo]") {
  const auto m = ServoModel<double>::from_polynomial(28.695, 8.145);
  ServoLimits<double> lim;
  lim.q_min = 0.0;
  lim.q_max = 0.3491;  // the bench excursion; the 2.6 % overshoot of 0.2 rad stays inside
  lim.qdot_max = 2.0;  // above the response's peak rate (about 0.47 rad/s): never binds
  const double Ts = 0.02, u = 0.2;
  const auto d = tiltctl::discretize_servo(m, lim, Ts);
  REQUIRE(d.ok());
  TiltServoState<double> c, z;
  double gap_rk4 = 0.0, gap_zoh = 0.0, peak_rate = 0.0;
  for (int k = 1; k <= 150; ++k) {
    for (int i = 0; i < 20; ++i) servo_test_rk4(m, lim, u, Ts / 20.0, c);
    REQUIRE(tiltctl::servo_step(d.value(), z, u));
    const double exact = u * servo_test_step_response(m.omega_n, m.zeta, k * Ts);
    gap_rk4 = std::max(gap_rk4, std::abs(c.q - exact));
    gap_zoh = std::max(gap_zoh, std::abs(z.q - exact));
    peak_rate = std::max(peak_rate, c.q_dot);
  }
  INFO("RK4 (1 ms) " << gap_rk4 << " rad, ZOH " << gap_zoh << " rad, peak rate " << peak_rate);
  CHECK(peak_rate < lim.qdot_max);
  CHECK(gap_zoh < 1e-13);
  CHECK(gap_rk4 < 1e-9);
}

TEST_CASE("servo model: rate limited, both forms ramp at qdot_max and then settle together",
          "[dynamics][servo]") {
  const auto m = ServoModel<double>::from_polynomial(28.695, 8.145);
  ServoLimits<double> lim;
  lim.q_min = -1.0;
  lim.q_max = 1.0;
  lim.qdot_max = 0.25;  // the free 0.4 rad step would peak near 0.94 rad/s
  const double Ts = 0.005, u = 0.4;
  const auto d = tiltctl::discretize_servo(m, lim, Ts);
  REQUIRE(d.ok());
  TiltServoState<double> c, z;
  double gap = 0.0, max_rate_c = 0.0, max_rate_z = 0.0;
  for (int k = 1; k <= 600; ++k) {  // 3 s
    const double qc = c.q, qz = z.q;
    for (int i = 0; i < 10; ++i) servo_test_rk4(m, lim, u, Ts / 10.0, c);
    REQUIRE(tiltctl::servo_step(d.value(), z, u));
    max_rate_c = std::max(max_rate_c, (c.q - qc) / Ts);
    max_rate_z = std::max(max_rate_z, (z.q - qz) / Ts);
    gap = std::max(gap, std::abs(c.q - z.q));
    // The ramp: the rate state reaches the limit within 0.03 s and the model keeps pushing it
    // outward until q ≈ u − 2ζωn qdot_max / ωn² = 0.33 rad (1.3 s): both move at qdot_max.
    if (k * Ts > 0.3 && k * Ts < 1.0) {
      CHECK((z.q - qz) / Ts == Approx(lim.qdot_max).epsilon(1e-11));
      CHECK((c.q - qc) / Ts == Approx(lim.qdot_max).epsilon(1e-11));
      // RK4's stages can carry the rate state slightly past the limit (0.2519 here); the
      // angle still moves at sat(q̇) = qdot_max, which is the semantics.
      CHECK(c.q_dot >= lim.qdot_max);
      CHECK(c.q_dot < 1.01 * lim.qdot_max);
    }
  }
  INFO("max |q_rk4 − q_step| " << gap << " rad");
  CHECK(max_rate_c <= lim.qdot_max * (1 + 1e-12));
  CHECK(max_rate_z <= lim.qdot_max * (1 + 1e-12));
  CHECK(gap < 2e-3);
  CHECK(std::abs(c.q - u) < 1e-3);  // both settle on the command
  CHECK(std::abs(z.q - u) < 1e-3);
}
