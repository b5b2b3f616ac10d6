#pragma once

/// \file
/// Actuator-side models for closed-loop simulation: from the controller's command to what the
/// plant receives, per channel (N channels, in the units of the command).
///   - `Saturation`: clamp to [u_min, u_max], reporting which channels were cut and by how much.
///   - `RateLimit`: at most delta_max change per sample.
///   - `Quantizer`: round to the nearest multiple of a resolution (a DAC, a PWM step).
///   - `FirstOrderLag`: τ ẏ + y = u, discretised exactly for a held input (a = e^(−Ts/τ)); the
///     first-order `ServoModel` of dynamics (servo_model.hpp) without its limits, and it can be
///     built from such models.
///   - `ActuatorChain`: clamp → rate limit → quantise, in that order.
/// `make_*` take fixed-size N×1 vectors or expressions (`V::Constant(0.1)`), validate them and
/// return `Result` (design time). The step functions are run time: noexcept, fixed size, no
/// allocation; u_out may be the same object as u_cmd.
///
/// Non-finite commands: a channel whose command is NaN or ±inf is not applied. It holds its
/// output (the element's state; for `saturate` and `quantize` the value already in u_out, the
/// last applied one if u_out is kept between samples), the other channels are processed, and
/// the step returns `Status::InvalidArgument`. The plant never receives a NaN from them.

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

#include "tiltctl/core/result.hpp"
#include "tiltctl/core/status.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/servo_model.hpp"
#include "tiltctl/sim/detail/actuator_kernels.hpp"

namespace tiltctl::sim {

/// Per-channel bounds. Infinite bounds are allowed (one-sided or no limit).
template <class Scalar, int N>
struct Saturation {
  static_assert(N > 0, "run-time actuator models have compile-time sizes");
  Vector<Scalar, N> u_min = Vector<Scalar, N>::Constant(-std::numeric_limits<Scalar>::infinity());
  Vector<Scalar, N> u_max = Vector<Scalar, N>::Constant(std::numeric_limits<Scalar>::infinity());
};

/// What `saturate` cut.
template <class Scalar, int N>
struct SaturationReport {
  /// u_cmd − u_out per channel: > 0 cut at u_max, < 0 cut at u_min, 0 inside (and for a
  /// non-finite command, which is not applied).
  Vector<Scalar, N> excess = Vector<Scalar, N>::Zero();
  bool clipped = false;  ///< true when any channel was cut
};

/// Saturation with bounds u_min <= u_max (N). \return `InvalidArgument` for a NaN bound,
/// u_min(i) = +inf, u_max(i) = −inf or u_min(i) > u_max(i) (indices from 0). Design time.
template <class D1, class D2>
Result<Saturation<typename D1::Scalar, D1::RowsAtCompileTime>> make_saturation(
    const Eigen::MatrixBase<D1>& u_min_in, const Eigen::MatrixBase<D2>& u_max_in) {
  using Scalar = typename D1::Scalar;
  constexpr int N = D1::RowsAtCompileTime;
  detail::actuator_require_vector<D1, N>();
  detail::actuator_require_vector<D2, N>();
  using Out = Saturation<Scalar, N>;
  const Vector<Scalar, N> u_min = u_min_in, u_max = u_max_in;
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  std::string e = detail::actuator_check(
      "u_min", u_min, [&](Scalar v) { return std::isnan(v) || v == inf; }, "a number below +inf");
  if (e.empty()) {
    e = detail::actuator_check(
        "u_max", u_max, [&](Scalar v) { return std::isnan(v) || v == -inf; },
        "a number above -inf");
  }
  for (int i = 0; e.empty() && i < N; ++i) {
    if (u_min(i) > u_max(i)) {
      e = detail::format("u_min(%d) = %g > u_max(%d) = %g", i, static_cast<double>(u_min(i)), i,
                         static_cast<double>(u_max(i)));
    }
  }
  if (!e.empty()) return Result<Out>::failure(Status::InvalidArgument, "make_saturation: " + e);
  Out s;
  s.u_min = u_min;
  s.u_max = u_max;
  return s;
}

/// u_out = clamp(u_cmd, u_min, u_max) per channel, with what was cut in `report`. Run time.
/// \return `Ok`; `InvalidArgument` when a command is not finite (that channel of u_out kept).
template <class Scalar, int N>
Status saturate(const Saturation<Scalar, N>& saturation,
                const detail::NonDeduced<Vector<Scalar, N>>& u_cmd, Vector<Scalar, N>& u_out,
                SaturationReport<Scalar, N>& report) noexcept {
  Status status = Status::Ok;
  report.clipped = false;
  for (int i = 0; i < N; ++i) {
    const Scalar u = u_cmd(i);  // read before writing: u_out may alias u_cmd
    if (!std::isfinite(u)) {
      report.excess(i) = Scalar(0);
      status = Status::InvalidArgument;
      continue;
    }
    const Scalar c = detail::actuator_clamp(u, saturation.u_min(i), saturation.u_max(i));
    report.excess(i) = u - c;
    report.clipped = report.clipped || c != u;
    u_out(i) = c;
  }
  return status;
}

/// `saturate` without the report.
template <class Scalar, int N>
Status saturate(const Saturation<Scalar, N>& saturation,
                const detail::NonDeduced<Vector<Scalar, N>>& u_cmd,
                Vector<Scalar, N>& u_out) noexcept {
  SaturationReport<Scalar, N> report;
  return saturate(saturation, u_cmd, u_out, report);
}

/// Per-channel limit on the change between samples (a slew rate r [units/s] is delta_max = r Ts).
template <class Scalar, int N>
struct RateLimit {
  static_assert(N > 0, "run-time actuator models have compile-time sizes");
  /// [units per sample] > 0; +inf turns a channel's limit off.
  Vector<Scalar, N> delta_max =
      Vector<Scalar, N>::Constant(std::numeric_limits<Scalar>::infinity());
};

/// The rate limiter's state: its last output. Set it to the actuator's initial value (the trim)
/// before the first step; it starts at zero.
template <class Scalar, int N>
struct RateLimitState {
  Vector<Scalar, N> u_prev = Vector<Scalar, N>::Zero();  ///< output of the last sample
};

/// \return `InvalidArgument` when delta_max(i) is NaN or <= 0. Design time.
template <class D>
Result<RateLimit<typename D::Scalar, D::RowsAtCompileTime>> make_rate_limit(
    const Eigen::MatrixBase<D>& delta_max_in) {
  using Scalar = typename D::Scalar;
  constexpr int N = D::RowsAtCompileTime;
  detail::actuator_require_vector<D, N>();
  const Vector<Scalar, N> delta_max = delta_max_in;
  const std::string e = detail::actuator_check(
      "delta_max", delta_max, [](Scalar v) { return !(v > Scalar(0)); },
      "> 0 (+inf turns the limit off)");
  if (!e.empty()) {
    return Result<RateLimit<Scalar, N>>::failure(Status::InvalidArgument, "make_rate_limit: " + e);
  }
  RateLimit<Scalar, N> r;
  r.delta_max = delta_max;
  return r;
}

/// u_out = u_prev + clamp(u_cmd − u_prev, −delta_max, delta_max), exactly u_cmd when the change
/// is within the limit; then u_prev = u_out. Run time.
/// \return `Ok`; `InvalidArgument` when a command is not finite (that channel holds u_prev).
template <class Scalar, int N>
Status rate_limit_step(const RateLimit<Scalar, N>& limit, RateLimitState<Scalar, N>& state,
                       const detail::NonDeduced<Vector<Scalar, N>>& u_cmd,
                       Vector<Scalar, N>& u_out) noexcept {
  Status status = Status::Ok;
  bool limited = false;
  for (int i = 0; i < N; ++i) {
    const Scalar u = u_cmd(i);
    if (std::isfinite(u)) {
      state.u_prev(i) =
          detail::actuator_rate_limit(u, state.u_prev(i), limit.delta_max(i), limited);
    } else {
      status = Status::InvalidArgument;
    }
    u_out(i) = state.u_prev(i);
  }
  return status;
}

/// Per-channel resolution of the value the plant receives.
template <class Scalar, int N>
struct Quantizer {
  static_assert(N > 0, "run-time actuator models have compile-time sizes");
  Vector<Scalar, N> resolution = Vector<Scalar, N>::Zero();  ///< step, >= 0; 0: channel exact
};

/// \return `InvalidArgument` when resolution(i) is negative or not finite. Design time.
template <class D>
Result<Quantizer<typename D::Scalar, D::RowsAtCompileTime>> make_quantizer(
    const Eigen::MatrixBase<D>& resolution_in) {
  using Scalar = typename D::Scalar;
  constexpr int N = D::RowsAtCompileTime;
  detail::actuator_require_vector<D, N>();
  const Vector<Scalar, N> resolution = resolution_in;
  const std::string e = detail::actuator_check(
      "resolution", resolution, [](Scalar v) { return !std::isfinite(v) || v < Scalar(0); },
      "finite and >= 0 (0 turns quantisation off)");
  if (!e.empty()) {
    return Result<Quantizer<Scalar, N>>::failure(Status::InvalidArgument, "make_quantizer: " + e);
  }
  Quantizer<Scalar, N> q;
  q.resolution = resolution;
  return q;
}

/// u_out(i) = resolution(i) · round(u_cmd(i) / resolution(i)) (nearest, halves away from zero);
/// u_cmd(i) unchanged where resolution(i) = 0. Run time.
/// \return `Ok`; `InvalidArgument` when a command is not finite (that channel of u_out kept).
template <class Scalar, int N>
Status quantize(const Quantizer<Scalar, N>& quantizer,
                const detail::NonDeduced<Vector<Scalar, N>>& u_cmd,
                Vector<Scalar, N>& u_out) noexcept {
  Status status = Status::Ok;
  for (int i = 0; i < N; ++i) {
    const Scalar u = u_cmd(i);
    if (std::isfinite(u)) {
      u_out(i) = detail::actuator_quantize(u, quantizer.resolution(i));
    } else {
      status = Status::InvalidArgument;
    }
  }
  return status;
}

/// τ ẏ + y = u per channel, for u held over each sample of Ts (a motor or servo lag in the
/// command's units: the first-order `ServoModel` without limits, one τ per channel).
template <class Scalar, int N>
struct FirstOrderLag {
  static_assert(N > 0, "run-time actuator models have compile-time sizes");
  Vector<Scalar, N> tau = Vector<Scalar, N>::Zero();  ///< [s] time constants, >= 0 (0: no lag)
  Vector<Scalar, N> a = Vector<Scalar, N>::Zero();    ///< e^(−Ts/τ), 0 where τ = 0
  Scalar Ts = Scalar(0);                              ///< [s] sample period
};

/// The lag's state: its output y. Set it to the initial actuator value; it starts at zero.
template <class Scalar, int N>
struct FirstOrderLagState {
  Vector<Scalar, N> y = Vector<Scalar, N>::Zero();  ///< output after the last sample
};

/// Exact discretisation at Ts [s]: a = e^(−Ts/τ) (computed in double).
/// \return `InvalidArgument` when tau(i) is negative or not finite, or Ts is not finite and > 0.
/// Design time.
template <class D>
Result<FirstOrderLag<typename D::Scalar, D::RowsAtCompileTime>> make_first_order_lag(
    const Eigen::MatrixBase<D>& tau_in, typename D::Scalar Ts) {
  using Scalar = typename D::Scalar;
  constexpr int N = D::RowsAtCompileTime;
  detail::actuator_require_vector<D, N>();
  using Out = FirstOrderLag<Scalar, N>;
  const Vector<Scalar, N> tau = tau_in;
  std::string e;
  if (!std::isfinite(Ts) || !(Ts > Scalar(0))) {
    e = detail::format("Ts = %g s must be finite and > 0", static_cast<double>(Ts));
  } else {
    e = detail::actuator_check(
        "tau", tau, [](Scalar v) { return !std::isfinite(v) || v < Scalar(0); },
        "finite and >= 0 s (0: no lag)");
  }
  if (!e.empty())
    return Result<Out>::failure(Status::InvalidArgument, "make_first_order_lag: " + e);
  Out lag;
  lag.tau = tau;
  lag.Ts = Ts;
  for (int i = 0; i < N; ++i) {
    const double t = static_cast<double>(tau(i));
    lag.a(i) = t > 0.0 ? static_cast<Scalar>(std::exp(-static_cast<double>(Ts) / t)) : Scalar(0);
  }
  return lag;
}

/// The lags of N first-order servo models (`ServoModel::first_order(τ)`; `ServoKind::None` is
/// τ = 0, no lag): the same τ ẏ + y = u as the servo model's `servo_step`, per channel and
/// without the angle/rate limits (put a `Saturation` or `RateLimit` before it for those).
/// \return `InvalidArgument` for a second-order model (it has two states per channel: use
/// `discretize_servo`/`servo_step`), or as the τ-vector form does. Design time.
template <class Scalar, std::size_t N>
Result<FirstOrderLag<Scalar, static_cast<int>(N)>> make_first_order_lag(
    const std::array<ServoModel<Scalar>, N>& servos, detail::NonDeduced<Scalar> Ts) {
  constexpr int n = static_cast<int>(N);
  using Out = FirstOrderLag<Scalar, n>;
  Vector<Scalar, n> tau;
  for (int i = 0; i < n; ++i) {
    const ServoModel<Scalar>& s = servos[static_cast<std::size_t>(i)];
    if (s.kind == ServoKind::SecondOrder) {
      return Result<Out>::failure(
          Status::InvalidArgument,
          detail::format("make_first_order_lag: servos[%d] is second order; a lag takes first-order "
                         "or no servo models (use discretize_servo for the second order)",
                         i));
    }
    tau(i) = s.kind == ServoKind::FirstOrder ? s.tau : Scalar(0);
  }
  return make_first_order_lag(tau, Ts);
}

/// y ← u + a (y − u), then y_out = y: the continuous lag's value at the end of a sample over
/// which u was held (a unit step from rest gives 1 − a^k after k steps). Run time.
/// \return `Ok`; `InvalidArgument` when a command is not finite (that channel holds y).
template <class Scalar, int N>
Status lag_step(const FirstOrderLag<Scalar, N>& lag, FirstOrderLagState<Scalar, N>& state,
                const detail::NonDeduced<Vector<Scalar, N>>& u, Vector<Scalar, N>& y_out) noexcept {
  Status status = Status::Ok;
  for (int i = 0; i < N; ++i) {
    const Scalar ui = u(i);
    if (std::isfinite(ui)) {
      // u + a (y − u): stays exactly at u once there, and is exactly u when a = 0.
      state.y(i) = ui + lag.a(i) * (state.y(i) - ui);
    } else {
      status = Status::InvalidArgument;
    }
    y_out(i) = state.y(i);
  }
  return status;
}

/// Clamp → rate limit → quantise. The rate limiter keeps the unquantised value as its state, so
/// a delta_max below half a resolution step still moves the output in the end. Quantisation
/// comes last and may leave the bounds by up to half a step unless the finite bounds are
/// multiples of the resolution.
template <class Scalar, int N>
struct ActuatorChain {
  Saturation<Scalar, N> saturation{};  ///< first
  RateLimit<Scalar, N> rate_limit{};   ///< second
  Quantizer<Scalar, N> quantizer{};    ///< last
};

/// The chain's state is its rate limiter's (the clamped, rate-limited, unquantised value).
template <class Scalar, int N>
using ActuatorChainState = RateLimitState<Scalar, N>;

/// What the chain did in one sample.
template <class Scalar, int N>
struct ActuatorChainReport {
  SaturationReport<Scalar, N> saturation{};  ///< what the clamp cut
  bool rate_limited = false;                 ///< true when any channel hit its rate limit
};

/// The chain from its three parts' parameters (N each; validated as by `make_saturation`,
/// `make_rate_limit`, `make_quantizer`; the message names this function). Design time.
template <class D1, class D2, class D3, class D4>
Result<ActuatorChain<typename D1::Scalar, D1::RowsAtCompileTime>> make_actuator_chain(
    const Eigen::MatrixBase<D1>& u_min, const Eigen::MatrixBase<D2>& u_max,
    const Eigen::MatrixBase<D3>& delta_max, const Eigen::MatrixBase<D4>& resolution) {
  using Out = ActuatorChain<typename D1::Scalar, D1::RowsAtCompileTime>;
  const char* me = "make_actuator_chain";
  auto s = make_saturation(u_min, u_max);
  if (!s.ok()) return detail::relabel_failure<Out>(s, "make_saturation", me);
  auto r = make_rate_limit(delta_max);
  if (!r.ok()) return detail::relabel_failure<Out>(r, "make_rate_limit", me);
  auto q = make_quantizer(resolution);
  if (!q.ok()) return detail::relabel_failure<Out>(q, "make_quantizer", me);
  return Out{s.value(), r.value(), q.value()};
}

/// One sample of the chain, with what the clamp and the rate limit did in `report`. Run time.
/// \return `Ok`; `InvalidArgument` when a command is not finite: that channel repeats its last
///         output (the quantised state) and its state is unchanged.
template <class Scalar, int N>
Status actuator_chain_step(const ActuatorChain<Scalar, N>& chain,
                           ActuatorChainState<Scalar, N>& state,
                           const detail::NonDeduced<Vector<Scalar, N>>& u_cmd,
                           Vector<Scalar, N>& u_out,
                           ActuatorChainReport<Scalar, N>& report) noexcept {
  Status status = Status::Ok;
  report.saturation.clipped = false;
  report.rate_limited = false;
  for (int i = 0; i < N; ++i) {
    const Scalar u = u_cmd(i);
    if (std::isfinite(u)) {
      const Scalar c =
          detail::actuator_clamp(u, chain.saturation.u_min(i), chain.saturation.u_max(i));
      report.saturation.excess(i) = u - c;
      report.saturation.clipped = report.saturation.clipped || c != u;
      state.u_prev(i) = detail::actuator_rate_limit(
          c, state.u_prev(i), chain.rate_limit.delta_max(i), report.rate_limited);
    } else {
      report.saturation.excess(i) = Scalar(0);
      status = Status::InvalidArgument;
    }
    // The output is a function of the state, so a held channel repeats its last output exactly.
    u_out(i) = detail::actuator_quantize(state.u_prev(i), chain.quantizer.resolution(i));
  }
  return status;
}

/// `actuator_chain_step` without the report.
template <class Scalar, int N>
Status actuator_chain_step(const ActuatorChain<Scalar, N>& chain,
                           ActuatorChainState<Scalar, N>& state,
                           const detail::NonDeduced<Vector<Scalar, N>>& u_cmd,
                           Vector<Scalar, N>& u_out) noexcept {
  ActuatorChainReport<Scalar, N> report;
  return actuator_chain_step(chain, state, u_cmd, u_out, report);
}

}  // namespace tiltctl::sim
