// Run-time laws of the control module (docs/benchmarks.md, section Control laws), float and
// double, over sizes. The designs are made before the timed pass (design_lqr, design_lqe and
// design_servo_lqt on seeded random systems, as in bm_design), then cast to the law's scalar.
//
// BM_Control_LqrStep/<scalar>/Nx:<n>/Nu:<m>: lqr_step (u = u_trim - K (x - x_ref)).
// BM_Control_ServoStep/<scalar>/Nx:<n>/Nu:<m>/Ny:<p>: servo_step with anti-windup clamping and
//   |u| <= 1, so the saturation branch runs on most calls.
// BM_Control_ObserverFilter/<scalar>/Nx/Nu/Ny: observer_correct + observer_predict (one sample
//   of the filter form); BM_Control_ObserverPredictor/...: observer_step (eq 8.18).
// BM_Timer_Empty: an empty timed region, i.e. the steady_clock pair every figure includes.
//
// One benchmark iteration is one pass of 1000 calls on seeded random inputs (states, outputs,
// references of unit size); each call is timed 5 times from the same law state and its
// minimum kept (latency.hpp); the counters are the median, p99 and max of the per-call minima
// in µs, the time column their mean. Sizes: n states, m = n/3 + 1 inputs, p = n/2 outputs
// (p = m for the servo, which needs no more tracked outputs than inputs); n = 10, m = 4,
// p = 6 is the size of the bench's observer (eq 8.16).

#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include <tiltctl/control.hpp>

#include "latency.hpp"
#include "random_systems.hpp"

namespace {

namespace tl = tiltctl_bench;

constexpr int kCalls = 1000;
constexpr int kRepeats = 5;

// Seeded inputs of unit size, one per call of the pass.
template <class Scalar, int N>
std::vector<tiltctl::Vector<Scalar, N>> random_inputs(unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> dist(0.0, 1.0);
  std::vector<tiltctl::Vector<Scalar, N>> v(static_cast<std::size_t>(kCalls));
  for (auto& x : v)
    for (int i = 0; i < N; ++i) x(i) = static_cast<Scalar>(dist(gen));
  return v;
}

template <class Scalar, int Nx, int Nu>
void lqr_benchmark(benchmark::State& state) {
  const tl::RandomSystem s = tl::random_system(Nx, Nu, 1, 1.1, static_cast<unsigned>(1000 + Nx));
  const auto g = tiltctl::design_lqr(s.A, s.B, Eigen::MatrixXd::Identity(Nx, Nx),
                                     Eigen::MatrixXd::Identity(Nu, Nu));
  if (!g.ok()) return state.SkipWithError(g.message());
  const auto law = tiltctl::make_lqr_law<Nx, Nu>(
      tiltctl::Matrix<Scalar, Nu, Nx>(g.value().K.template cast<Scalar>()));
  if (!law.ok()) return state.SkipWithError(law.message());
  const auto x = random_inputs<Scalar, Nx>(1u);
  const auto x_ref = random_inputs<Scalar, Nx>(2u);
  tiltctl::Vector<Scalar, Nu> u = tiltctl::Vector<Scalar, Nu>::Zero();
  tl::timed_pass(state, kCalls, kRepeats, u, [&](tiltctl::Vector<Scalar, Nu>& out, int k) {
    benchmark::DoNotOptimize(tiltctl::lqr_step(law.value(), x[static_cast<std::size_t>(k)],
                                               x_ref[static_cast<std::size_t>(k)], out));
    benchmark::DoNotOptimize(out.data());
  });
}

template <class Scalar, int Nx, int Nu, int Ny>
void servo_benchmark(benchmark::State& state) {
  const tl::RandomSystem s = tl::random_system(Nx, Nu, Ny, 2.0, static_cast<unsigned>(2000 + Nx));
  const auto g =
      tiltctl::design_servo_lqt(s.A, s.B, s.C, Eigen::MatrixXd::Identity(Nx + Ny, Nx + Ny),
                                Eigen::MatrixXd::Identity(Nu, Nu), 0.02);
  if (!g.ok()) return state.SkipWithError(g.message());
  auto law = tiltctl::make_servo_law<Nx, Nu, Ny>(
      tiltctl::Matrix<Scalar, Nu, Ny>(g.value().K_i.template cast<Scalar>()),
      tiltctl::Matrix<Scalar, Nu, Nx>(g.value().K_x.template cast<Scalar>()),
      tiltctl::Matrix<Scalar, Ny, Nx>(s.C.cast<Scalar>()), Scalar(0.02));
  if (!law.ok()) return state.SkipWithError(law.message());
  law.value().anti_windup = tiltctl::AntiWindup::Clamp;
  law.value().u_min.setConstant(Scalar(-1));
  law.value().u_max.setConstant(Scalar(1));
  law.value().xi_min.setConstant(Scalar(-10));
  law.value().xi_max.setConstant(Scalar(10));
  const auto x = random_inputs<Scalar, Nx>(3u);
  const auto r = random_inputs<Scalar, Ny>(4u);
  struct Work {
    tiltctl::ServoState<Scalar, Ny> s;
    tiltctl::Vector<Scalar, Nu> u = tiltctl::Vector<Scalar, Nu>::Zero();
  } work;
  tl::timed_pass(state, kCalls, kRepeats, work, [&](Work& w, int k) {
    benchmark::DoNotOptimize(tiltctl::servo_step(law.value(), w.s, x[static_cast<std::size_t>(k)],
                                                 r[static_cast<std::size_t>(k)], w.u));
    benchmark::DoNotOptimize(w.u.data());
  });
}

template <class Scalar, int Nx, int Nu, int Ny>
void observer_benchmark(benchmark::State& state, bool filter) {
  const tl::RandomSystem s = tl::random_system(Nx, Nu, Ny, 1.1, static_cast<unsigned>(3000 + Nx));
  const auto g = tiltctl::design_lqe(s.A, s.C, Eigen::MatrixXd::Identity(Nx, Nx),
                                     Eigen::MatrixXd::Identity(Ny, Ny));
  if (!g.ok()) return state.SkipWithError(g.message());
  const auto obs = tiltctl::make_observer<Nx, Nu, Ny>(
      tiltctl::Matrix<Scalar, Nx, Nx>(s.A.cast<Scalar>()),
      tiltctl::Matrix<Scalar, Nx, Nu>(s.B.cast<Scalar>()),
      tiltctl::Matrix<Scalar, Ny, Nx>(s.C.cast<Scalar>()),
      tiltctl::Matrix<Scalar, Nx, Ny>(g.value().L.template cast<Scalar>()),
      tiltctl::Matrix<Scalar, Nx, Ny>(g.value().L_filter.template cast<Scalar>()));
  if (!obs.ok()) return state.SkipWithError(obs.message());
  const auto u = random_inputs<Scalar, Nu>(5u);
  const auto y = random_inputs<Scalar, Ny>(6u);
  tiltctl::ObserverState<Scalar, Nx> est;
  tl::timed_pass(state, kCalls, kRepeats, est, [&](tiltctl::ObserverState<Scalar, Nx>& e, int k) {
    const auto i = static_cast<std::size_t>(k);
    if (filter) {
      benchmark::DoNotOptimize(tiltctl::observer_correct(obs.value(), e, y[i]));
      benchmark::DoNotOptimize(tiltctl::observer_predict(obs.value(), e, u[i]));
    } else {
      benchmark::DoNotOptimize(tiltctl::observer_step(obs.value(), e, u[i], y[i]));
    }
    benchmark::DoNotOptimize(e.x_pred.data());
  });
}

void timer_benchmark(benchmark::State& state) {
  int work = 0;
  tl::timed_pass(state, kCalls, kRepeats, work,
                 [](int& w, int k) { benchmark::DoNotOptimize(w += k); });
}

template <class Scalar>
const char* scalar_name() {
  return sizeof(Scalar) == sizeof(float) ? "float" : "double";
}

benchmark::internal::Benchmark* configure(benchmark::internal::Benchmark* b) {
  return b->Iterations(1)->UseManualTime()->Unit(benchmark::kMicrosecond);
}

template <class Scalar, int Nx, int Nu, int Ny>
void register_size() {
  constexpr int Ns = Ny < Nu ? Ny : Nu;  // the servo's tracked outputs
  const std::string s = std::string("/") + scalar_name<Scalar>() + "/Nx:" + std::to_string(Nx) +
                        "/Nu:" + std::to_string(Nu);
  const std::string y = "/Ny:" + std::to_string(Ny);
  configure(benchmark::RegisterBenchmark(("BM_Control_LqrStep" + s).c_str(),
                                         lqr_benchmark<Scalar, Nx, Nu>));
  configure(benchmark::RegisterBenchmark(
      ("BM_Control_ServoStep" + s + "/Ny:" + std::to_string(Ns)).c_str(),
      servo_benchmark<Scalar, Nx, Nu, Ns>));
  configure(benchmark::RegisterBenchmark(("BM_Control_ObserverFilter" + s + y).c_str(),
                                         observer_benchmark<Scalar, Nx, Nu, Ny>, true));
  configure(benchmark::RegisterBenchmark(("BM_Control_ObserverPredictor" + s + y).c_str(),
                                         observer_benchmark<Scalar, Nx, Nu, Ny>, false));
}

template <class Scalar>
void register_scalar() {
  register_size<Scalar, 2, 1, 1>();
  register_size<Scalar, 4, 2, 2>();
  register_size<Scalar, 8, 3, 4>();
  register_size<Scalar, 10, 4, 6>();
  register_size<Scalar, 16, 6, 8>();
  register_size<Scalar, 24, 9, 12>();
}

}  // namespace

int main(int argc, char** argv) {
  configure(benchmark::RegisterBenchmark("BM_Timer_Empty", timer_benchmark));
  register_scalar<double>();
  register_scalar<float>();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
