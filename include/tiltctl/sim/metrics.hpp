#pragma once

/// \file
/// Metrics of a closed-loop trace, and a running accumulator for use inside the loop.
///
/// Trace metrics are design time (post-processing; they may allocate). A trace is a
/// `std::vector<Scalar>` of samples; t [s] holds the sample times (increasing) and y, r, u the
/// signals at those times, all of the same length. Sums are accumulated in double, also for
/// float traces. Conventions, the same for every function:
///   - invalid input (an empty trace, traces of different lengths, a negative band or window,
///     p outside [0, 100]) gives NaN, or false for the predicate `settled_over_last`;
///   - a NaN sample is not skipped: it gives NaN (it counts as outside every band).
///
/// `RunningStats` is run time: noexcept, fixed size, no allocation.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "tiltctl/core/types.hpp"

namespace tiltctl::sim {

/// Root mean square sqrt(Σ e_k² / n) of a signal, in its units.
template <class Scalar>
Scalar rms(const std::vector<Scalar>& e);

/// RMS of y − r (same length).
template <class Scalar>
Scalar rms_error(const std::vector<Scalar>& y, const std::vector<Scalar>& r);

/// max_k |e_k|.
template <class Scalar>
Scalar max_abs(const std::vector<Scalar>& e);

/// Overshoot of a step response from y_initial towards r_final, in the units of y (not percent):
/// max(0, max_k s (y_k − r_final)) with s = sign(r_final − y_initial), so it is >= 0 for steps
/// up and down alike. \return NaN when r_final == y_initial (no step direction).
template <class Scalar>
Scalar overshoot(const std::vector<Scalar>& y, detail::NonDeduced<Scalar> r_final,
                 detail::NonDeduced<Scalar> y_initial);

/// Settling time [s, in the time base of t]: the first sample time t_k after which
/// |y_j − r| <= band holds for every j >= k, to the end of the trace. Sample resolution: it is
/// at most one sample later than the continuous settling instant. Subtract the step time if t
/// does not start there. \return t_0 when the trace is inside the band throughout; NaN when
/// the last sample is outside it (never settles).
template <class Scalar>
Scalar settling_time(const std::vector<Scalar>& t, const std::vector<Scalar>& y,
                     detail::NonDeduced<Scalar> r, detail::NonDeduced<Scalar> band);
/// `settling_time` against a reference trajectory r_k (same length as y).
template <class Scalar>
Scalar settling_time(const std::vector<Scalar>& t, const std::vector<Scalar>& y,
                     const std::vector<Scalar>& r, detail::NonDeduced<Scalar> band);

/// True when |y_k − r| <= band for every sample with t_k >= t_last − window [s], and the
/// trace is at least `window` long (t_last − t_0 >= window).
template <class Scalar>
bool settled_over_last(const std::vector<Scalar>& t, const std::vector<Scalar>& y,
                       detail::NonDeduced<Scalar> r, detail::NonDeduced<Scalar> band,
                       detail::NonDeduced<Scalar> window);
/// `settled_over_last` against a reference trajectory r_k (same length as y).
template <class Scalar>
bool settled_over_last(const std::vector<Scalar>& t, const std::vector<Scalar>& y,
                       const std::vector<Scalar>& r, detail::NonDeduced<Scalar> band,
                       detail::NonDeduced<Scalar> window);

/// Largest distance of a sample outside [lo, hi]: max_k max(lo − u_k, u_k − hi, 0), in the
/// units of u; 0 when every sample is inside. \return NaN when lo > hi.
template <class Scalar>
Scalar constraint_violation(const std::vector<Scalar>& u, detail::NonDeduced<Scalar> lo,
                            detail::NonDeduced<Scalar> hi);

/// Control effort ∫u² dt = Ts Σ u_k² [units² s], exact for an input held over each sample.
/// \return NaN when Ts is not finite and > 0.
template <class Scalar>
Scalar control_effort(const std::vector<Scalar>& u, detail::NonDeduced<Scalar> Ts);

/// The p-th percentile, p in [0, 100], by linear interpolation between the sorted samples
/// x_(0) <= ... <= x_(n−1) at rank h = (n − 1) p / 100 (numpy's default): p = 50 is the
/// median, p = 100 the maximum, p = 0 the minimum.
template <class Scalar>
Scalar percentile(const std::vector<Scalar>& values, detail::NonDeduced<Scalar> p);

/// Median, 99th percentile and maximum of measured times (e.g. step latencies), in their units.
template <class Scalar = double>
struct LatencySummary {
  Scalar median = std::numeric_limits<Scalar>::quiet_NaN();  ///< percentile 50
  Scalar p99 = std::numeric_limits<Scalar>::quiet_NaN();     ///< percentile 99
  Scalar max = std::numeric_limits<Scalar>::quiet_NaN();     ///< percentile 100
};

/// The latency summary of `times` (NaN fields when empty or a time is NaN).
template <class Scalar>
LatencySummary<Scalar> summarize_latency(const std::vector<Scalar>& times);

/// Running count, mean, mean square, minimum and maximum of a signal, updated one sample at a
/// time inside the loop (Welford-style running means, which do not lose precision as the count
/// grows the way a running sum does). Fields are NaN until the first sample; a NaN sample makes
/// mean, mean_square, min and max NaN from then on (it is not hidden).
template <class Scalar = double>
struct RunningStats {
  std::int64_t count = 0;                                         ///< samples added
  Scalar mean = std::numeric_limits<Scalar>::quiet_NaN();         ///< Σ x / n
  Scalar mean_square = std::numeric_limits<Scalar>::quiet_NaN();  ///< Σ x² / n
  Scalar min = std::numeric_limits<Scalar>::quiet_NaN();          ///< smallest sample
  Scalar max = std::numeric_limits<Scalar>::quiet_NaN();          ///< largest sample
};

/// Adds one sample. Run time: noexcept, no allocation.
template <class Scalar>
void add_sample(RunningStats<Scalar>& stats, detail::NonDeduced<Scalar> x) noexcept;

/// sqrt(mean_square) of the samples so far; NaN before the first. Run time.
template <class Scalar>
Scalar rms(const RunningStats<Scalar>& stats) noexcept;

// ---------------------------------------------------------------------------------------------

}  // namespace tiltctl::sim

namespace tiltctl::detail {
template <class Scalar>
constexpr Scalar metric_nan() noexcept {
  return std::numeric_limits<Scalar>::quiet_NaN();
}
/// Index of the last sample outside the band, -1 if none; n when the inputs are invalid.
template <class Scalar, class RefAt>
std::ptrdiff_t last_outside_band(const std::vector<Scalar>& t, const std::vector<Scalar>& y,
                                 RefAt r_at, Scalar band) {
  const auto n = static_cast<std::ptrdiff_t>(y.size());
  if (n == 0 || t.size() != y.size() || !(band >= Scalar(0))) return n;
  for (std::ptrdiff_t k = n - 1; k >= 0; --k) {
    const auto i = static_cast<std::size_t>(k);
    if (!(std::fabs(y[i] - r_at(i)) <= band)) return k;  // NaN counts as outside
  }
  return -1;
}
template <class Scalar, class RefAt>
Scalar settling_time_impl(const std::vector<Scalar>& t, const std::vector<Scalar>& y, RefAt r_at,
                          Scalar band) {
  const std::ptrdiff_t k = last_outside_band(t, y, r_at, band);
  if (k >= static_cast<std::ptrdiff_t>(y.size()) - 1) return metric_nan<Scalar>();
  return t[static_cast<std::size_t>(k + 1)];
}
template <class Scalar, class RefAt>
bool settled_over_last_impl(const std::vector<Scalar>& t, const std::vector<Scalar>& y, RefAt r_at,
                            Scalar band, Scalar window) {
  if (y.empty() || t.size() != y.size() || !(band >= Scalar(0)) || !(window >= Scalar(0))) {
    return false;
  }
  const Scalar t_from = t.back() - window;
  if (!(t.front() <= t_from)) return false;  // the trace is shorter than the window
  for (std::size_t k = y.size(); k-- > 0 && t[k] >= t_from;) {
    if (!(std::fabs(y[k] - r_at(k)) <= band)) return false;
  }
  return true;
}
}  // namespace tiltctl::detail

namespace tiltctl::sim {

template <class Scalar>
Scalar rms(const std::vector<Scalar>& e) {
  if (e.empty()) return detail::metric_nan<Scalar>();
  double sum = 0.0;
  for (const Scalar v : e) sum += static_cast<double>(v) * static_cast<double>(v);
  return static_cast<Scalar>(std::sqrt(sum / static_cast<double>(e.size())));
}

template <class Scalar>
Scalar rms_error(const std::vector<Scalar>& y, const std::vector<Scalar>& r) {
  if (y.empty() || y.size() != r.size()) return detail::metric_nan<Scalar>();
  double sum = 0.0;
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double d = static_cast<double>(y[k]) - static_cast<double>(r[k]);
    sum += d * d;
  }
  return static_cast<Scalar>(std::sqrt(sum / static_cast<double>(y.size())));
}

template <class Scalar>
Scalar max_abs(const std::vector<Scalar>& e) {
  if (e.empty()) return detail::metric_nan<Scalar>();
  Scalar m = Scalar(0);
  for (const Scalar v : e) {
    if (std::isnan(v)) return detail::metric_nan<Scalar>();
    m = std::max(m, std::fabs(v));
  }
  return m;
}

template <class Scalar>
Scalar overshoot(const std::vector<Scalar>& y, detail::NonDeduced<Scalar> r_final,
                 detail::NonDeduced<Scalar> y_initial) {
  const Scalar step = r_final - y_initial;
  if (y.empty() || !std::isfinite(step) || step == Scalar(0)) return detail::metric_nan<Scalar>();
  const Scalar s = step > Scalar(0) ? Scalar(1) : Scalar(-1);
  Scalar worst = Scalar(0);
  for (const Scalar v : y) {
    if (std::isnan(v)) return detail::metric_nan<Scalar>();
    worst = std::max(worst, s * (v - r_final));
  }
  return worst;
}

template <class Scalar>
Scalar settling_time(const std::vector<Scalar>& t, const std::vector<Scalar>& y,
                     detail::NonDeduced<Scalar> r, detail::NonDeduced<Scalar> band) {
  return detail::settling_time_impl(
      t, y, [r](std::size_t) { return r; }, band);
}

template <class Scalar>
Scalar settling_time(const std::vector<Scalar>& t, const std::vector<Scalar>& y,
                     const std::vector<Scalar>& r, detail::NonDeduced<Scalar> band) {
  if (r.size() != y.size()) return detail::metric_nan<Scalar>();
  return detail::settling_time_impl(
      t, y, [&r](std::size_t k) { return r[k]; }, band);
}

template <class Scalar>
bool settled_over_last(const std::vector<Scalar>& t, const std::vector<Scalar>& y,
                       detail::NonDeduced<Scalar> r, detail::NonDeduced<Scalar> band,
                       detail::NonDeduced<Scalar> window) {
  return detail::settled_over_last_impl(
      t, y, [r](std::size_t) { return r; }, band, window);
}

template <class Scalar>
bool settled_over_last(const std::vector<Scalar>& t, const std::vector<Scalar>& y,
                       const std::vector<Scalar>& r, detail::NonDeduced<Scalar> band,
                       detail::NonDeduced<Scalar> window) {
  if (r.size() != y.size()) return false;
  return detail::settled_over_last_impl(
      t, y, [&r](std::size_t k) { return r[k]; }, band, window);
}

template <class Scalar>
Scalar constraint_violation(const std::vector<Scalar>& u, detail::NonDeduced<Scalar> lo,
                            detail::NonDeduced<Scalar> hi) {
  if (u.empty() || !(lo <= hi)) return detail::metric_nan<Scalar>();
  Scalar worst = Scalar(0);
  for (const Scalar v : u) {
    if (std::isnan(v)) return detail::metric_nan<Scalar>();
    worst = std::max(worst, std::max(lo - v, v - hi));
  }
  return worst;
}

template <class Scalar>
Scalar control_effort(const std::vector<Scalar>& u, detail::NonDeduced<Scalar> Ts) {
  if (u.empty() || !std::isfinite(Ts) || !(Ts > Scalar(0))) return detail::metric_nan<Scalar>();
  double sum = 0.0;
  for (const Scalar v : u) sum += static_cast<double>(v) * static_cast<double>(v);
  return static_cast<Scalar>(static_cast<double>(Ts) * sum);
}

template <class Scalar>
Scalar percentile(const std::vector<Scalar>& values, detail::NonDeduced<Scalar> p) {
  if (values.empty() || !(p >= Scalar(0) && p <= Scalar(100))) return detail::metric_nan<Scalar>();
  for (const Scalar v : values) {
    if (std::isnan(v)) return detail::metric_nan<Scalar>();
  }
  std::vector<Scalar> x = values;
  std::sort(x.begin(), x.end());
  const double h = static_cast<double>(x.size() - 1) * static_cast<double>(p) / 100.0;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, x.size() - 1);
  const double frac = h - static_cast<double>(lo);
  const double xl = static_cast<double>(x[lo]);
  return static_cast<Scalar>(xl + frac * (static_cast<double>(x[hi]) - xl));
}

template <class Scalar>
LatencySummary<Scalar> summarize_latency(const std::vector<Scalar>& times) {
  LatencySummary<Scalar> s;
  s.median = percentile(times, Scalar(50));
  s.p99 = percentile(times, Scalar(99));
  s.max = percentile(times, Scalar(100));
  return s;
}

template <class Scalar>
void add_sample(RunningStats<Scalar>& stats, detail::NonDeduced<Scalar> x) noexcept {
  if (stats.count == 0) {
    stats.count = 1;
    stats.mean = x;
    stats.mean_square = x * x;
    stats.min = x;
    stats.max = x;
    return;
  }
  ++stats.count;
  const Scalar n = static_cast<Scalar>(stats.count);
  stats.mean += (x - stats.mean) / n;
  stats.mean_square += (x * x - stats.mean_square) / n;
  // Once NaN, min and max stay NaN: comparisons with NaN are false.
  if (std::isnan(x) || x < stats.min) stats.min = x;
  if (std::isnan(x) || x > stats.max) stats.max = x;
}

template <class Scalar>
Scalar rms(const RunningStats<Scalar>& stats) noexcept {
  return std::sqrt(stats.mean_square);
}

}  // namespace tiltctl::sim
