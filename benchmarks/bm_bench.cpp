// Control-step latency of the bench controllers (docs/benchmarks.md, section Bench controllers).
//
// Every benchmark runs the §8.5.2 scenario of trbc_scenario.hpp in closed loop on the nonlinear
// bench plant: θ2 reference 20° from t = 0, θ1 reference 10° from t = 10 s, Ts = 0.02 s, 1000
// samples from hover, exact sensors (for StateSource::Measured also the plant's servo states);
// the plant integration between samples is not timed. Each controller step is timed 20 times
// from the same controller state (latency.hpp: the workspace is copied before each repeat,
// outside the timed region; the MPC's warm start, the integrators and the observer are part of
// that state) and its minimum is kept; the counters are the median, p99 and max over the 1000
// per-step minima in microseconds (steady_clock around the step call only). One benchmark
// iteration is one pass. theta1_end_deg / theta2_end_deg: the joints at the end of the pass
// (references 10° and 20°), a check that the loop ran the scenario.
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

#include <memory>
#include <vector>

#include <benchmark/benchmark.h>

#include <tiltctl/bench/decoupled_controller.hpp>
#include <tiltctl/bench/lqt_controllers.hpp>

#include "latency.hpp"
#include "trbc_scenario.hpp"

namespace {

namespace tb = tiltctl::bench;
namespace tl = tiltctl_bench;

constexpr int kRepeats = 20;

// The §8.5.2 scenario (trbc_scenario.hpp), and the loop around one controller. `step(work, m,
// r)` is the timed call; `work` is the controller's run-time state, copied before every repeat.
template <class Scalar, class Work, class Step>
void closed_loop(benchmark::State& state, Work& work, Step step, bool report_qp) {
  const tb::BenchPlant<double> plant = tl::scenario_plant();
  auto saved = std::make_unique<Work>(work);
  std::vector<double> per_step(static_cast<std::size_t>(tl::kSamples));
  double iterations = 0;
  int fallbacks = 0;
  tb::PlantVector<double> x_end = tb::hover_state(plant);
  for (auto _ : state) {
    tb::PlantVector<double> x = tb::hover_state(plant);
    iterations = 0;
    fallbacks = 0;
    for (int k = 0; k < tl::kSamples; ++k) {
      const tb::BenchMeasurement<Scalar> m = tl::exact_measurement<Scalar>(x);
      const tb::BenchReference<Scalar> r = tl::scenario_reference<Scalar>(k);
      tb::ControlReport<Scalar> rep;
      per_step[static_cast<std::size_t>(k)] = tl::best_of(kRepeats, work, *saved, [&](Work& w) {
        rep = step(w, m, r);
        benchmark::DoNotOptimize(rep.u.data());
      });
      iterations += rep.qp_iterations;
      fallbacks += rep.fallback ? 1 : 0;
      if (!tl::advance_plant(plant, k, rep.u.template cast<double>(), x)) {
        state.SkipWithError("the plant diverged");
        return;
      }
    }
    x_end = x;
  }
  tl::report_latency(state, per_step);
  // Where the loop ended (a check that the scenario ran: the joints against their references).
  state.counters["theta1_end_deg"] = x_end(tb::kPlantTheta1) / tl::kDeg;
  state.counters["theta2_end_deg"] = x_end(tb::kPlantTheta2) / tl::kDeg;
  if (report_qp) {
    state.counters["mean_iterations"] = iterations / tl::kSamples;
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

void BM_Bench_DecoupledStep_Observer(benchmark::State& s) {
  decoupled_benchmark<double>(s, tb::StateSource::Observer);
}
void BM_Bench_DecoupledStep_ObserverPredictor(benchmark::State& s) {
  decoupled_benchmark<double>(s, tb::StateSource::ObserverPredictor);
}
void BM_Bench_DecoupledStep_Measured(benchmark::State& s) {
  decoupled_benchmark<double>(s, tb::StateSource::Measured);
}
void BM_Bench_DecoupledStep_ObserverFloat(benchmark::State& s) {
  decoupled_benchmark<float>(s, tb::StateSource::Observer);
}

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
const tl::Pass kPasses[] = {
    {"BM_Bench_DecoupledStep/Observer", BM_Bench_DecoupledStep_Observer},
    {"BM_Bench_DecoupledStep/ObserverPredictor", BM_Bench_DecoupledStep_ObserverPredictor},
    {"BM_Bench_DecoupledStep/Measured", BM_Bench_DecoupledStep_Measured},
    {"BM_Bench_DecoupledStep/ObserverFloat", BM_Bench_DecoupledStep_ObserverFloat},
    {"BM_Bench_LqtTiltStep", BM_Bench_LqtTiltStep},
    {"BM_Bench_LqtFixedStep", BM_Bench_LqtFixedStep},
    {"BM_Bench_AttitudeStep", BM_Bench_AttitudeStep},
};
const bool kRegistered = tl::register_passes(kPasses);

}  // namespace

BENCHMARK_MAIN();
