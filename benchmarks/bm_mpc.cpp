// MPC step latency (docs/benchmarks.md, section MPC).
//
// BM_Mpc_ThesisStep/<variant>: the thesis problem of §8.5.2 (model 8.14 with the inner loop
// closed, Nx = 18, Nu = 6, 0 <= alpha <= 0.3491 rad; 12 QP variables, 12 rows) in closed loop
// on its own model, 800 samples with θ1 reference steps of +-10° every 4 s. Each step is timed
// 20 times from the same controller state (copied before the step; the warm start is part of
// that state) and its minimum is kept (latency.hpp); the counters are the median, p99 and max
// over the 800 per-step minima in microseconds (steady_clock around Mpc::step only: forming f
// and the bounds, the QP solve, the first move). One benchmark iteration is one pass.
//
// BM_Mpc_ThesisStep/WarmFixedPreview: the same with the reference given as an 18-sample preview.
//
// BM_Mpc_SweepStep/Nx:<Nx>/Nu:<Nu>/n:<n>: the same measurement (5 repeats per step, 200 steps)
// on a chain of n/2 masses (n states, m = max(1, n/4) force inputs on the first masses, their
// positions as outputs, ZOH at 0.1 s), |u| <= 1, |du| <= 0.3, reference steps of +-1 every 50
// samples given as an Nx-sample preview (so that the horizon enters the run-time cost through
// F_r), Eigen::Dynamic sizes.

#include <algorithm>
#include <memory>
#include <vector>

#include <benchmark/benchmark.h>

#include <tiltctl/core/c2d.hpp>
#include <tiltctl/mpc.hpp>

#include "latency.hpp"

namespace {

namespace tl = tiltctl_bench;

// Model (8.14) with the inner attitude loop closed (tests/data/thesis_gains.json,
// mpc_models_sec8_1.eq8_14), 8 significant digits are enough for a timing benchmark.
tiltctl::mpc::MpcProblem<double> thesis_problem() {
  tiltctl::mpc::MpcProblem<double> p;
  p.A.resize(8, 8);
  p.A << 0.99017254, 0.016339054, 0, 0, 0, 0, 0, 0,  //
      -0.9729434, 0.63510917, 0, 0, 0, 0, 0, 0,      //
      -0.0021855794, -1.327358e-05, 1, 0.019828586, 0.00075061908, 4.8152688e-06, -0.00098913826,
      -6.3488213e-06,  //
      -0.21757123, -0.0019212581, 0, 0.98290776, 0.074778191, 0.00071139871, -0.098541369,
      -0.00093813818,                             //
      0, 0, 0, 0, 0.99456548, 0.018420696, 0, 0,  //
      0, 0, 0, 0, -0.52858188, 0.84452891, 0, 0,  //
      0, 0, 0, 0, 0, 0, 0.99464996, 0.018441356,  //
      0, 0, 0, 0, 0, 0, -0.5205626, 0.84651055;
  p.B.resize(8, 2);
  p.B << 0, 0, 0, 0, 6.9716422e-07, -9.0413473e-07, 0.00013817414, -0.00017921453, 0.005434517, 0,
      0.52858188, 0, 0, 0.0053500406, 0, 0.5205626;
  p.C = Eigen::MatrixXd::Zero(2, 8);
  p.C(0, 2) = 1.0;
  p.C(1, 3) = 1.0;
  p.Q = Eigen::Vector2d(3.0, 0.4).asDiagonal();
  p.R = Eigen::Vector2d(0.2, 0.2).asDiagonal();
  p.Nx = 18;
  p.Nu = 6;
  p.u_min = Eigen::Vector2d::Zero();
  p.u_max = Eigen::Vector2d::Constant(0.3491);
  return p;
}

// Closed loop on the nominal model: per-step minimum over `repeats` timings from the same state.
template <class Ctrl>
void closed_loop(benchmark::State& state, Ctrl& mpc, const Eigen::MatrixXd& A,
                 const Eigen::MatrixXd& B, Eigen::Index ny, int steps, int period, double amplitude,
                 int repeats, bool cold, int preview = 1) {
  using S = typename std::decay_t<decltype(mpc.output().u)>::Scalar;
  const Eigen::Index n = A.rows(), m = B.cols();
  auto saved = std::make_unique<Ctrl>(mpc);
  std::vector<double> per_step(static_cast<std::size_t>(steps));
  double iterations = 0;
  int failures = 0;
  for (auto _ : state) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n), u = Eigen::VectorXd::Zero(m);
    mpc.reset_working_set();
    iterations = 0;
    failures = 0;
    for (int k = 0; k < steps; ++k) {
      const double level = ((k / period) % 2 == 0) ? amplitude : -amplitude;
      // Reference on the first output (the rest at 0): held over the horizon (preview = 1),
      // or given as a preview of `preview` samples (= Nx), stepping with the square wave.
      Eigen::Matrix<S, Eigen::Dynamic, 1> r =
          Eigen::Matrix<S, Eigen::Dynamic, 1>::Zero(ny * preview);
      for (int i = 0; i < preview; ++i)
        r(i * ny) = static_cast<S>((((k + 1 + i) / period) % 2 == 0) ? amplitude : -amplitude);
      if (preview == 1) r(0) = static_cast<S>(level);
      const Eigen::Matrix<S, Eigen::Dynamic, 1> xs = x.cast<S>(), us = u.cast<S>();
      if (cold) mpc.reset_working_set();  // before the copy: every repeat starts cold
      per_step[static_cast<std::size_t>(k)] = tl::best_of(repeats, mpc, *saved, [&](Ctrl& c) {
        benchmark::DoNotOptimize(c.step(xs, us, r));
        benchmark::DoNotOptimize(c.output().u.data());
      });
      if (mpc.output().fallback) ++failures;
      iterations += mpc.output().iterations;
      u = mpc.output().u.template cast<double>();
      x = A * x + B * u;
    }
  }
  tl::report_latency(state, per_step);
  state.counters["mean_iterations"] = iterations / steps;
  state.counters["fallbacks"] = failures;
}

template <class Ctrl>
void thesis_benchmark(benchmark::State& state, bool cold, int preview = 1) {
  const auto p = thesis_problem();
  const auto c = tiltctl::mpc::condense(p);
  auto mpc = std::make_unique<Ctrl>();
  using S = typename std::decay_t<decltype(mpc->output().u)>::Scalar;
  bool ok = false;
  if constexpr (std::is_same<S, double>::value) {
    ok = c.ok() && mpc->setup(c.value()).ok();
  } else {
    ok = c.ok() && mpc->setup(c.value().template cast<S>()).ok();
  }
  if (!ok) {
    state.SkipWithError("setup failed");
    return;
  }
  closed_loop(state, *mpc, p.A, p.B, 2, 800, 200, 10.0 * 3.14159265358979323846 / 180.0, 20, cold,
              preview);
}

void BM_Mpc_Thesis_WarmFixed(benchmark::State& s) {
  thesis_benchmark<tiltctl::mpc::Mpc<double, 8, 2, 2, 12, 12>>(s, false);
}
void BM_Mpc_Thesis_ColdFixed(benchmark::State& s) {
  thesis_benchmark<tiltctl::mpc::Mpc<double, 8, 2, 2, 12, 12>>(s, true);
}
void BM_Mpc_Thesis_WarmDynamic(benchmark::State& s) {
  thesis_benchmark<tiltctl::mpc::Mpc<double>>(s, false);
}
void BM_Mpc_Thesis_WarmFixedFloat(benchmark::State& s) {
  thesis_benchmark<tiltctl::mpc::Mpc<float, 8, 2, 2, 12, 12>>(s, false);
}
void BM_Mpc_Thesis_WarmFixedPreview(benchmark::State& s) {
  thesis_benchmark<tiltctl::mpc::Mpc<double, 8, 2, 2, 12, 12>>(s, false, 18);
}
const tl::Pass kThesisPasses[] = {
    {"BM_Mpc_ThesisStep/WarmFixed", BM_Mpc_Thesis_WarmFixed},
    {"BM_Mpc_ThesisStep/ColdFixed", BM_Mpc_Thesis_ColdFixed},
    {"BM_Mpc_ThesisStep/WarmDynamic", BM_Mpc_Thesis_WarmDynamic},
    {"BM_Mpc_ThesisStep/WarmFixedFloat", BM_Mpc_Thesis_WarmFixedFloat},
    {"BM_Mpc_ThesisStep/WarmFixedPreview", BM_Mpc_Thesis_WarmFixedPreview},
};
const bool kThesisRegistered = tl::register_passes(kThesisPasses);

// Chain of n/2 unit masses, springs k = 4 and dampers c = 0.6 between neighbours and to a wall;
// forces on the first m masses; their positions are the outputs.
tiltctl::mpc::MpcProblem<double> chain_problem(int n, int Nx, int Nu) {
  const int masses = n / 2, m = std::max(1, n / 4);
  Eigen::MatrixXd Ac = Eigen::MatrixXd::Zero(n, n), Bc = Eigen::MatrixXd::Zero(n, m);
  for (int i = 0; i < masses; ++i) {
    Ac(2 * i, 2 * i + 1) = 1.0;
    const int neighbours = (i + 1 < masses) ? 2 : 1;
    Ac(2 * i + 1, 2 * i) = -4.0 * neighbours;
    Ac(2 * i + 1, 2 * i + 1) = -0.6 * neighbours;
    if (i > 0) Ac(2 * i + 1, 2 * i - 2) = 4.0, Ac(2 * i + 1, 2 * i - 1) = 0.6;
    if (i + 1 < masses) Ac(2 * i + 1, 2 * i + 2) = 4.0, Ac(2 * i + 1, 2 * i + 3) = 0.6;
  }
  for (int j = 0; j < m; ++j) Bc(2 * j + 1, j) = 1.0;
  const auto d = tiltctl::c2d_zoh(Ac, Bc, 0.1);
  tiltctl::mpc::MpcProblem<double> p;
  p.A = d.value().A;
  p.B = d.value().B;
  p.C = Eigen::MatrixXd::Zero(m, n);
  for (int j = 0; j < m; ++j) p.C(j, 2 * j) = 1.0;
  p.Q = Eigen::MatrixXd::Identity(m, m) * 3.0;
  p.R = Eigen::MatrixXd::Identity(m, m) * 0.2;
  p.Nx = Nx;
  p.Nu = Nu;
  p.u_min = Eigen::VectorXd::Constant(m, -1.0);
  p.u_max = Eigen::VectorXd::Constant(m, 1.0);
  p.du_min = Eigen::VectorXd::Constant(m, -0.3);
  p.du_max = Eigen::VectorXd::Constant(m, 0.3);
  return p;
}

void BM_Mpc_Sweep(benchmark::State& state) {
  const int Nx = static_cast<int>(state.range(0)), Nu = static_cast<int>(state.range(1)),
            n = static_cast<int>(state.range(2));
  const auto p = chain_problem(n, Nx, Nu);
  auto mpc = std::make_unique<tiltctl::mpc::Mpc<double>>();
  if (!mpc->setup(p).ok()) {
    state.SkipWithError("setup failed");
    return;
  }
  state.counters["qp_vars"] = static_cast<double>(Nu * p.B.cols());
  closed_loop(state, *mpc, p.A, p.B, p.C.rows(), 200, 50, 1.0, 5, false, Nx);
}
void sweep_args(benchmark::internal::Benchmark* b) {
  for (int n : {4, 8, 12})
    for (int Nx : {10, 20, 40, 60})
      for (int Nu : {2, 5, 10, 20})
        if (Nu <= Nx) b->Args({Nx, Nu, n});
}
BENCHMARK(BM_Mpc_Sweep)
    ->Name("BM_Mpc_SweepStep")
    ->ArgNames({"Nx", "Nu", "n"})
    ->Apply(sweep_args)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
