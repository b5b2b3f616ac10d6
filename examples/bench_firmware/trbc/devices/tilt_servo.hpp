#pragma once
/// \file
/// `TiltServo`: one tilt mechanism's servo (HS-65MG class) on a PWM channel. The angle ↔ pulse
/// map is linear and configurable, calibrated on the bench: the thesis's own fit (eqs 6.7/6.8,
/// `tiltctl::bench::servo_fit`) is a polynomial of the pulse in ms whose angle unit the thesis
/// does not state (docs/bench.md), so it is not used here. The angle is clamped to the
/// mechanism's range below the controller.
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <string>

#include <tiltctl/core/result.hpp>

#include "trbc/hal/pwm_channel.hpp"

namespace trbc::devices {

/// A servo's frame, its linear map and its limits.
struct ServoConfig {
  std::uint64_t period_ns = 20'000'000;  ///< [ns] PWM frame (50 Hz, analog servo)
  double pulse_at_zero_us = 1500;        ///< [µs] pulse at tilt 0
  double us_per_rad = 572.96;  ///< [µs/rad] ≈ 10 µs/° (HS-65MG class); calibrate; < 0 reverses
  double min_angle = 0;        ///< [rad] the mechanism's range, lower end
  double max_angle = 0.3491;   ///< [rad] the mechanism's range, upper end (20°)
  double min_pulse_us = 900;   ///< [µs] the servo's pulse limits
  double max_pulse_us = 2100;  ///< [µs]
};

/// One tilt servo. Holds a non-owning pointer to its PWM channel.
class TiltServo {
 public:
  /// An unbound servo (what a failed `make` holds); calls fail with ENODEV.
  TiltServo() = default;

  /// Validates: finite values, us_per_rad != 0, min_angle < max_angle, min_pulse < max_pulse
  /// < period, and the pulses of the whole angle range inside [min_pulse, max_pulse].
  /// \return a failure naming the value and the limit. Design time.
  static tiltctl::Result<TiltServo> make(hal::PwmChannel& channel, const ServoConfig& config);

  /// configure(period, pulse of angle 0, clamped to the mechanism). Run time: noexcept.
  hal::IoStatus arm() noexcept;
  /// The pulse of angle 0 (clamped to the mechanism); arms first when not armed. Run time.
  hal::IoStatus neutral() noexcept;
  /// Commands `rad`, clamped to [min_angle, max_angle]; NaN gives the neutral angle. Both are
  /// reported by `last_clamped()`. \return EPERM before `arm()`. Run time: noexcept.
  hal::IoStatus set_angle(double rad) noexcept;

  /// [µs] the pulse of `rad` (clamped to the mechanism; neutral for NaN). Run time.
  double pulse_us_for(double rad) const noexcept;
  /// [rad] the angle of `pulse_us` by the linear map (not clamped). Run time.
  double angle_for(double pulse_us) const noexcept {
    return (pulse_us - config_.pulse_at_zero_us) / config_.us_per_rad;
  }
  bool last_clamped() const noexcept { return last_clamped_; }
  /// [µs] the last pulse commanded successfully (0 before any).
  double last_pulse_us() const noexcept { return last_pulse_us_; }
  bool armed() const noexcept { return armed_; }
  const ServoConfig& config() const noexcept { return config_; }

 private:
  double clamp_angle(double rad, bool& clamped) const noexcept;
  static std::uint64_t to_ns(double us) noexcept {
    return static_cast<std::uint64_t>(std::llround(us * 1000.0));
  }

  hal::PwmChannel* channel_ = nullptr;
  ServoConfig config_;
  bool armed_ = false;
  bool last_clamped_ = false;
  double last_pulse_us_ = 0;
};

// ---------------------------------------------------------------------------------------------

inline tiltctl::Result<TiltServo> TiltServo::make(hal::PwmChannel& channel,
                                                  const ServoConfig& config) {
  using R = tiltctl::Result<TiltServo>;
  auto fail = [](const std::string& m) {
    return R::failure(tiltctl::Status::InvalidArgument, "TiltServo: " + m);
  };
  const ServoConfig& c = config;
  for (double v : {c.pulse_at_zero_us, c.us_per_rad, c.min_angle, c.max_angle, c.min_pulse_us,
                   c.max_pulse_us}) {
    if (!std::isfinite(v)) return fail("all values must be finite");
  }
  if (c.period_ns == 0) return fail("period_ns must be > 0 (20000000 for 50 Hz)");
  if (c.us_per_rad == 0) return fail("us_per_rad must not be 0");
  if (!(c.min_angle < c.max_angle)) {
    return fail(tiltctl::detail::format("min_angle = %g rad must be below max_angle = %g rad",
                                        c.min_angle, c.max_angle));
  }
  if (!(c.min_pulse_us > 0) || !(c.min_pulse_us < c.max_pulse_us)) {
    return fail(tiltctl::detail::format("pulse limits %g-%g us: need 0 < min < max", c.min_pulse_us,
                                        c.max_pulse_us));
  }
  const double period_us = static_cast<double>(c.period_ns) * 1e-3;
  if (c.max_pulse_us >= period_us) {
    return fail(tiltctl::detail::format("max_pulse_us = %g does not fit in the period of %g us",
                                        c.max_pulse_us, period_us));
  }
  const double p_lo = c.pulse_at_zero_us + c.us_per_rad * c.min_angle;
  const double p_hi = c.pulse_at_zero_us + c.us_per_rad * c.max_angle;
  const double lo = std::fmin(p_lo, p_hi), hi = std::fmax(p_lo, p_hi);
  if (lo < c.min_pulse_us || hi > c.max_pulse_us) {
    return fail(tiltctl::detail::format(
        "angles %g-%g rad map to %g-%g us, outside the pulse limits %g-%g us; check "
        "pulse_at_zero_us and us_per_rad, or the mechanism's range",
        c.min_angle, c.max_angle, p_lo, p_hi, c.min_pulse_us, c.max_pulse_us));
  }
  TiltServo s;
  s.channel_ = &channel;
  s.config_ = c;
  return s;
}

inline double TiltServo::clamp_angle(double rad, bool& clamped) const noexcept {
  clamped = false;
  if (std::isnan(rad)) {
    clamped = true;
    rad = 0.0;
  }
  if (rad < config_.min_angle) {
    clamped = true;
    return config_.min_angle;
  }
  if (rad > config_.max_angle) {
    clamped = true;
    return config_.max_angle;
  }
  return rad;
}

inline double TiltServo::pulse_us_for(double rad) const noexcept {
  bool c = false;
  const double a = clamp_angle(rad, c);
  const double us = config_.pulse_at_zero_us + config_.us_per_rad * a;
  return std::fmin(std::fmax(us, config_.min_pulse_us), config_.max_pulse_us);
}

inline hal::IoStatus TiltServo::arm() noexcept {
  if (channel_ == nullptr) return hal::IoStatus::failure(ENODEV, "servo arm: not made");
  const double us = pulse_us_for(0.0);
  const hal::IoStatus s = channel_->configure(config_.period_ns, to_ns(us));
  if (s.ok()) {
    armed_ = true;
    last_pulse_us_ = us;
  }
  return s;
}

inline hal::IoStatus TiltServo::neutral() noexcept {
  if (channel_ == nullptr) return hal::IoStatus::failure(ENODEV, "servo neutral: not made");
  if (!armed_) return arm();
  return set_angle(0.0);
}

inline hal::IoStatus TiltServo::set_angle(double rad) noexcept {
  if (channel_ == nullptr) return hal::IoStatus::failure(ENODEV, "servo set_angle: not made");
  if (!armed_) return hal::IoStatus::failure(EPERM, "servo set_angle: arm() first");
  bool clamped = false;
  clamp_angle(rad, clamped);
  last_clamped_ = clamped;
  const double us = pulse_us_for(rad);
  const hal::IoStatus s = channel_->set_duty_ns(to_ns(us));
  if (s.ok()) last_pulse_us_ = us;
  return s;
}

}  // namespace trbc::devices
