#pragma once

/// \file
/// The robustness sweep: one experiment rerun on plants that differ from the controller's
/// model — the other parameter set, equal or swapped tilt effectiveness, ±20 % on each
/// effectiveness, slower and faster servos — in parallel threads, reporting per case whether
/// it settles and its RMS errors. The thesis's central claim is that the MPC depends on model
/// fidelity; this quantifies by how much. Design-time code.

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "tiltctl/bench/run_experiment.hpp"

namespace tiltctl::bench {

/// One plant variant of an experiment.
struct SweepCase {
  std::string label;  ///< what differs from the base experiment, e.g. "plant e_tilt1 x0.8"
  ExperimentSpec spec;
};

/// What one case gave.
struct SweepOutcome {
  std::string label;
  Status status = Status::Ok;  ///< Ok, or why the case could not run
  std::string message;         ///< "" when ok
  ExperimentMetrics metrics;
};

/// The cases of the sweep for `base` (its plant is varied; the controller and its design model
/// stay as they are). The first case is `base` itself ("nominal").
inline std::vector<SweepCase> robustness_cases(const ExperimentSpec& base) {
  std::vector<SweepCase> cases;
  auto add = [&](std::string label, auto&& modify) {
    SweepCase c{std::move(label), base};
    modify(c.spec.plant.p);
    c.spec.name = base.name + "_" + std::to_string(cases.size());
    cases.push_back(std::move(c));
  };
  auto keep_actuators = [](BenchParameters<double>& p, const BenchParameters<double>& q) {
    const auto servo = p.servo;
    const auto motor = p.motor_pole;
    p = q;
    p.servo = servo;
    p.motor_pole = motor;
  };
  add("nominal", [](BenchParameters<double>&) {});
  // The other parameter sets of Table 6.1 (the one the base plant already uses is skipped).
  const std::pair<const char*, BenchParameters<double>> sets[] = {
      {"plant: calculated set", calculated_parameters<double>()},
      {"plant: identified set", identified_parameters<double>()},
      {"plant: LQT design set", lqt_design_parameters<double>()}};
  for (const auto& set : sets) {
    // Named references, not a structured binding: C++17 does not let a lambda capture one.
    const BenchParameters<double>& q = set.second;
    if (q.a41 == base.plant.p.a41 && q.e_tilt == base.plant.p.e_tilt && q.b2 == base.plant.p.b2)
      continue;
    add(set.first, [&](BenchParameters<double>& p) { keep_actuators(p, q); });
  }
  add("plant: equal tilt effectiveness (mean)", [](BenchParameters<double>& p) {
    const double mean = 0.5 * (p.e_tilt[0] + p.e_tilt[1]);
    p.e_tilt = {mean, mean};
  });
  add("plant: tilt effectiveness swapped",
      [](BenchParameters<double>& p) { std::swap(p.e_tilt[0], p.e_tilt[1]); });
  for (const double f : {0.8, 1.2}) {
    char tag[16];
    std::snprintf(tag, sizeof tag, " x%.1f", f);
    add(std::string("plant e_tilt1") + tag, [f](BenchParameters<double>& p) { p.e_tilt[0] *= f; });
    add(std::string("plant e_tilt2") + tag, [f](BenchParameters<double>& p) { p.e_tilt[1] *= f; });
    add(std::string("plant a41 (theta4 -> theta1)") + tag,
        [f](BenchParameters<double>& p) { p.a41 *= f; });
    add(std::string("plant b2 (thrust -> theta2)") + tag,
        [f](BenchParameters<double>& p) { p.b2 *= f; });
    add(std::string("plant L1, L2 (thrust -> theta4)") + tag, [f](BenchParameters<double>& p) {
      p.L[0] *= f;
      p.L[1] *= f;
    });
  }
  for (const double s : {0.5, 0.75, 1.5, 2.0, 5.0}) {
    char label[48];
    std::snprintf(label, sizeof label, "plant servo bandwidth x%.2g", s);
    add(label, [s](BenchParameters<double>& p) { p = with_servo_speed(p, s); });
  }
  return cases;
}

/// Told the progress of a sweep: `done` of `total` cases finished. Called from the sweep's
/// threads, one call at a time.
using SweepProgress = std::function<void(std::size_t done, std::size_t total)>;

/// Runs every case, `threads` at a time (0: one per hardware thread). The outcomes are in the
/// order of `cases`, whatever the threads' order; each case is deterministic (its own seed).
/// A case whose plant leaves the bench's envelope or stops being finite has status Ok and
/// `metrics.diverged` set (run_experiment). \param progress optional, see SweepProgress
inline std::vector<SweepOutcome> run_sweep(const std::vector<SweepCase>& cases, unsigned threads,
                                           const SweepProgress& progress = {}) {
  std::vector<SweepOutcome> out(cases.size());
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads =
      std::min<unsigned>(threads, static_cast<unsigned>(std::max<std::size_t>(1, cases.size())));
  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::mutex progress_mutex;
  auto work = [&] {
    for (std::size_t i = next++; i < cases.size(); i = next++) {
      SweepOutcome& o = out[i];
      o.label = cases[i].label;
      const auto r = run_experiment(cases[i].spec);
      o.status = r.status();
      o.message = r.message();
      if (r.ok()) o.metrics = r.value().metrics;
      if (progress) {
        const std::lock_guard<std::mutex> lock(progress_mutex);
        progress(++done, cases.size());
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  return out;
}

}  // namespace tiltctl::bench
