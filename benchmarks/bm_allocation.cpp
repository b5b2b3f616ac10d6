// Control allocation latency (docs/benchmarks.md, section Allocation).
//
// The same seeded set of 1000 demands per vehicle, half of them inside the limits and half
// saturating (collective near full, large roll/pitch/yaw, and lateral force for the tilting
// vehicles), scaled to each vehicle's weight, arm and thrust range.
//
// BM_Allocation_Fast/<vehicle>/mode:<m>: the fixed-rotor fast path, `desaturate` (PX4
//   sequential desaturation, airmode m) for the fixed quad-X, the fixed hexa and the fixed
//   octo (4, 6, 8 rotors).
// BM_Allocation_PinvCheck/<vehicle>: `pinv_feasible` alone (the fast-path test that the
//   prioritised allocator runs first for fixed-rotor vehicles).
// BM_Allocation_Qp/<vehicle>: the prioritised allocator (`allocate` on the bundled QP) for the
//   Ryll quad, the FAST-Hex (one servo tilts all six rotors) and the tilt octo (4, 6, 8
//   tilting rotors), and for the fixed vehicles too (the QP where the fast path would do).
//   Each call starts from the previous call's thrusts and tilts (a closed sequence), its
//   workspace (warm start) carried on.
//
// One benchmark iteration is a pass of 1000 calls, each timed 5 times from the same state and
// its minimum kept (latency.hpp); the counters are the median, p99 and max of the per-call
// minima in µs, the time column their mean. Every figure includes one steady_clock pair.

#include <array>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include <tiltctl/allocation.hpp>
#include <tiltctl/dynamics.hpp>

#include "latency.hpp"

namespace {

namespace tl = tiltctl_bench;
constexpr int kCalls = 1000;
constexpr int kRepeats = 5;
using V6 = tiltctl::Vector<double, 6>;

// 1000 demands [Mx My Mz Fx Fy Fz]: even k inside the limits (about hover), odd k saturating.
template <int Nr>
std::vector<V6> demands(const tiltctl::Vehicle<double, Nr>& v, bool lateral) {
  double f_sum = 0.0, arm = 0.0, kappa = 0.0;
  for (const auto& r : v.rotors) {
    f_sum += r.coefficients.k_f * r.coefficients.omega_max * r.coefficients.omega_max;
    arm = std::max(arm, r.position.norm());
    kappa = std::max(kappa, r.kappa());
  }
  const double mg = v.mass * v.gravity;
  std::mt19937 gen(20240611u + static_cast<unsigned>(Nr));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<V6> w(kCalls);
  for (int k = 0; k < kCalls; ++k) {
    const bool hard = k % 2 == 1;
    const double m = hard ? 0.4 : 0.03;  // roll/pitch as a fraction of f_sum · arm
    V6& d = w[static_cast<std::size_t>(k)];
    d << m * f_sum * arm * u(gen), m * f_sum * arm * u(gen),
        (hard ? 0.3 : 0.02) * f_sum * kappa * u(gen), 0.0, 0.0,
        hard ? f_sum * (0.8 + 0.2 * u(gen)) : mg * (1.0 + 0.2 * u(gen));
    if (lateral) {
      d(3) = (hard ? 0.5 : 0.1) * mg * u(gen);
      d(4) = (hard ? 0.5 : 0.1) * mg * u(gen);
    }
  }
  return w;
}

template <int Nr>
tiltctl::Vehicle<double, Nr> bench_vehicle(int which);

template <>
tiltctl::Vehicle<double, 4> bench_vehicle<4>(int tilting) {
  return tilting ? tiltctl::make_ryll_quad().value() : tiltctl::make_quad_x().value();
}
template <>
tiltctl::Vehicle<double, 6> bench_vehicle<6>(int tilting) {
  return tilting ? tiltctl::make_fast_hex().value() : tiltctl::make_fixed_hexa().value();
}
template <>
tiltctl::Vehicle<double, 8> bench_vehicle<8>(int tilting) {
  return tilting ? tiltctl::make_tilt_octo().value() : tiltctl::make_fixed_octo().value();
}

template <int Nr>
void BM_Allocation_Fast(benchmark::State& state) {
  const auto vehicle = bench_vehicle<Nr>(0);
  tiltctl::FixedRotorMixerSettings<double, Nr> s;
  s.airmode = static_cast<tiltctl::Airmode>(state.range(0));
  const auto mixer = tiltctl::make_fixed_rotor_mixer(vehicle, s);
  if (!mixer.ok()) {
    state.SkipWithError(mixer.message());
    return;
  }
  const auto w = demands(vehicle, false);
  tiltctl::MixerOutput<double, Nr> out;
  int saturated = 0;
  for (const auto& d : w)
    saturated += tiltctl::desaturate(mixer.value(), d, out) != tiltctl::Status::Ok;
  int none = 0;
  tl::timed_pass(state, kCalls, kRepeats, none, [&](int&, int k) {
    const V6& d = w[static_cast<std::size_t>(k)];
    benchmark::DoNotOptimize(d.data());
    tiltctl::desaturate(mixer.value(), d, out);
    benchmark::DoNotOptimize(out);
  });
  state.counters["saturated"] = saturated;
}

template <int Nr>
void BM_Allocation_PinvCheck(benchmark::State& state) {
  const auto vehicle = bench_vehicle<Nr>(0);
  const auto mixer = tiltctl::make_fixed_rotor_mixer(vehicle);
  if (!mixer.ok()) {
    state.SkipWithError(mixer.message());
    return;
  }
  const auto w = demands(vehicle, false);
  tiltctl::Vector<double, Nr> f;
  int feasible = 0;
  for (const auto& d : w) feasible += tiltctl::pinv_feasible(mixer.value(), d, f) ? 1 : 0;
  int none = 0;
  tl::timed_pass(state, kCalls, kRepeats, none, [&](int&, int k) {
    const V6& d = w[static_cast<std::size_t>(k)];
    benchmark::DoNotOptimize(d.data());
    const bool ok = tiltctl::pinv_feasible(mixer.value(), d, f);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(f);
  });
  state.counters["feasible"] = feasible;
}

#define TILTCTL_ALLOCATION_FAST(NR, NAME)         \
  BENCHMARK_TEMPLATE(BM_Allocation_Fast, NR)      \
      ->Name("BM_Allocation_Fast/" NAME)          \
      ->ArgName("mode")                           \
      ->DenseRange(0, 2)                          \
      ->Iterations(1)                             \
      ->UseManualTime()                           \
      ->Unit(benchmark::kMicrosecond);            \
  BENCHMARK_TEMPLATE(BM_Allocation_PinvCheck, NR) \
      ->Name("BM_Allocation_PinvCheck/" NAME)     \
      ->Iterations(1)                             \
      ->UseManualTime()                           \
      ->Unit(benchmark::kMicrosecond)

TILTCTL_ALLOCATION_FAST(4, "fixed_quad_x");
TILTCTL_ALLOCATION_FAST(6, "fixed_hexa");
TILTCTL_ALLOCATION_FAST(8, "fixed_octo");


// The state a call carries on: the thrusts and tilts it starts from, and the workspace.
template <int Nr>
struct QpWork {
  tiltctl::Vector<double, Nr> f;
  tiltctl::Matrix<double, Nr, 2> q;
  tiltctl::PriorityWorkspace<double, Nr> ws;
};

template <int Nr, int Tilting>
void BM_Allocation_Qp(benchmark::State& state) {
  const bool tilting = Tilting != 0;
  const auto vehicle = bench_vehicle<Nr>(Tilting);
  // Default levels (roll/pitch > yaw > Fz > Fx, Fy), no rate limits: the demands jump between
  // hover and saturation from one call to the next, which no motor follows in one sample.
  const tiltctl::PriorityAllocatorSettings<double> s;
  const auto al = tiltctl::make_priority_allocator(vehicle, s);
  if (!al.ok()) {
    state.SkipWithError(al.message());
    return;
  }
  const auto ws = tiltctl::make_priority_workspace(al.value());
  if (!ws.ok()) {
    state.SkipWithError(ws.message());
    return;
  }
  const auto w = demands(vehicle, tilting);
  const double mg = vehicle.mass * vehicle.gravity;
  QpWork<Nr> work{tiltctl::Vector<double, Nr>::Constant(mg / Nr),
                  tiltctl::Matrix<double, Nr, 2>::Zero(), ws.value()};
  tiltctl::PriorityAllocation<double, Nr> out;
  int infeasible = 0;
  {  // one untimed pass: how many demands are not fully allocated
    QpWork<Nr> probe = work;
    for (const auto& d : w) {
      infeasible +=
          tiltctl::allocate(al.value(), probe.ws, d, probe.f, probe.q, out) != tiltctl::Status::Ok;
      probe.f = out.f;
      probe.q = out.q;
    }
  }
  tl::timed_pass(state, kCalls, kRepeats, work, [&](QpWork<Nr>& wk, int k) {
    const V6& d = w[static_cast<std::size_t>(k)];
    benchmark::DoNotOptimize(d.data());
    tiltctl::allocate(al.value(), wk.ws, d, wk.f, wk.q, out);
    benchmark::DoNotOptimize(out);
    wk.f = out.f;
    wk.q = out.q;
  });
  state.counters["not_ok"] = infeasible;
}

#define TILTCTL_ALLOCATION_QP(NR, NAME, TILTING)     \
  BENCHMARK_TEMPLATE2(BM_Allocation_Qp, NR, TILTING) \
      ->Name("BM_Allocation_Qp/" NAME)               \
      ->Iterations(1)                                \
      ->UseManualTime()                              \
      ->Unit(benchmark::kMicrosecond)

TILTCTL_ALLOCATION_QP(4, "ryll_quad", 1);
TILTCTL_ALLOCATION_QP(6, "fast_hex", 1);
TILTCTL_ALLOCATION_QP(8, "tilt_octo", 1);
TILTCTL_ALLOCATION_QP(4, "fixed_quad_x", 0);
TILTCTL_ALLOCATION_QP(6, "fixed_hexa", 0);
TILTCTL_ALLOCATION_QP(8, "fixed_octo", 0);


}  // namespace

BENCHMARK_MAIN();
