// QP solve latency (docs/benchmarks.md, section QP).
//
// BM_Qp_Solve{Warm,Cold,WarmDynamic}/<file>: the 500 QPs of an MPC closed-loop run
// (tests/data/qp_sequences). Each QP is solved 20 times from the same solver state (the
// state after the previous QP, for warm; an empty working set, for cold) and its minimum is
// kept; the counters are the median, p99 and max of those 500 per-QP times in microseconds,
// and one benchmark iteration is one pass over the sequence. Run with --benchmark_repetitions
// to get the median of several passes (the method of the sequences README).
//
// BM_Qp_SolveRandom/n:<n>/m:<m>: cold solves of seeded random problems of n variables and m
// rows (with about a third of the constraints active), time per solve.

#include <memory>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include <tiltctl/io/qp_file.hpp>
#include <tiltctl/qp.hpp>

#include "latency.hpp"

namespace {

namespace tl = tiltctl_bench;

const tiltctl::io::QpSequence<double>& sequence(const std::string& name) {
  static std::vector<std::pair<std::string, tiltctl::io::QpSequence<double>>> cache;
  for (const auto& [n, s] : cache)
    if (n == name) return s;
  auto r = tiltctl::io::read_qps<double>(std::string(TILTCTL_BENCHMARK_DATA_DIR) +
                                         "/qp_sequences/" + name);
  if (!r.ok()) {
    static tiltctl::io::QpSequence<double> empty;
    return empty;
  }
  cache.emplace_back(name, std::move(r.value()));
  return cache.back().second;
}

template <int Nv, int Nc>
void sequence_benchmark(benchmark::State& state, const std::string& file, bool warm) {
  using Solver = tiltctl::qp::ActiveSetSolver<double, Nv, Nc>;
  const auto& seq = sequence(file);
  if (seq.qps.empty()) {
    state.SkipWithError("cannot read the sequence");
    return;
  }
  // Converted once, so that the timed call sees exactly the solver's vector types.
  struct Qp {
    typename Solver::VectorNv f, lb, ub;
    typename Solver::VectorNc lbA, ubA;
  };
  std::vector<Qp> qps;
  for (const auto& q : seq.qps) qps.push_back(Qp{q.f, q.lb, q.ub, q.lbA, q.ubA});
  // Heap: the fixed-size 80-variable solver is a few hundred KiB.
  auto solver = std::make_unique<Solver>();
  auto saved = std::make_unique<Solver>();
  if (solver->setup(seq.H, seq.A) != tiltctl::Status::Ok) {
    state.SkipWithError("setup failed");
    return;
  }
  constexpr int kRepeats = 20;
  std::vector<double> per_qp(qps.size());
  double iterations = 0;
  int failures = 0;
  for (auto _ : state) {
    solver->reset_working_set();
    iterations = 0;
    for (std::size_t k = 0; k < qps.size(); ++k) {
      const Qp& q = qps[k];
      if (!warm) solver->reset_working_set();  // before the copy: every repeat starts cold
      tiltctl::Status st = tiltctl::Status::Ok;
      per_qp[k] = tl::best_of(kRepeats, *solver, *saved, [&](Solver& sv) {
        st = sv.solve(q.f, q.lb, q.ub, q.lbA, q.ubA);
        benchmark::DoNotOptimize(st);
        benchmark::DoNotOptimize(sv.x().data());
      });
      if (st != tiltctl::Status::Ok) ++failures;
      iterations += solver->iterations();
    }
  }
  tl::report_latency(state, per_qp);
  state.counters["mean_iterations"] = iterations / static_cast<double>(qps.size());
  state.counters["failures"] = failures;
}

void BM_Qp_Sequence_Warm_mpc18x6(benchmark::State& s) {
  sequence_benchmark<12, 12>(s, "mpc18x6.qps", true);
}
void BM_Qp_Sequence_Cold_mpc18x6(benchmark::State& s) {
  sequence_benchmark<12, 12>(s, "mpc18x6.qps", false);
}
void BM_Qp_Sequence_Warm_mpc40x20(benchmark::State& s) {
  sequence_benchmark<80, 80>(s, "mpc40x20.qps", true);
}
void BM_Qp_Sequence_Cold_mpc40x20(benchmark::State& s) {
  sequence_benchmark<80, 80>(s, "mpc40x20.qps", false);
}
void BM_Qp_Sequence_WarmDynamic_mpc18x6(benchmark::State& s) {
  sequence_benchmark<Eigen::Dynamic, Eigen::Dynamic>(s, "mpc18x6.qps", true);
}
void BM_Qp_Sequence_WarmDynamic_mpc40x20(benchmark::State& s) {
  sequence_benchmark<Eigen::Dynamic, Eigen::Dynamic>(s, "mpc40x20.qps", true);
}
const tl::Pass kSequencePasses[] = {
    {"BM_Qp_SolveWarm/mpc18x6", BM_Qp_Sequence_Warm_mpc18x6},
    {"BM_Qp_SolveCold/mpc18x6", BM_Qp_Sequence_Cold_mpc18x6},
    {"BM_Qp_SolveWarmDynamic/mpc18x6", BM_Qp_Sequence_WarmDynamic_mpc18x6},
    {"BM_Qp_SolveWarm/mpc40x20", BM_Qp_Sequence_Warm_mpc40x20},
    {"BM_Qp_SolveCold/mpc40x20", BM_Qp_Sequence_Cold_mpc40x20},
    {"BM_Qp_SolveWarmDynamic/mpc40x20", BM_Qp_Sequence_WarmDynamic_mpc40x20},
};
const bool kSequencesRegistered = tl::register_passes(kSequencePasses);

// Random problems: SPD H (condition 1e2), Gaussian A, box and two-sided row bounds around a
// feasible point, unconstrained minimiser pushed outside so constraints become active.
struct RandomQp {
  Eigen::MatrixXd H, A;
  Eigen::VectorXd f, lb, ub, lbA, ubA;
};

RandomQp random_qp(int n, int m, std::mt19937& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  auto mat = [&](int r, int c) {
    Eigen::MatrixXd M(r, c);
    for (int j = 0; j < c; ++j)
      for (int i = 0; i < r; ++i) M(i, j) = N(rng);
    return M;
  };
  RandomQp q;
  const Eigen::MatrixXd B = mat(n, n);
  q.H = B * B.transpose() / n + Eigen::MatrixXd::Identity(n, n) * 0.1;
  q.A = mat(m, n);
  const Eigen::VectorXd x0 = mat(n, 1), xt = x0 + 2.0 * mat(n, 1);
  q.f = -(q.H * xt);
  q.lb = x0.array() - 1.0;
  q.ub = x0.array() + 1.0;
  q.lbA = (q.A * x0).array() - 1.0;
  q.ubA = (q.A * x0).array() + 1.0;
  return q;
}

void BM_Qp_Random(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), m = static_cast<int>(state.range(1));
  std::mt19937 rng(42);
  std::vector<RandomQp> qps;
  std::vector<std::unique_ptr<tiltctl::qp::ActiveSetSolver<double>>> solvers;
  for (int i = 0; i < 16; ++i) {
    qps.push_back(random_qp(n, m, rng));
    solvers.push_back(std::make_unique<tiltctl::qp::ActiveSetSolver<double>>());
    solvers.back()->setup(qps.back().H, qps.back().A);
  }
  std::size_t i = 0;
  double iterations = 0;
  long solves = 0;
  for (auto _ : state) {
    auto& s = *solvers[i];
    const auto& q = qps[i];
    s.reset_working_set();
    benchmark::DoNotOptimize(s.solve(q.f, q.lb, q.ub, q.lbA, q.ubA));
    iterations += s.iterations();
    ++solves;
    i = (i + 1) % qps.size();
  }
  state.counters["mean_iterations"] = iterations / static_cast<double>(solves);
}
BENCHMARK(BM_Qp_Random)
    ->Name("BM_Qp_SolveRandom")
    ->ArgNames({"n", "m"})
    ->Args({5, 10})
    ->Args({10, 20})
    ->Args({20, 40})
    ->Args({40, 80})
    ->Args({60, 120})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
