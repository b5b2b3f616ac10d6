#pragma once

/// \file
/// Sensor models for closed-loop simulation: what the controller would read from the bench.
///   - `QuadratureEncoder`: an incremental encoder (counts from zero at power-up), its angle
///     and a backward-difference rate estimate, as the firmware computes them.
///   - `NoisyChannel`: value + constant bias + random-walk bias + white Gaussian noise.
/// A non-finite true value gives a NaN measurement (an invalid count for the encoder): the
/// consumer's NaN handling is then exercised instead of being hidden by the sensor model.
/// Set-up functions return `Result`; measurement functions are run time (noexcept, no
/// allocation, fixed time).

#include <cmath>
#include <cstdint>
#include <limits>

#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/sim/random.hpp"

namespace tiltctl::sim {

/// An incremental quadrature encoder. The count is relative to the angle at power-up
/// (`zero_angle`), and quantisation is by floor, as edges are counted when they are passed.
template <class Scalar = double>
struct QuadratureEncoder {
  /// The count that stands for "no valid count" (input not finite, or out of range).
  static constexpr std::int64_t invalid_count = std::numeric_limits<std::int64_t>::min();

  std::int64_t counts_per_rev = 4000;  ///< edges per revolution (1000 lines × 4 edges), > 0
  Scalar zero_angle = Scalar(0);       ///< [rad] the true angle at which the count is 0

  /// Δ = 2π / counts_per_rev [rad], the angle of one count.
  Scalar resolution() const noexcept;
  /// The count at the true angle `theta` [rad]: the largest k with angle(k) <= theta, that is
  /// floor((theta − zero_angle) / Δ) computed so that count(angle(k)) == k exactly.
  /// \return `invalid_count` when theta is not finite, or |theta − zero_angle| / Δ >= 2^(d−1)
  ///         with d the Scalar's mantissa digits (2^52 double, 2^23 float), where the Scalar can
  ///         no longer tell neighbouring counts apart.
  std::int64_t count(Scalar theta) const noexcept;
  /// [rad] the angle of count k: zero_angle + k Δ; NaN for `invalid_count`.
  Scalar angle(std::int64_t k) const noexcept;
  /// [rad] angle(count(theta)), the quantised angle: theta − Δ < measure(theta) <= theta; NaN
  /// when theta is not finite.
  Scalar measure(Scalar theta) const noexcept;
};

/// An encoder with `counts_per_rev` edges per revolution and count 0 at `zero_angle` [rad].
/// \return `InvalidArgument` when counts_per_rev <= 0 or zero_angle is not finite. Design time.
template <class Scalar = double>
Result<QuadratureEncoder<Scalar>> make_quadrature_encoder(std::int64_t counts_per_rev = 4000,
                                                          Scalar zero_angle = Scalar(0));

/// State of the backward-difference rate estimate. The default (previous count 0) is right at
/// power-up, where an incremental encoder reads 0 by definition.
struct EncoderRateState {
  std::int64_t previous_count = 0;  ///< the last valid count
  std::int64_t missed = 0;          ///< invalid samples since that count
};

/// Rate estimate from the count k of this sample [rad/s]:
/// (k − previous_count) Δ / ((missed + 1) Ts), the backward difference of successive quantised
/// angles. For θ(t) = ω t it is within Δ/Ts of ω. Run time.
/// \param Ts [s] sample period, > 0.
/// \return NaN when k is `invalid_count` (then `missed` counts it, and the next valid count is
///         differenced over the whole gap) or Ts is not finite and > 0 (state unchanged).
template <class Scalar>
Scalar encoder_rate(const QuadratureEncoder<Scalar>& encoder, EncoderRateState& state,
                    std::int64_t k, detail::NonDeduced<Scalar> Ts) noexcept;

/// What the firmware reads from the encoder in one sample.
template <class Scalar = double>
struct EncoderReading {
  std::int64_t count = 0;    ///< the count (`invalid_count` for a non-finite true angle)
  Scalar angle = Scalar(0);  ///< [rad] the quantised angle, NaN when invalid
  Scalar rate = Scalar(0);   ///< [rad/s] the backward-difference rate, NaN when invalid
};

/// One sample of the encoder at the true angle theta [rad]: count, angle and rate. Run time.
template <class Scalar>
EncoderReading<Scalar> read_encoder(const QuadratureEncoder<Scalar>& encoder,
                                    EncoderRateState& state, detail::NonDeduced<Scalar> theta,
                                    detail::NonDeduced<Scalar> Ts) noexcept;

/// A measured scalar y = value + bias + b + sigma n, with n ~ N(0, 1) per sample and b a random
/// walk: b(0) = 0, b(k+1) = b(k) + bias_walk_sigma √Ts n' (n' ~ N(0, 1)). All in the units of
/// the value (bias_walk_sigma per √s). Build with `make_noisy_channel`.
template <class Scalar = double>
struct NoisyChannel {
  Scalar sigma = Scalar(0);            ///< white-noise standard deviation, >= 0 (0: none)
  Scalar bias = Scalar(0);             ///< constant offset
  Scalar bias_walk_sigma = Scalar(0);  ///< [units/√s] random-walk intensity, >= 0 (0: off)
  Scalar Ts = Scalar(0);               ///< [s] sample period of the walk (> 0 when it is on)
};

/// The channel's run-time state: the random-walk part of the bias.
template <class Scalar = double>
struct NoisyChannelState {
  Scalar bias_walk = Scalar(0);  ///< b(k), in the units of the value
};

/// A noisy channel. \return `InvalidArgument` when sigma or bias_walk_sigma is negative or not
/// finite, bias is not finite, or the walk is on (bias_walk_sigma > 0) and Ts is not finite and
/// > 0. Design time.
template <class Scalar>
Result<NoisyChannel<Scalar>> make_noisy_channel(
    Scalar sigma, detail::NonDeduced<Scalar> bias = Scalar(0),
    detail::NonDeduced<Scalar> bias_walk_sigma = Scalar(0),
    detail::NonDeduced<Scalar> Ts = Scalar(0));

/// One measurement of `value`: y = value + (bias + b(k) + sigma n), then b advances one step.
/// Every call draws exactly two normals from `rng` (n, then n'), whatever the parameters and the
/// value, so that the noise of later samples and of other channels sharing the generator does
/// not depend on them. With sigma = 0, bias = 0 and the walk off, y == value exactly. Run time.
/// \return NaN when value is not finite (the draws and the walk step still happen).
template <class Scalar>
Scalar measure(const NoisyChannel<Scalar>& channel, NoisyChannelState<Scalar>& state, Rng& rng,
               detail::NonDeduced<Scalar> value) noexcept;

// ---------------------------------------------------------------------------------------------

template <class Scalar>
Scalar QuadratureEncoder<Scalar>::resolution() const noexcept {
  // In double, then rounded once: float and double encoders quantise alike.
  return static_cast<Scalar>(6.283185307179586476925 / static_cast<double>(counts_per_rev));
}

template <class Scalar>
Scalar QuadratureEncoder<Scalar>::angle(std::int64_t k) const noexcept {
  if (k == invalid_count) return std::numeric_limits<Scalar>::quiet_NaN();
  return zero_angle + static_cast<Scalar>(k) * resolution();
}

template <class Scalar>
std::int64_t QuadratureEncoder<Scalar>::count(Scalar theta) const noexcept {
  if (!std::isfinite(theta)) return invalid_count;
  const Scalar q = (theta - zero_angle) / resolution();
  constexpr Scalar limit = Scalar(std::int64_t(1) << (std::numeric_limits<Scalar>::digits - 1));
  if (!(std::fabs(q) < limit)) return invalid_count;
  std::int64_t k = static_cast<std::int64_t>(std::floor(q));
  // The division rounds: step to the count that angle() agrees with (at most one step in
  // practice; two bound the loop).
  for (int i = 0; i < 2 && angle(k) > theta; ++i) --k;
  for (int i = 0; i < 2 && angle(k + 1) <= theta; ++i) ++k;
  return k;
}

template <class Scalar>
Scalar QuadratureEncoder<Scalar>::measure(Scalar theta) const noexcept {
  return angle(count(theta));
}

template <class Scalar>
Result<QuadratureEncoder<Scalar>> make_quadrature_encoder(std::int64_t counts_per_rev,
                                                          Scalar zero_angle) {
  using Out = QuadratureEncoder<Scalar>;
  if (counts_per_rev <= 0) {
    return Result<Out>::failure(
        Status::InvalidArgument,
        detail::format("make_quadrature_encoder: counts_per_rev = %lld must be > 0 (4 x lines "
                       "per revolution for quadrature decoding)",
                       static_cast<long long>(counts_per_rev)));
  }
  if (!std::isfinite(zero_angle)) {
    return Result<Out>::failure(Status::InvalidArgument,
                                "make_quadrature_encoder: zero_angle must be finite");
  }
  Out encoder;
  encoder.counts_per_rev = counts_per_rev;
  encoder.zero_angle = zero_angle;
  return encoder;
}

template <class Scalar>
Scalar encoder_rate(const QuadratureEncoder<Scalar>& encoder, EncoderRateState& state,
                    std::int64_t k, detail::NonDeduced<Scalar> Ts) noexcept {
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  if (!std::isfinite(Ts) || !(Ts > Scalar(0))) return nan;
  if (k == QuadratureEncoder<Scalar>::invalid_count) {
    if (state.missed < std::numeric_limits<std::int32_t>::max()) ++state.missed;  // no overflow
    return nan;
  }
  // Integer difference first: exact, whatever the magnitude of the counts.
  const std::int64_t dk = k - state.previous_count;
  const Scalar dt = static_cast<Scalar>(state.missed + 1) * Ts;
  state.previous_count = k;
  state.missed = 0;
  return static_cast<Scalar>(dk) * encoder.resolution() / dt;
}

template <class Scalar>
EncoderReading<Scalar> read_encoder(const QuadratureEncoder<Scalar>& encoder,
                                    EncoderRateState& state, detail::NonDeduced<Scalar> theta,
                                    detail::NonDeduced<Scalar> Ts) noexcept {
  EncoderReading<Scalar> r;
  r.count = encoder.count(theta);
  r.angle = encoder.angle(r.count);
  r.rate = encoder_rate(encoder, state, r.count, Ts);
  return r;
}

template <class Scalar>
Result<NoisyChannel<Scalar>> make_noisy_channel(Scalar sigma, detail::NonDeduced<Scalar> bias,
                                                detail::NonDeduced<Scalar> bias_walk_sigma,
                                                detail::NonDeduced<Scalar> Ts) {
  using Out = NoisyChannel<Scalar>;
  auto fail = [](const char* what, Scalar v, const char* rule) {
    return Result<Out>::failure(Status::InvalidArgument,
                                detail::format("make_noisy_channel: %s = %g must be %s", what,
                                               static_cast<double>(v), rule));
  };
  if (!std::isfinite(sigma) || sigma < Scalar(0)) return fail("sigma", sigma, "finite and >= 0");
  if (!std::isfinite(bias)) return fail("bias", bias, "finite");
  if (!std::isfinite(bias_walk_sigma) || bias_walk_sigma < Scalar(0)) {
    return fail("bias_walk_sigma", bias_walk_sigma, "finite and >= 0");
  }
  if (bias_walk_sigma > Scalar(0) && (!std::isfinite(Ts) || !(Ts > Scalar(0)))) {
    return fail("Ts", Ts, "finite and > 0 when the bias walk is on");
  }
  Out channel;
  channel.sigma = sigma;
  channel.bias = bias;
  channel.bias_walk_sigma = bias_walk_sigma;
  channel.Ts = Ts;
  return channel;
}

template <class Scalar>
Scalar measure(const NoisyChannel<Scalar>& channel, NoisyChannelState<Scalar>& state, Rng& rng,
               detail::NonDeduced<Scalar> value) noexcept {
  const Scalar n = standard_normal<Scalar>(rng);
  const Scalar n_walk = standard_normal<Scalar>(rng);
  const Scalar offset = channel.bias + state.bias_walk + channel.sigma * n;
  if (channel.bias_walk_sigma > Scalar(0)) {
    state.bias_walk += channel.bias_walk_sigma * std::sqrt(channel.Ts) * n_walk;
  }
  if (!std::isfinite(value)) return std::numeric_limits<Scalar>::quiet_NaN();
  return value + offset;
}

}  // namespace tiltctl::sim
