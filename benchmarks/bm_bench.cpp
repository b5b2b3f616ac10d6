// Control-step latency of the bench controllers (docs/benchmarks.md, section Bench controllers).
//
// Every benchmark runs the §8.5.2 scenario in closed loop on the nonlinear bench plant
// (bench/plant.hpp: identified parameters, tilt servos of eq 8.13, thrust and tilt clamps, no
// motor lag): θ2 reference 20° from t = 0, θ1 reference 10° from t = 10 s, Ts = 0.02 s, 1000
// samples from hover. The controller reads the true joints (exact sensors: no encoder
// quantisation, no IMU noise) and, for StateSource::Measured, the servo states of the plant.
// Between samples the plant is integrated with plant_rhs + sim::rk4_sample (10 RK4 substeps,
// the command held); that integration is not timed. Each controller step is timed 20 times
// from the same controller state (the workspace is copied before each repeat, outside the
// timed region; the MPC's warm start, the integrators and the observer are part of that state)
// and its minimum is kept; the counters are the median, p99 and max over the 1000 per-step
// minima in microseconds (steady_clock around the step call only). One benchmark iteration is
// one pass. theta1_end_deg / theta2_end_deg: the joints at the end of the pass (references 10°
// and 20°), a check that the loop ran the scenario.
//
// BM_Bench_DecoupledStep/<source>: decoupled_step (Fig 8.1) designed with the §8.5.2 defaults
// (DecoupledDesign{}: observer weights, attitude LQR, altitude LQT, lateral MPC on eq 8.14,
// Nx = 18, Nu = 6, 0 <= α <= 0.3491 rad, Mpc<double> with Eigen::Dynamic sizes), i.e. the
// observer, the attitude LQR, the altitude LQT and the MPC with its QP, for
// <source> = Observer (filter form), ObserverPredictor (eq 8.18), Measured ("full state").
// Extra counters: mean_iterations (QP iterations per step) and fallbacks (steps on which the
// MPC applied its fallback).
//
// BM_Bench_DecoupledStep/ObserverFloat: the same as Observer with the controller in float
// (design_decoupled_controller<float>, make_decoupled_workspace: designed in double, run in
// float); the plant stays in double.
//
// BM_Bench_LqtTiltStep, BM_Bench_LqtFixedStep: lqt_step of the §7.3.3 LQT servomechanism with
// tilting rotors (Nu = 4) and with fixed rotors (Nu = 2), designed on lqt_design_parameters()
// (the set behind the printed §7.3.3 gains, as in examples/reproduction/sec7_3_3_*.toml).
//
// BM_Bench_AttitudeStep: attitude_step of the §7.2.2 attitude LQR (eq 7.15, identified set);
// it ignores the references (tilts vertical, θ4 regulated) but runs on the same loop.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <vector>

#include <benchmark/benchmark.h>

#include <tiltctl/bench/decoupled_controller.hpp>
#include <tiltctl/bench/lqt_controllers.hpp>
#include <tiltctl/bench/plant.hpp>
#include <tiltctl/sim/rk4.hpp>

namespace {

namespace tb = tiltctl::bench;
using Clock = std::chrono::steady_clock;

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kTs = 0.02;
constexpr int kSubsteps = 10;
constexpr int kSamples = 1000;
constexpr int kRepeats = 20;

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1;
  return v[std::min(i, v.size() - 1)];
}

// The §8.5.2 scenario, and the loop around one controller. `step(work, m, r)` is the timed
// call; `work` is the controller's run-time state, copied before every repeat.
template <class Scalar, class Work, class Step>
void closed_loop(benchmark::State& state, Work& work, Step step, bool report_qp) {
  const tb::BenchPlant<double> plant{tb::identified_parameters<double>(), {}};
  auto saved = std::make_unique<Work>(work);
  std::vector<double> per_step(static_cast<std::size_t>(kSamples));
  double iterations = 0;
  int fallbacks = 0;
  tb::PlantVector<double> x_end = tb::hover_state(plant);
  for (auto _ : state) {
    tb::PlantVector<double> x = tb::hover_state(plant);
    iterations = 0;
    fallbacks = 0;
    for (int k = 0; k < kSamples; ++k) {
      tb::BenchMeasurement<Scalar> m;
      m.y << static_cast<Scalar>(x(tb::kPlantTheta1)), static_cast<Scalar>(x(tb::kPlantTheta2)),
          static_cast<Scalar>(x(tb::kPlantTheta4)), static_cast<Scalar>(x(tb::kPlantTheta1Dot)),
          static_cast<Scalar>(x(tb::kPlantTheta2Dot)), static_cast<Scalar>(x(tb::kPlantTheta4Dot));
      m.tilt_state << static_cast<Scalar>(x(tb::kPlantAlpha1)),
          static_cast<Scalar>(x(tb::kPlantAlpha1Dot)), static_cast<Scalar>(x(tb::kPlantAlpha2)),
          static_cast<Scalar>(x(tb::kPlantAlpha2Dot));
      const tb::BenchReference<Scalar> r{static_cast<Scalar>(k >= 500 ? 10 * kDeg : 0.0),
                                         static_cast<Scalar>(20 * kDeg)};
      *saved = work;
      double best = 1e300;
      tb::ControlReport<Scalar> rep;
      for (int rep_i = 0; rep_i < kRepeats; ++rep_i) {
        work = *saved;
        const auto t0 = Clock::now();
        rep = step(work, m, r);
        const auto t1 = Clock::now();
        benchmark::DoNotOptimize(rep.u.data());
        best = std::min(best, std::chrono::duration<double, std::micro>(t1 - t0).count());
      }
      per_step[static_cast<std::size_t>(k)] = best;
      iterations += rep.qp_iterations;
      fallbacks += rep.fallback ? 1 : 0;

      const tb::BenchCommand<double> u = rep.u.template cast<double>();
      auto rhs = [&](double, const tb::PlantVector<double>& s,
                     tb::PlantVector<double>& ds) noexcept { tb::plant_rhs(plant, s, u, ds); };
      if (tiltctl::sim::rk4_sample(rhs, k * kTs, kTs, kSubsteps, x) != kSubsteps) {
        state.SkipWithError("the plant diverged");
        return;
      }
    }
    x_end = x;
  }
  state.counters["median_us"] = percentile(per_step, 0.5);
  state.counters["p99_us"] = percentile(per_step, 0.99);
  state.counters["max_us"] = percentile(per_step, 1.0);
  // Where the loop ended (a check that the scenario ran: the joints against their references).
  state.counters["theta1_end_deg"] = x_end(tb::kPlantTheta1) / kDeg;
  state.counters["theta2_end_deg"] = x_end(tb::kPlantTheta2) / kDeg;
  if (report_qp) {
    state.counters["mean_iterations"] = iterations / kSamples;
    state.counters["fallbacks"] = fallbacks;
  }
}

template <class Scalar>
void decoupled_benchmark(benchmark::State& state, tb::StateSource source) {
  tb::DecoupledDesign w;
  w.state = source;
  const auto c = tb::design_decoupled_controller<Scalar>(tb::identified_parameters<double>(), w);
  if (!c.ok()) {
    state.SkipWithError("design failed");
    return;
  }
  auto ws = tb::make_decoupled_workspace(c.value());
  if (!ws.ok()) {
    state.SkipWithError("workspace setup failed");
    return;
  }
  const tb::DecoupledController<Scalar>& ctrl = c.value();
  closed_loop<Scalar>(
      state, ws.value(),
      [&ctrl](tb::DecoupledWorkspace<Scalar>& work, const tb::BenchMeasurement<Scalar>& m,
              const tb::BenchReference<Scalar>& r) noexcept {
        return tb::decoupled_step(ctrl, work, m, r);
      },
      true);
}

void BM_Bench_DecoupledStep(benchmark::State& state, tb::StateSource source, bool single) {
  if (single) {
    decoupled_benchmark<float>(state, source);
  } else {
    decoupled_benchmark<double>(state, source);
  }
}
BENCHMARK_CAPTURE(BM_Bench_DecoupledStep, Observer, tb::StateSource::Observer, false)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Bench_DecoupledStep, ObserverPredictor, tb::StateSource::ObserverPredictor,
                  false)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Bench_DecoupledStep, Measured, tb::StateSource::Measured, false)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Bench_DecoupledStep, ObserverFloat, tb::StateSource::Observer, true)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

template <int Nu>
void lqt_benchmark(benchmark::State& state) {
  tb::LqtDesign w;
  w.tilting = Nu == 4;
  const auto c = tb::design_lqt_controller<double, Nu>(tb::lqt_design_parameters<double>(), w);
  if (!c.ok()) {
    state.SkipWithError("design failed");
    return;
  }
  const tb::LqtController<double, Nu>& ctrl = c.value();
  tb::LqtState<double> integrator;
  closed_loop<double>(
      state, integrator,
      [&ctrl](tb::LqtState<double>& work, const tb::BenchMeasurement<double>& m,
              const tb::BenchReference<double>& r) noexcept {
        return tb::lqt_step(ctrl, work, m, r);
      },
      false);
}
void BM_Bench_LqtTiltStep(benchmark::State& s) { lqt_benchmark<4>(s); }
void BM_Bench_LqtFixedStep(benchmark::State& s) { lqt_benchmark<2>(s); }
BENCHMARK(BM_Bench_LqtTiltStep)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Bench_LqtFixedStep)->Iterations(1)->Unit(benchmark::kMillisecond);

struct NoState {};  // the attitude LQR keeps no run-time state

void BM_Bench_AttitudeStep(benchmark::State& state) {
  const auto c = tb::design_attitude_controller<double>(tb::identified_parameters<double>());
  if (!c.ok()) {
    state.SkipWithError("design failed");
    return;
  }
  const tb::AttitudeController<double>& ctrl = c.value();
  NoState none;
  closed_loop<double>(
      state, none,
      [&ctrl](NoState&, const tb::BenchMeasurement<double>& m,
              const tb::BenchReference<double>&) noexcept { return tb::attitude_step(ctrl, m); },
      false);
}
BENCHMARK(BM_Bench_AttitudeStep)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
