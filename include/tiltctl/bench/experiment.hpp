#pragma once

/// \file
/// A closed-loop experiment on the simulated bench, as a value: the plant (parameter set,
/// actuators, limits), the sensors, the controller and the parameter set it is designed on,
/// the references, the duration and the noise seed. `tiltctl simulate FILE.toml` reads one
/// from a file (io/experiment_file.hpp); run_experiment() (bench/run_experiment.hpp) runs it.

#include <cstdint>
#include <string>
#include <vector>

#include "tiltctl/bench/decoupled_controller.hpp"
#include "tiltctl/bench/lqt_controllers.hpp"
#include "tiltctl/bench/plant.hpp"

namespace tiltctl::bench {

/// The controllers of ch. VII and VIII.
enum class ControllerKind {
  AttitudeLqr,  ///< §7.2.2: regulates θ4 with the thrusts, tilts vertical
  LqtFixed,     ///< §7.3.3, fixed rotors: tracks θ1, θ2 with the thrusts
  LqtTilt,      ///< §7.3.3, tilting rotors: tracks θ1, θ2 with thrusts and tilts
  Decoupled,    ///< Fig 8.1: attitude LQR + altitude LQT + lateral MPC (+ observer)
};

/// A reference that steps: `value` [rad] from time `t` [s] on (before the first step: 0).
struct ReferenceStep {
  double t = 0;
  double value = 0;
};

/// The bench's sensors (ch. IV): quadrature encoders on θ1 and θ2, the MPU-6050's angle filter
/// and gyro on θ4. Zero noise and zero counts give exact measurements.
struct SensorSpec {
  int encoder_counts_per_rev = 4000;  ///< 1000 ppr × 4 edges; 0 = exact angles and rates
  double theta4_noise = 0;            ///< std of the θ4 angle noise [rad]
  double theta4_bias = 0;             ///< constant θ4 angle bias [rad]
  double gyro_noise = 0;              ///< std of the θ̇4 rate noise [rad/s]
  double gyro_bias = 0;               ///< constant θ̇4 rate bias [rad/s]
};

/// Everything an experiment needs. Angles in rad, times in s.
struct ExperimentSpec {
  std::string name;         ///< names the outputs (CSV, PNG) and the JSON's "experiment"
  std::string description;  ///< one line, e.g. the thesis section and claim
  double duration = 20;     ///< [s]
  double Ts = 0.02;         ///< control sample time [s]
  int substeps = 20;        ///< RK4 steps per sample
  std::uint64_t seed = 1;   ///< sensor noise seed

  BenchPlant<double> plant{identified_parameters<double>(), {}};  ///< what is simulated
  SensorSpec sensors;
  PlantVector<double> initial_state = hover_state(plant);  ///< absolute (thrust states in N)

  ControllerKind controller = ControllerKind::Decoupled;
  BenchParameters<double> design_parameters = identified_parameters<double>();  ///< its model
  AttitudeDesign attitude;    ///< used by AttitudeLqr
  LqtDesign lqt;              ///< used by LqtFixed / LqtTilt (`tilting` follows the kind)
  DecoupledDesign decoupled;  ///< used by Decoupled (Ts is the attitude design's)

  std::vector<ReferenceStep> theta1_reference;  ///< lateral
  std::vector<ReferenceStep> theta2_reference;  ///< vertical
};

/// The reference value at time t of a step list (0 before the first step).
inline double reference_at(const std::vector<ReferenceStep>& steps, double t) noexcept {
  double v = 0;
  for (const auto& s : steps)
    if (t >= s.t) v = s.value;
  return v;
}

/// True when the controller commands the tilts.
inline bool commands_tilt(ControllerKind k) noexcept {
  return k == ControllerKind::LqtTilt || k == ControllerKind::Decoupled;
}

/// The outputs a controller tracks, as names of eq 5.38's states ("theta4" for AttitudeLqr,
/// "theta1" and "theta2" otherwise).
inline std::vector<std::string> tracked_outputs(ControllerKind k) {
  if (k == ControllerKind::AttitudeLqr) return {"theta4"};
  return {"theta1", "theta2"};
}

}  // namespace tiltctl::bench
