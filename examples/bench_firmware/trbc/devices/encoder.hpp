#pragma once
/// \file
/// `Encoder`: a joint's incremental encoder on a quadrature counter: count → angle [rad] and a
/// backward-difference rate [rad/s]. The arithmetic is that of the library's simulated encoder
/// (`tiltctl::sim::read_encoder`): angle = k·Δ with Δ = 2π/cpr rounded once, rate = Δk·Δ/dt
/// with the integer difference taken first, so a simulated run of the firmware and the
/// library's closed-loop simulation see the same numbers (tests/firmware/test_encoder.cpp).
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <string>

#include <tiltctl/core/result.hpp>

#include "trbc/hal/quad_counter.hpp"

namespace trbc::devices {

/// Counts per revolution and direction.
struct EncoderConfig {
  int counts_per_rev = 4000;  ///< edges per revolution (1000 lines × 4 in quadrature x4), > 0
  int sign = 1;  ///< +1, or −1 when the count runs against the joint's positive sense
};

/// One sample of the joint.
struct EncoderReading {
  double angle = 0;  ///< [rad] since zero()
  double rate = 0;   ///< [rad/s] backward difference over the time since the previous read
};

/// One encoder. Holds a non-owning pointer to its counter.
class Encoder {
 public:
  /// An unbound encoder (what a failed `make` holds); calls fail with ENODEV.
  Encoder() = default;

  /// \return a failure when counts_per_rev <= 0 or sign is not ±1. Design time.
  static tiltctl::Result<Encoder> make(hal::QuadCounter& counter, const EncoderConfig& config);

  /// Makes the present position angle 0; the next read's rate is 0 (no previous sample).
  /// Run time: noexcept.
  hal::IoStatus zero() noexcept;

  /// Reads the counter: angle = sign·k·Δ, rate = sign·(k − k_prev)·Δ/dt, where dt [s] is the
  /// time since the previous call (> 0); after a failed read the next successful one differences
  /// over the whole gap (the dts of the failed calls are added). The first read after zero()
  /// has rate 0. \return EINVAL for dt not finite and > 0 (nothing read), else the counter's
  /// status (`out` unchanged on failure). Run time: noexcept, no allocation.
  hal::IoStatus read(double dt, EncoderReading& out) noexcept;

  /// [rad] the angle of one count, Δ = 2π / counts_per_rev.
  double resolution() const noexcept { return resolution_; }
  /// The last count read.
  std::int64_t last_count() const noexcept { return previous_; }
  const EncoderConfig& config() const noexcept { return config_; }

 private:
  hal::QuadCounter* counter_ = nullptr;
  EncoderConfig config_;
  double resolution_ = 6.283185307179586476925 / 4000.0;
  std::int64_t previous_ = 0;
  double pending_dt_ = 0;
  bool has_previous_ = false;
};

// ---------------------------------------------------------------------------------------------

inline tiltctl::Result<Encoder> Encoder::make(hal::QuadCounter& counter,
                                              const EncoderConfig& config) {
  using R = tiltctl::Result<Encoder>;
  if (config.counts_per_rev <= 0) {
    return R::failure(tiltctl::Status::InvalidArgument,
                      tiltctl::detail::format("Encoder: counts_per_rev = %d must be > 0 (4 x "
                                              "lines per revolution in quadrature x4)",
                                              config.counts_per_rev));
  }
  if (config.sign != 1 && config.sign != -1) {
    return R::failure(tiltctl::Status::InvalidArgument,
                      tiltctl::detail::format("Encoder: sign = %d must be +1 or -1", config.sign));
  }
  Encoder e;
  e.counter_ = &counter;
  e.config_ = config;
  // The same expression as tiltctl::sim::QuadratureEncoder::resolution().
  e.resolution_ = 6.283185307179586476925 / static_cast<double>(config.counts_per_rev);
  return e;
}

inline hal::IoStatus Encoder::zero() noexcept {
  if (counter_ == nullptr) return hal::IoStatus::failure(ENODEV, "encoder zero: not made");
  const hal::IoStatus s = counter_->zero();
  if (s.ok()) {
    previous_ = 0;
    pending_dt_ = 0;
    has_previous_ = false;
  }
  return s;
}

inline hal::IoStatus Encoder::read(double dt, EncoderReading& out) noexcept {
  if (counter_ == nullptr) return hal::IoStatus::failure(ENODEV, "encoder read: not made");
  if (!std::isfinite(dt) || !(dt > 0)) return hal::IoStatus::failure(EINVAL, "encoder read: dt");
  std::int64_t k = 0;
  const hal::IoStatus s = counter_->read(k);
  if (!s.ok()) {
    pending_dt_ += dt;
    return s;
  }
  const double sign = static_cast<double>(config_.sign);
  out.angle = sign * (static_cast<double>(k) * resolution_);
  if (has_previous_) {
    const std::int64_t dk = k - previous_;  // integer difference first: exact
    out.rate = sign * (static_cast<double>(dk) * resolution_ / (pending_dt_ + dt));
  } else {
    out.rate = 0.0;
  }
  previous_ = k;
  pending_dt_ = 0;
  has_previous_ = true;
  return s;
}

}  // namespace trbc::devices
