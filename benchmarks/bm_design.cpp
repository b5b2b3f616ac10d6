// Design-time cost: DARE, LQR and LQE design for n = 2…24 states (m = n/3 + 1 inputs,
// p = n/2 outputs), on seeded random stabilizable systems with spectral radius 1.1.
// Design time is not a loop timing; these figures say how long a start-up design takes.

#include <algorithm>

#include <benchmark/benchmark.h>

#include <tiltctl/control.hpp>

#include "random_systems.hpp"

namespace {

struct System {
  Eigen::MatrixXd A, B, C, Q, R, Rn;
};

System make_system(Eigen::Index n) {
  const Eigen::Index m = n / 3 + 1, p = std::max<Eigen::Index>(1, n / 2);
  const auto r = tiltctl_bench::random_system(n, m, p, 1.1, static_cast<unsigned>(1000 + n));
  System s;
  s.A = r.A;
  s.B = r.B;
  s.C = r.C;
  s.Q = Eigen::MatrixXd::Identity(n, n);
  s.R = Eigen::MatrixXd::Identity(m, m);
  s.Rn = Eigen::MatrixXd::Identity(p, p);
  return s;
}

void BM_Design_Dare(benchmark::State& state) {
  const System s = make_system(state.range(0));
  for (auto _ : state) {
    auto sol = tiltctl::solve_dare(s.A, s.B, s.Q, s.R);
    benchmark::DoNotOptimize(sol);
    if (!sol.ok()) state.SkipWithError(sol.message());
  }
}

void BM_Design_Lqr(benchmark::State& state) {
  const System s = make_system(state.range(0));
  for (auto _ : state) {
    auto g = tiltctl::design_lqr(s.A, s.B, s.Q, s.R);
    benchmark::DoNotOptimize(g);
    if (!g.ok()) state.SkipWithError(g.message());
  }
}

void BM_Design_Lqe(benchmark::State& state) {
  const System s = make_system(state.range(0));
  for (auto _ : state) {
    auto g = tiltctl::design_lqe(s.A, s.C, s.Q, s.Rn);
    benchmark::DoNotOptimize(g);
    if (!g.ok()) state.SkipWithError(g.message());
  }
}

void sizes(benchmark::internal::Benchmark* b) {
  for (int n : {2, 4, 8, 12, 16, 24}) b->Arg(n);
  b->Unit(benchmark::kMicrosecond);
}

}  // namespace

BENCHMARK(BM_Design_Dare)->Apply(sizes);
BENCHMARK(BM_Design_Lqr)->Apply(sizes);
BENCHMARK(BM_Design_Lqe)->Apply(sizes);
BENCHMARK_MAIN();
