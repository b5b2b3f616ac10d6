#pragma once
// Per-call latency measurement shared by the Google Benchmark suites (docs/benchmarks.md).
//
// The method: a benchmark iteration is one pass over a sequence of calls (a closed loop, a QP
// sequence, a set of inputs). Every call of the pass is timed `repeats` times from the same
// run-time state — the state is copied before each repeat, outside the timed region, so a warm
// start, an integrator or an observer state is the same for every repeat — and the minimum is
// kept. The counters are the median, p99 and max over the per-call minima of the pass, in µs:
// "max" is the slowest call of the pass (its best of `repeats`, which removes preemptions and
// timer interrupts of this shared machine, not the cost of the call's own data).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

namespace tiltctl_bench {

using Clock = std::chrono::steady_clock;

/// The q-quantile (0 < q <= 1) of v by the nearest-rank rule; q = 1 is the max.
inline double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::min(rank == 0 ? 0 : rank - 1, v.size() - 1)];
}

/// Times `call(work)` `repeats` times, each from a copy of `work` as it is on entry (kept in
/// `saved`, outside the timed region), and returns the fastest in µs. On return `work` holds
/// the state after the last repeat, i.e. after one call.
template <class Work, class Call>
double best_of(int repeats, Work& work, Work& saved, Call&& call) {
  saved = work;
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    work = saved;
    const auto t0 = Clock::now();
    call(work);
    const auto t1 = Clock::now();
    best = std::min(best, std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  return best;
}

/// Publishes median_us, p99_us and max_us of the per-call times of one pass.
inline void report_latency(benchmark::State& state, const std::vector<double>& per_call_us) {
  state.counters["median_us"] = percentile(per_call_us, 0.5);
  state.counters["p99_us"] = percentile(per_call_us, 0.99);
  state.counters["max_us"] = percentile(per_call_us, 1.0);
}

/// A pass of `calls` calls `call(work, k)`, k = 0 … calls − 1, on a run-time state `work`
/// that each call carries on; every call is the best of `repeats` (best_of). Use with
/// Iterations(1) and UseManualTime(): the time column is the mean of the per-call minima, the
/// counters their median, p99 and max.
template <class Work, class Call>
void timed_pass(benchmark::State& state, int calls, int repeats, Work& work, Call&& call) {
  std::vector<double> per_call(static_cast<std::size_t>(calls));
  Work saved = work;
  for (auto _ : state) {
    double sum = 0;
    for (int k = 0; k < calls; ++k) {
      const double t = best_of(repeats, work, saved, [&](Work& w) { call(w, k); });
      per_call[static_cast<std::size_t>(k)] = t;
      sum += t;
    }
    state.SetIterationTime(1e-6 * sum / calls);
  }
  report_latency(state, per_call);
}

/// A benchmark whose one iteration is one pass (Iterations(1)), its time column in ms.
struct Pass {
  const char* name;
  void (*run)(benchmark::State&);
};

/// Registers every pass of `passes`; for a namespace-scope `const bool registered = …`.
template <std::size_t N>
bool register_passes(const Pass (&passes)[N]) {
  for (const Pass& p : passes)
    benchmark::RegisterBenchmark(p.name, p.run)->Iterations(1)->Unit(benchmark::kMillisecond);
  return true;
}

}  // namespace tiltctl_bench
