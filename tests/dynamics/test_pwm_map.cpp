// PWM <-> thrust / angle maps of thesis ch. VI: validation, clamping, and the inverse against
// bisection on the thesis fits (eqs 6.2 and 6.7, one increasing, one decreasing).

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>

#include <tiltctl/dynamics/pwm_map.hpp>

namespace {

/// Command giving output y by bisection on the map's own polynomial (independent of the
/// closed-form inverse).
double pwm_test_bisect(const tiltctl::PwmMap<double>& m, double y) {
  double lo = m.x_min, hi = m.x_max;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    const bool below = tiltctl::pwm_output(m, mid) < y;
    if (below == m.increasing) lo = mid; else hi = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

TEST_CASE("thesis eq 6.2 motor fit: inverse equals bisection, round trips, clamps", "[dynamics]") {
  // f1(PWM) = 0.000459 PWM² + 0.036316 PWM − 0.944062 [N], PWM in % of the ESC period,
  // identified between 1000 and 1700 µs of a 3333 µs period (30 % to 51 %).
  const auto m = tiltctl::make_pwm_map(0.000459, 0.036316, -0.944062, 30.0, 51.0);
  REQUIRE(m.ok());
  CHECK(m.value().increasing);
  for (int k = 0; k <= 50; ++k) {
    const double y = m.value().y_min + (m.value().y_max - m.value().y_min) * k / 50.0;
    const double x = tiltctl::pwm_command(m.value(), y);
    CHECK(x == Approx(pwm_test_bisect(m.value(), y)).margin(1e-10));
    CHECK(tiltctl::pwm_output(m.value(), x) == Approx(y).margin(1e-12));
  }
  bool sat = false;
  CHECK(tiltctl::pwm_command(m.value(), 100.0, &sat) == 51.0);
  CHECK(sat);
  CHECK(tiltctl::pwm_command(m.value(), -1.0, &sat) == 30.0);
  CHECK(sat);
  CHECK(tiltctl::pwm_command(m.value(), std::numeric_limits<double>::quiet_NaN(), &sat) == 30.0);
  CHECK(sat);
  tiltctl::pwm_command(m.value(), 1.5, &sat);
  CHECK_FALSE(sat);
  CHECK(tiltctl::pwm_output(m.value(), 80.0) == tiltctl::pwm_output(m.value(), 51.0));
}

TEST_CASE("thesis eq 6.7 tilt fit is decreasing; first-order maps invert exactly", "[dynamics]") {
  // α1(PWM) = 1.0501 PWM² − 13.1415 PWM + 18.1260, PWM in ms over the tested 1.65 … 2.35 ms;
  // its vertex (6.26 ms) is outside, so it is monotone (decreasing) there.
  const auto m = tiltctl::make_pwm_map(1.0501, -13.1415, 18.1260, 1.65, 2.35);
  REQUIRE(m.ok());
  CHECK_FALSE(m.value().increasing);
  for (int k = 0; k <= 20; ++k) {
    const double y = m.value().y_min + (m.value().y_max - m.value().y_min) * k / 20.0;
    CHECK(tiltctl::pwm_command(m.value(), y) == Approx(pwm_test_bisect(m.value(), y)).margin(1e-10));
  }
  const auto lin = tiltctl::make_pwm_map(0.0, 0.0822, -2.0675, 30.0, 51.0);
  REQUIRE(lin.ok());
  CHECK(tiltctl::pwm_command(lin.value(), 0.0822 * 45.0 - 2.0675) == Approx(45.0).epsilon(1e-14));
}

TEST_CASE("make_pwm_map refuses fits that are not monotone or ranges that are empty",
          "[dynamics]") {
  const auto vertex_inside = tiltctl::make_pwm_map(1.0, -4.0, 0.0, 0.0, 3.0);  // vertex at 2
  REQUIRE_FALSE(vertex_inside.ok());
  CHECK(std::string(vertex_inside.message()).find("not monotone") != std::string::npos);
  CHECK_FALSE(tiltctl::make_pwm_map(0.0, 0.0, 1.0, 0.0, 1.0).ok());  // constant
  CHECK_FALSE(tiltctl::make_pwm_map(0.0, 1.0, 0.0, 2.0, 1.0).ok());  // empty range
  CHECK_FALSE(tiltctl::make_pwm_map(std::nan(""), 1.0, 0.0, 0.0, 1.0).ok());
  // A vertex exactly at the end of the range is still monotone; the inverse reaches it.
  const auto edge = tiltctl::make_pwm_map(1.0, -4.0, 0.0, 2.0, 3.0);
  REQUIRE(edge.ok());
  CHECK(tiltctl::pwm_command(edge.value(), -4.0) == Approx(2.0).margin(1e-12));
}
