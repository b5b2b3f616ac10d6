#pragma once
/// \file
/// `Esc`: one motor's electronic speed controller on a PWM channel. Thrust [N] ↔ pulse [µs]
/// through the thesis's static fit (eqs 6.2/6.3, `tiltctl::bench::esc_fit`: thrust of the pulse
/// in % of the 3333 µs period, identified on 1000–1700 µs), with the pulse clamped to the
/// fitted range, below the controller. Arming holds the idle pulse (never start with a high
/// pulse: an ESC may enter its calibration mode).
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <string>

#include <tiltctl/bench/parameters.hpp>
#include <tiltctl/core/result.hpp>
#include <tiltctl/dynamics/pwm_map.hpp>

#include "trbc/hal/pwm_channel.hpp"

namespace trbc::devices {

/// An ESC's PWM frame, pulse limits and thrust map.
struct EscConfig {
  std::uint64_t period_ns = 3'333'333;  ///< [ns] PWM period (300 Hz)
  double min_pulse_us = 1000;           ///< [µs] lowest commanded pulse (fit range start)
  double max_pulse_us = 1700;           ///< [µs] highest commanded pulse (fit range end)
  double idle_pulse_us = 1000;          ///< [µs] arming / idle pulse, <= min_pulse_us
  /// thrust [N] of the pulse in % of the period (x: %, y: N): `tiltctl::bench::esc_fit`.
  tiltctl::PwmMap<double> map;
};

/// The thesis's ESC of motor 0 or 1: 300 Hz, 1000–1700 µs, idle 1000 µs, fit 6.2 / 6.3.
/// \return the `esc_fit` failure for another motor. Design time.
tiltctl::Result<EscConfig> thesis_esc_config(int motor);

/// One ESC. Holds a non-owning pointer to its PWM channel (which must outlive it).
class Esc {
 public:
  /// An unbound ESC (what a failed `make` holds); calls fail with ENODEV.
  Esc() = default;

  /// Validates the configuration: finite pulses, min < max, 0 < idle <= min, max below the
  /// period, and the map's fitted command range covering [min, max] (in % of the period).
  /// \return a failure saying which value is wrong and how. Design time.
  static tiltctl::Result<Esc> make(hal::PwmChannel& channel, const EscConfig& config);

  /// Starts the output at the idle pulse: configure(period, idle). Hold it for the ESC's
  /// wake-up time (about 3 s) before commanding thrust. Run time: noexcept.
  hal::IoStatus arm() noexcept;
  /// Commands the pulse of `newton` [N] from the fit, clamped to [min, max] pulse; NaN gives
  /// the idle pulse. Both are reported by `last_clamped()`.
  /// \return EPERM before `arm()`, else the channel's status. Run time: noexcept.
  hal::IoStatus set_thrust(double newton) noexcept;
  /// The idle pulse (arms first when not armed). Run time.
  hal::IoStatus idle() noexcept;

  /// [µs] the pulse `set_thrust(newton)` commands (idle for NaN). Run time.
  double pulse_us_for(double newton) const noexcept;
  /// [N] the fitted thrust at `pulse_us` (the pulse clamped to the fitted range). Run time.
  double thrust_for(double pulse_us) const noexcept;
  /// True when the last `set_thrust` was clamped (outside the range, or NaN).
  bool last_clamped() const noexcept { return last_clamped_; }
  /// [µs] the last pulse commanded successfully (0 before any).
  double last_pulse_us() const noexcept { return last_pulse_us_; }
  /// True after a successful `arm()`.
  bool armed() const noexcept { return armed_; }
  const EscConfig& config() const noexcept { return config_; }

 private:
  double pulse_for(double newton, bool& clamped) const noexcept;
  double period_us() const noexcept { return static_cast<double>(config_.period_ns) * 1e-3; }
  static std::uint64_t to_ns(double us) noexcept {
    return static_cast<std::uint64_t>(std::llround(us * 1000.0));
  }
  hal::IoStatus command(double pulse_us) noexcept;

  hal::PwmChannel* channel_ = nullptr;
  EscConfig config_;
  bool armed_ = false;
  bool last_clamped_ = false;
  double last_pulse_us_ = 0;
};

// ---------------------------------------------------------------------------------------------

inline tiltctl::Result<EscConfig> thesis_esc_config(int motor) {
  auto fit = tiltctl::bench::esc_fit<double>(motor);
  if (!fit.ok()) return tiltctl::detail::forward_failure<EscConfig>(fit, "thesis_esc_config");
  EscConfig c;
  c.map = fit.value();
  return c;
}

inline tiltctl::Result<Esc> Esc::make(hal::PwmChannel& channel, const EscConfig& config) {
  using R = tiltctl::Result<Esc>;
  auto fail = [](const std::string& m) {
    return R::failure(tiltctl::Status::InvalidArgument, "Esc: " + m);
  };
  const EscConfig& c = config;
  if (c.period_ns == 0) return fail("period_ns must be > 0 (3333333 for 300 Hz)");
  if (!std::isfinite(c.min_pulse_us) || !std::isfinite(c.max_pulse_us) ||
      !std::isfinite(c.idle_pulse_us)) {
    return fail("pulses must be finite");
  }
  if (!(c.min_pulse_us < c.max_pulse_us)) {
    return fail(tiltctl::detail::format("min_pulse_us = %g must be below max_pulse_us = %g",
                                        c.min_pulse_us, c.max_pulse_us));
  }
  if (!(c.idle_pulse_us > 0) || c.idle_pulse_us > c.min_pulse_us) {
    return fail(tiltctl::detail::format(
        "idle_pulse_us = %g must be in (0, min_pulse_us = %g]: idle must not produce thrust",
        c.idle_pulse_us, c.min_pulse_us));
  }
  const double period_us = static_cast<double>(c.period_ns) * 1e-3;
  if (c.max_pulse_us >= period_us) {
    return fail(tiltctl::detail::format("max_pulse_us = %g does not fit in the period of %g us",
                                        c.max_pulse_us, period_us));
  }
  if (!c.map.increasing) return fail("the thrust map must increase with the pulse");
  const double lo = 100.0 * c.min_pulse_us / period_us, hi = 100.0 * c.max_pulse_us / period_us;
  // The ns period rounds 10/3 ms (3333333 ns): allow that relative rounding (1e-6).
  const double tol = 1e-6 * hi;
  if (lo < c.map.x_min - tol || hi > c.map.x_max + tol) {
    return fail(tiltctl::detail::format(
        "pulses %g-%g us are %g-%g %% of the period, outside the map's fitted range %g-%g %%; "
        "narrow the pulse range or refit",
        c.min_pulse_us, c.max_pulse_us, lo, hi, c.map.x_min, c.map.x_max));
  }
  Esc e;
  e.channel_ = &channel;
  e.config_ = c;
  return e;
}

inline double Esc::pulse_for(double newton, bool& clamped) const noexcept {
  if (std::isnan(newton)) {
    clamped = true;
    return config_.idle_pulse_us;
  }
  bool sat = false;
  const double pct = tiltctl::pwm_command(config_.map, newton, &sat);
  double us = pct * period_us() / 100.0;
  if (us < config_.min_pulse_us) {
    us = config_.min_pulse_us;
    sat = true;
  } else if (us > config_.max_pulse_us) {
    us = config_.max_pulse_us;
    sat = true;
  }
  clamped = sat;
  return us;
}

inline double Esc::pulse_us_for(double newton) const noexcept {
  bool c = false;
  return pulse_for(newton, c);
}

inline double Esc::thrust_for(double pulse_us) const noexcept {
  return tiltctl::pwm_output(config_.map, 100.0 * pulse_us / period_us());
}

inline hal::IoStatus Esc::command(double pulse_us) noexcept {
  const hal::IoStatus s = channel_->set_duty_ns(to_ns(pulse_us));
  if (s.ok()) last_pulse_us_ = pulse_us;
  return s;
}

inline hal::IoStatus Esc::arm() noexcept {
  if (channel_ == nullptr) return hal::IoStatus::failure(ENODEV, "esc arm: not made");
  const hal::IoStatus s = channel_->configure(config_.period_ns, to_ns(config_.idle_pulse_us));
  if (s.ok()) {
    armed_ = true;
    last_pulse_us_ = config_.idle_pulse_us;
  }
  return s;
}

inline hal::IoStatus Esc::set_thrust(double newton) noexcept {
  if (channel_ == nullptr) return hal::IoStatus::failure(ENODEV, "esc set_thrust: not made");
  if (!armed_) return hal::IoStatus::failure(EPERM, "esc set_thrust: arm() first");
  bool clamped = false;
  const double us = pulse_for(newton, clamped);
  last_clamped_ = clamped;
  return command(us);
}

inline hal::IoStatus Esc::idle() noexcept {
  if (channel_ == nullptr) return hal::IoStatus::failure(ENODEV, "esc idle: not made");
  if (!armed_) return arm();
  return command(config_.idle_pulse_us);
}

}  // namespace trbc::devices
