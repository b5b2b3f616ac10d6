// Dynamics evaluation cost (docs/benchmarks.md, section Dynamics).
//
// Vehicles: n = 2, 4, 6, 8 rotors on a ring (thesis form, alternating spin), each rotor with
// 0, 1 (about its arm) or 2 (about mount y, then the tilted x) tilt joints, at a non-trivial
// state (tilted, spinning up, rotating body), so that no term is skipped.
//
// BM_Dynamics_Step/rotors:<n>/joints:<j>: one run-time model evaluation as a simulator calls
//   it, i.e. rotor_wrench (every term) + rigid_body_derivatives.
// BM_Dynamics_Wrench/...: rotor_wrench alone (the 6-vector body wrench of all rotors).
// BM_Dynamics_Jacobians/...: wrench_jacobians (∂w/∂f, ∂w/∂Ω, ∂w/∂Ω̇, ∂w/∂q, ∂w/∂q̇, ∂w/∂ω).
// BM_Dynamics_Effectiveness/...: the 6×n effectiveness matrix B(q) (allocation input).
// BM_Dynamics_Linearize/...: linearize_hover about the hover trim (design time; time per call).
//
// Run-time calls: one benchmark iteration is a pass of 1000 calls, each timed 5 times and its
// minimum kept (latency.hpp); the counters are the median, p99 and max of the per-call minima
// in µs, the time column their mean. Every figure includes one steady_clock pair (about 20 ns
// here, BM_Timer_Empty in bm_control).

#include <array>

#include <benchmark/benchmark.h>

#include <tiltctl/dynamics.hpp>

#include "latency.hpp"

namespace {

namespace tl = tiltctl_bench;
constexpr int kCalls = 1000;
constexpr int kRepeats = 5;

template <int Nr>
tiltctl::Vehicle<double, Nr> ring_vehicle(int joints) {
  std::array<tiltctl::RotorSpec<double>, static_cast<std::size_t>(Nr)> rotors{};
  for (int i = 0; i < Nr; ++i) {
    const double gamma = 2.0 * 3.141592653589793 * (i + 0.5) / Nr;
    auto& r = rotors[static_cast<std::size_t>(i)];
    r = tiltctl::rotor_from_arm(gamma, 0.25, 0.02, i % 2 == 0 ? 1 : -1).value();
    if (joints == 1) {
      tiltctl::add_tilt_joint(
          r, tiltctl::TiltJoint<double>::about(Eigen::Vector3d::UnitX(), -0.6, 0.6));
    } else if (joints == 2) {
      tiltctl::add_tilt_joint(
          r, tiltctl::TiltJoint<double>::about(Eigen::Vector3d::UnitY(), -0.6, 0.6));
      tiltctl::add_tilt_joint(
          r, tiltctl::TiltJoint<double>::about(Eigen::Vector3d::UnitX(), -0.6, 0.6));
    }
  }
  return tiltctl::make_vehicle<double, static_cast<std::size_t>(Nr)>(
             1.5, Eigen::Vector3d(0.03, 0.03, 0.05).asDiagonal().toDenseMatrix(), rotors)
      .value();
}

template <int Nr>
tiltctl::RotorState<double, Nr> busy_rotor_state() {
  tiltctl::RotorState<double, Nr> s;
  for (int i = 0; i < Nr; ++i) {
    s.Omega(i) = 600.0 + 10.0 * i;
    s.Omega_dot(i) = 50.0 - 5.0 * i;
    s.q(i, 0) = 0.1 + 0.01 * i;
    s.q(i, 1) = -0.05;
    s.q_dot(i, 0) = 0.3;
    s.q_dot(i, 1) = -0.2;
  }
  return s;
}

// A pass of kCalls calls, each the best of kRepeats (latency.hpp); no run-time state.
template <class Call>
void run_calls(benchmark::State& state, Call&& call) {
  int none = 0;
  tl::timed_pass(state, kCalls, kRepeats, none, [&](int&, int) { call(); });
}

template <int Nr>
void BM_Dynamics_Step(benchmark::State& state) {
  const auto vehicle = ring_vehicle<Nr>(static_cast<int>(state.range(0)));
  auto rotors = busy_rotor_state<Nr>();
  tiltctl::RigidBodyState<double> body;
  body.v_W = Eigen::Vector3d(0.5, -0.2, 0.1);
  body.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d(1, 2, 3).normalized()));
  body.omega_B = Eigen::Vector3d(0.3, -0.4, 0.2);
  Eigen::Matrix<double, 6, 1> w;
  tiltctl::RigidBodyDerivative<double> xdot;
  const tiltctl::WrenchTerms terms{};
  run_calls(state, [&] {
    benchmark::DoNotOptimize(rotors.Omega.data());
    tiltctl::rotor_wrench(vehicle, terms, rotors, body.omega_B, w);
    tiltctl::rigid_body_derivatives(vehicle, body, w, xdot);
    benchmark::DoNotOptimize(xdot);
  });
}

template <int Nr>
void BM_Dynamics_Wrench(benchmark::State& state) {
  const auto vehicle = ring_vehicle<Nr>(static_cast<int>(state.range(0)));
  auto rotors = busy_rotor_state<Nr>();
  const Eigen::Vector3d omega(0.3, -0.4, 0.2);
  Eigen::Matrix<double, 6, 1> w;
  const tiltctl::WrenchTerms terms{};
  run_calls(state, [&] {
    benchmark::DoNotOptimize(rotors.Omega.data());
    tiltctl::rotor_wrench(vehicle, terms, rotors, omega, w);
    benchmark::DoNotOptimize(w);
  });
}

template <int Nr>
void BM_Dynamics_Jacobians(benchmark::State& state) {
  const auto vehicle = ring_vehicle<Nr>(static_cast<int>(state.range(0)));
  auto rotors = busy_rotor_state<Nr>();
  const Eigen::Vector3d omega(0.3, -0.4, 0.2);
  tiltctl::WrenchJacobians<double, Nr> J;
  const tiltctl::WrenchTerms terms{};
  run_calls(state, [&] {
    benchmark::DoNotOptimize(rotors.q.data());
    tiltctl::wrench_jacobians(vehicle, terms, rotors, omega, J);
    benchmark::DoNotOptimize(J);
  });
}

template <int Nr>
void BM_Dynamics_Effectiveness(benchmark::State& state) {
  const auto vehicle = ring_vehicle<Nr>(static_cast<int>(state.range(0)));
  auto rotors = busy_rotor_state<Nr>();
  Eigen::Matrix<double, 6, Nr> B;
  const tiltctl::WrenchTerms terms{};
  run_calls(state, [&] {
    benchmark::DoNotOptimize(rotors.q.data());
    tiltctl::effectiveness(vehicle, rotors.q, B, terms);
    benchmark::DoNotOptimize(B);
  });
}

template <int Nr>
void BM_Dynamics_Linearize(benchmark::State& state) {
  const auto vehicle = ring_vehicle<Nr>(static_cast<int>(state.range(0)));
  const auto trim = tiltctl::hover_trim(vehicle);
  if (!trim.ok()) {
    state.SkipWithError(trim.message());
    return;
  }
  for (auto _ : state) {
    auto lin = tiltctl::linearize_hover(vehicle, trim.value());
    benchmark::DoNotOptimize(lin);
  }
}

// Run-time calls: a pass of 1000 calls each; names BM_Dynamics_<Op>/rotors:<n>/joints:<j>.
#define TILTCTL_DYNAMICS_RUNTIME(OP, NR)        \
  BENCHMARK_TEMPLATE(BM_Dynamics_##OP, NR)      \
      ->Name("BM_Dynamics_" #OP "/rotors:" #NR) \
      ->ArgName("joints")                       \
      ->DenseRange(0, 2)                        \
      ->Iterations(1)                           \
      ->UseManualTime()                         \
      ->Unit(benchmark::kMicrosecond)
#define TILTCTL_DYNAMICS_BENCHMARKS(NR)           \
  TILTCTL_DYNAMICS_RUNTIME(Step, NR);             \
  TILTCTL_DYNAMICS_RUNTIME(Wrench, NR);           \
  TILTCTL_DYNAMICS_RUNTIME(Jacobians, NR);        \
  TILTCTL_DYNAMICS_RUNTIME(Effectiveness, NR);    \
  BENCHMARK_TEMPLATE(BM_Dynamics_Linearize, NR)   \
      ->Name("BM_Dynamics_Linearize/rotors:" #NR) \
      ->ArgName("joints")                         \
      ->DenseRange(0, 2)                          \
      ->Unit(benchmark::kMicrosecond)

TILTCTL_DYNAMICS_BENCHMARKS(2);
TILTCTL_DYNAMICS_BENCHMARKS(4);
TILTCTL_DYNAMICS_BENCHMARKS(6);
TILTCTL_DYNAMICS_BENCHMARKS(8);

}  // namespace

BENCHMARK_MAIN();
