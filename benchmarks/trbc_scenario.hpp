#pragma once
// The closed-loop scenario of the bench-controller benchmarks (bm_bench) and the instruction
// counts (count_steps): thesis §8.5.2 on the nonlinear bench plant (bench/plant.hpp: identified
// parameters, tilt servos of eq 8.13, thrust and tilt clamps, no motor lag). θ2 reference 20°
// from t = 0, θ1 reference 10° from sample 500 (t = 10 s), Ts = 0.02 s, 1000 samples from
// hover. The controller reads the true joints (exact sensors) and the plant's servo states.
// Between samples the plant is integrated with plant_rhs + sim::rk4_sample (10 RK4 substeps,
// the command held). Needs no Google Benchmark.

#include <tiltctl/bench/measurement.hpp>
#include <tiltctl/bench/plant.hpp>
#include <tiltctl/sim/rk4.hpp>

namespace tiltctl_bench {

namespace tb = tiltctl::bench;

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kTs = 0.02;
constexpr int kSubsteps = 10;
constexpr int kSamples = 1000;
constexpr int kTheta1StepSample = 500;  ///< the θ1 reference steps to 10° here

/// The bench plant of the scenario.
inline tb::BenchPlant<double> scenario_plant() {
  return tb::BenchPlant<double>{tb::identified_parameters<double>(), {}};
}

/// Exact sensors: the plant's joints and servo states, in the controller's scalar.
template <class Scalar>
tb::BenchMeasurement<Scalar> exact_measurement(const tb::PlantVector<double>& x) {
  tb::BenchMeasurement<Scalar> m;
  m.y << static_cast<Scalar>(x(tb::kPlantTheta1)), static_cast<Scalar>(x(tb::kPlantTheta2)),
      static_cast<Scalar>(x(tb::kPlantTheta4)), static_cast<Scalar>(x(tb::kPlantTheta1Dot)),
      static_cast<Scalar>(x(tb::kPlantTheta2Dot)), static_cast<Scalar>(x(tb::kPlantTheta4Dot));
  m.tilt_state << static_cast<Scalar>(x(tb::kPlantAlpha1)),
      static_cast<Scalar>(x(tb::kPlantAlpha1Dot)), static_cast<Scalar>(x(tb::kPlantAlpha2)),
      static_cast<Scalar>(x(tb::kPlantAlpha2Dot));
  return m;
}

/// The references at sample k.
template <class Scalar>
tb::BenchReference<Scalar> scenario_reference(int k) {
  return tb::BenchReference<Scalar>{static_cast<Scalar>(k >= kTheta1StepSample ? 10 * kDeg : 0.0),
                                    static_cast<Scalar>(20 * kDeg)};
}

/// Integrates the plant over sample k under the held command u; false when it diverged.
inline bool advance_plant(const tb::BenchPlant<double>& plant, int k,
                          const tb::BenchCommand<double>& u, tb::PlantVector<double>& x) {
  auto rhs = [&](double, const tb::PlantVector<double>& s, tb::PlantVector<double>& ds) noexcept {
    tb::plant_rhs(plant, s, u, ds);
  };
  return tiltctl::sim::rk4_sample(rhs, k * kTs, kTs, kSubsteps, x) == kSubsteps;
}

}  // namespace tiltctl_bench
