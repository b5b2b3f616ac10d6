#pragma once

/// \file
/// Monotone polynomial maps between an actuator's command signal (pulse width, duty cycle) and
/// what it produces (thrust, tilt angle), as identified by static tests in thesis ch. VI
/// (eqs 6.2, 6.3: thrust of PWM, first and second order; 6.7, 6.8: tilt angle of PWM). Built
/// once and validated at design time; evaluation and inversion are run time.

#include <algorithm>
#include <cmath>
#include <string>

#include "tiltctl/core/result.hpp"

namespace tiltctl {

/// y = c2 x² + c1 x + c0 on the fitted command range [x_min, x_max], strictly monotone there.
/// Units are the caller's (e.g. x in µs or % duty, y in N or rad); the thesis fits are only
/// valid inside the range they were identified on, so both directions clamp to it.
template <class Scalar = double>
struct PwmMap {
  Scalar c2 = Scalar(0), c1 = Scalar(1), c0 = Scalar(0);  ///< polynomial coefficients
  Scalar x_min = Scalar(0), x_max = Scalar(1);            ///< command range, x_min < x_max
  Scalar y_min = Scalar(0), y_max = Scalar(1);            ///< output range: y over [x_min, x_max]
  bool increasing = true;                                 ///< dy/dx > 0 on the range
};

/// Builds and validates a map (first order when c2 = 0).
/// \return `InvalidArgument` when a value is not finite, x_min >= x_max, or the map is not
///         strictly monotone over [x_min, x_max] (its vertex −c1/(2 c2) lies inside, or it is
///         constant): a non-monotone fit has no unique command for an output. Design time.
template <class Scalar>
Result<PwmMap<Scalar>> make_pwm_map(Scalar c2, Scalar c1, Scalar c0, Scalar x_min, Scalar x_max) {
  using Out = PwmMap<Scalar>;
  auto fail = [](const std::string& e) {
    return Result<Out>::failure(Status::InvalidArgument, "make_pwm_map: " + e);
  };
  const double v[5] = {static_cast<double>(c2), static_cast<double>(c1), static_cast<double>(c0),
                       static_cast<double>(x_min), static_cast<double>(x_max)};
  for (double x : v) {
    if (!std::isfinite(x)) return fail("coefficients and range must be finite");
  }
  if (!(x_min < x_max)) {
    return fail(detail::format("command range [%g, %g] is empty; give x_min < x_max", v[3], v[4]));
  }
  // dy/dx = 2 c2 x + c1 is linear in x: monotone on the range iff it has one strict sign at
  // both ends (a zero at an end is allowed only if the other end is non-zero with that sign).
  const double d_lo = 2.0 * v[0] * v[3] + v[1], d_hi = 2.0 * v[0] * v[4] + v[1];
  const bool up = d_lo >= 0.0 && d_hi >= 0.0 && (d_lo > 0.0 || d_hi > 0.0);
  const bool down = d_lo <= 0.0 && d_hi <= 0.0 && (d_lo < 0.0 || d_hi < 0.0);
  if (!up && !down) {
    return fail(detail::format("y = %g x^2 + %g x + %g is not monotone on [%g, %g] (slope %g at "
                               "x_min, %g at x_max); restrict the range to one side of the vertex",
                               v[0], v[1], v[2], v[3], v[4], d_lo, d_hi));
  }
  Out m;
  m.c2 = c2;
  m.c1 = c1;
  m.c0 = c0;
  m.x_min = x_min;
  m.x_max = x_max;
  m.increasing = up;
  const Scalar y_lo = (c2 * x_min + c1) * x_min + c0, y_hi = (c2 * x_max + c1) * x_max + c0;
  m.y_min = std::min(y_lo, y_hi);
  m.y_max = std::max(y_lo, y_hi);
  return m;
}

/// Output for a command, the command clamped to [x_min, x_max]. Run time: noexcept.
template <class Scalar>
Scalar pwm_output(const PwmMap<Scalar>& map, Scalar x) noexcept {
  const Scalar xc = std::min(std::max(x, map.x_min), map.x_max);
  return (map.c2 * xc + map.c1) * xc + map.c0;
}

/// Command that produces output y, y clamped to [y_min, y_max] (so the command stays inside the
/// fitted range). A non-finite y gives the command of y_min. \param[out] saturated (optional)
/// set when y was outside the output range or not finite. Run time: noexcept, no allocation.
template <class Scalar>
Scalar pwm_command(const PwmMap<Scalar>& map, Scalar y, bool* saturated = nullptr) noexcept {
  const bool below = !std::isfinite(static_cast<double>(y)) || y < map.y_min;
  const bool above = !below && y > map.y_max;
  if (saturated != nullptr) *saturated = below || above;
  // At a saturated end the command is that end of the range, exactly.
  if (below) return map.increasing ? map.x_min : map.x_max;
  if (above) return map.increasing ? map.x_max : map.x_min;
  const Scalar yc = y;
  Scalar x;
  if (map.c2 == Scalar(0)) {
    x = (yc - map.c0) / map.c1;
  } else {
    // c2 x² + c1 x + (c0 − y) = 0; the root on the monotone branch is the one where the slope
    // 2 c2 x + c1 = ±√disc has the map's sign. Written without cancellation (Numerical Recipes
    // §5.6): q = −(c1 + sgn·√disc)/2, roots q/c2 and (c0 − y)/q.
    const Scalar c = map.c0 - yc;
    const Scalar disc = std::max(Scalar(0), map.c1 * map.c1 - Scalar(4) * map.c2 * c);
    const Scalar sq = std::sqrt(disc);
    const Scalar slope = map.increasing ? sq : -sq;  // 2 c2 x + c1 at the wanted root
    // x = (slope − c1) / (2 c2); when slope and c1 nearly cancel use x = 2c / (−c1 − slope).
    const Scalar den = -map.c1 - slope;
    x = std::abs(slope - map.c1) >= std::abs(den) ? (slope - map.c1) / (Scalar(2) * map.c2)
                                                  : Scalar(2) * c / den;
  }
  return std::min(std::max(x, map.x_min), map.x_max);
}

}  // namespace tiltctl
