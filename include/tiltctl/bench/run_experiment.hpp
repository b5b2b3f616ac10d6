#pragma once

/// \file
/// Runs an ExperimentSpec on the simulated bench: designs the controller from its parameter
/// set, then per sample k (t = k Ts) reads the sensors (encoder quantisation, IMU noise and
/// bias, seeded), steps the controller (timed), and integrates the nonlinear plant over the
/// sample with the command held (RK4, `substeps` steps; the actuators clamp inside the plant).
/// Returns the traces and the metrics `tiltctl simulate` prints (docs/experiment-files.md).
/// Design-time code (allocates the traces once); the controller step inside the loop is the
/// run-time one.
///
/// The run declares the bench's physical envelope to the closed loop (bench_envelope): a state
/// the bench cannot reach ends the run as diverged, like a state that stops being finite. The
/// bounds, in rad (plant state order of bench/plant.hpp):
///
/// | state | bound | why |
/// |---|---|---|
/// | θ1, θ2 | [−90°, 90°] | the arm's two joints let the vehicle sweep a semi-sphere (thesis §4.1) |
/// | θ4 | [−90°, 90°] | beyond a quarter turn about the arm the rotors thrust towards the ground |
/// | α1, α2 (servo plant) | [lo − 0.1 (hi − lo), hi + 0.1 (hi − lo)] | lo = min(alpha_min, 0°), hi = max(alpha_max, 35°): the four-bar linkage's stops (0–35°, §4.2), or the declared excursion where it is wider; the margin covers the servo's overshoot (at most 2.5 % of a step: eq 8.13, ζ ≈ 0.76) |
///
/// Rates, thrusts and the states of the eq 6.11 fit are not bounded: a runaway there shows in
/// the angles within a few samples, or stops being finite.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "tiltctl/bench/bench_controller.hpp"
#include "tiltctl/bench/experiment.hpp"
#include "tiltctl/sim/closed_loop.hpp"
#include "tiltctl/sim/metrics.hpp"
#include "tiltctl/sim/random.hpp"
#include "tiltctl/sim/sensors.hpp"

namespace tiltctl::bench {

/// The bench's envelope of a plant (see the file comment): θ1, θ2, θ4 within ±90°, the servo
/// states within the tilt mechanism's stops; every other state unbounded. Design time.
template <class Scalar = double>
sim::StateEnvelope<Scalar, kPlantStates> bench_envelope(const BenchPlant<Scalar>& plant) {
  const Scalar deg = Scalar(M_PI / 180.0);
  sim::StateEnvelope<Scalar, kPlantStates> e;
  for (const int i : {kPlantTheta1, kPlantTheta2, kPlantTheta4}) {
    e.lower(i) = Scalar(-90) * deg;
    e.upper(i) = Scalar(90) * deg;
  }
  if (plant.options.tilt == TiltActuator::Servo) {
    const Scalar lo = std::min(plant.p.alpha_min, Scalar(0));
    const Scalar hi = std::max(plant.p.alpha_max, Scalar(35) * deg);
    const Scalar margin = Scalar(0.1) * (hi - lo);
    for (const int i : {kPlantAlpha1, kPlantAlpha2}) {
      e.lower(i) = lo - margin;
      e.upper(i) = hi + margin;
    }
  }
  return e;
}

/// The name of plant state `i` ("theta1", "theta1_dot", "alpha1", "f1", "fit0", ...), as the
/// tool's outputs name them; "?" outside [0, kPlantStates).
inline const char* plant_state_name(int i) noexcept {
  static constexpr const char* kNames[kPlantStates] = {
      "theta1", "theta2", "theta4", "theta1_dot", "theta2_dot", "theta4_dot", "alpha1", "alpha1_dot",
      "alpha2", "alpha2_dot", "f1",     "f2",     "fit0",       "fit1",       "fit2"};
  return i >= 0 && i < kPlantStates ? kNames[i] : "?";
}

/// Where and how a diverged run ended.
struct Divergence {
  bool left_envelope = false;  ///< the state left bench_envelope (false: it stopped being finite)
  int state = -1;              ///< the first plant state outside the envelope (−1: non-finite)
  double value = 0;            ///< its value [rad, rad/s, N]
  double lower = 0, upper = 0;  ///< its bounds
  double t = 0;  ///< [s] the end of the last integrated sample (the state found outside), or
                 ///< of the last good one (non-finite)
};

/// Tracking of one output [rad].
struct TrackedError {
  std::string output;      ///< "theta1", "theta2" or "theta4"
  double rms = 0;          ///< RMS of (true − reference) over the run
  double final_error = 0;  ///< true − reference at the last sample
  bool settled = false;    ///< within 0.5° of the reference over the last 2 s
};

/// The figures of one run (docs/experiment-files.md, `tiltctl simulate`). Angles in rad.
struct ExperimentMetrics {
  int samples = 0;                    ///< samples run
  int planned_samples = 0;            ///< duration / Ts
  std::vector<TrackedError> tracked;  ///< one per tracked_outputs(kind), in that order
  bool settled = false;               ///< every tracked output settled
  bool commands_tilt = false;
  double tilt_command_min = 0, tilt_command_max = 0;  ///< commanded, before the mechanism
  double max_constraint_violation = 0;  ///< of the tilt commands against the declared limits
  int qp_failures = 0;                  ///< samples on which the MPC fell back
  int invalid_measurements = 0;         ///< samples the controller reported a bad measurement
  bool diverged = false;                ///< the state left the envelope or stopped being finite
  Divergence divergence;                ///< when diverged: where and how
  double theta1_oscillation = 0;        ///< half peak-to-peak of θ1 over the last 5 s
  double step_time_median_us = 0, step_time_p99_us = 0, step_time_max_us = 0;  ///< controller
};

/// One entry per sample k, at t = k Ts, before the sample's integration.
struct ExperimentTrace {
  std::vector<double> t, theta1_ref, theta2_ref;  ///< [s], [rad]
  std::vector<Vector<double, 6>> joints;          ///< true [θ1 θ2 θ4 θ̇1 θ̇2 θ̇4]
  std::vector<Vector<double, 6>> measured;        ///< what the controller read
  std::vector<Vector<double, 4>> command;         ///< controller output [f1 f2 α1 α2] [N, rad]
  std::vector<Vector<double, 4>> applied;         ///< after the actuator limits
  std::vector<Vector<double, 2>> tilt;            ///< effective tilts αef1, αef2 [rad]
  std::vector<int> qp_iterations;
  std::vector<std::uint8_t> fallback;
  std::vector<double> step_time_us;  ///< wall time of the controller step [µs]
};

/// An experiment and what it produced.
struct ExperimentResult {
  ExperimentSpec spec;
  ExperimentTrace trace;
  ExperimentMetrics metrics;
};

namespace detail {

inline std::string check_experiment(const ExperimentSpec& s) {
  auto bad = [](double v) { return !std::isfinite(v); };
  if (bad(s.duration) || s.duration <= 0)
    return "duration must be finite and > 0 [s], not " + std::to_string(s.duration);
  if (bad(s.Ts) || s.Ts <= 0) return "Ts must be finite and > 0 [s], not " + std::to_string(s.Ts);
  if (s.duration / s.Ts > 1e7) return "duration / Ts is above 1e7 samples";
  if (s.substeps < 1) return "substeps must be >= 1, not " + std::to_string(s.substeps);
  if (s.sensors.encoder_counts_per_rev < 0) return "sensors: encoder_counts_per_rev must be >= 0";
  if (!s.initial_state.allFinite()) return "the initial state is not finite";
  return "";
}

// The sensors of the bench: two encoders (θ1, θ2) and the IMU's angle and rate (θ4).
struct BenchSensors {
  bool exact = true;
  sim::QuadratureEncoder<double> encoder;
  sim::EncoderRateState rate[2];
  sim::NoisyChannel<double> angle4, rate4;
  sim::NoisyChannelState<double> angle4_state, rate4_state;
  sim::Rng rng;
};

inline Result<BenchSensors> make_bench_sensors(const ExperimentSpec& s) {
  BenchSensors b;
  b.exact = s.sensors.encoder_counts_per_rev == 0;
  if (!b.exact) {
    const auto e = sim::make_quadrature_encoder<double>(s.sensors.encoder_counts_per_rev);
    if (!e.ok()) return Result<BenchSensors>::failure(e.status(), e.message());
    b.encoder = e.value();
    // The encoders are zeroed at start-up (ch. IV, warm-up): the count starts at the initial angle.
    b.rate[0].previous_count = b.encoder.count(s.initial_state(kPlantTheta1));
    b.rate[1].previous_count = b.encoder.count(s.initial_state(kPlantTheta2));
  }
  const auto a = sim::make_noisy_channel(s.sensors.theta4_noise, s.sensors.theta4_bias);
  const auto g = sim::make_noisy_channel(s.sensors.gyro_noise, s.sensors.gyro_bias);
  if (!a.ok())
    return Result<BenchSensors>::failure(a.status(),
                                         std::string("sensors: theta4: ") + a.message());
  if (!g.ok())
    return Result<BenchSensors>::failure(g.status(), std::string("sensors: gyro: ") + g.message());
  b.angle4 = a.value();
  b.rate4 = g.value();
  b.rng = sim::make_rng(s.seed);
  return b;
}

inline Vector<double, 6> read_bench_sensors(BenchSensors& b, const PlantVector<double>& x,
                                            double Ts) noexcept {
  Vector<double, 6> y;
  for (int j = 0; j < 2; ++j) {
    const int pos = j == 0 ? kPlantTheta1 : kPlantTheta2;
    if (b.exact) {
      y(j == 0 ? kTheta1 : kTheta2) = x(pos);
      y(j == 0 ? kTheta1Dot : kTheta2Dot) = x(pos + 3);
    } else {
      const auto r = sim::read_encoder(b.encoder, b.rate[j], x(pos), Ts);
      y(j == 0 ? kTheta1 : kTheta2) = r.angle;
      y(j == 0 ? kTheta1Dot : kTheta2Dot) = r.rate;
    }
  }
  y(kTheta4) = sim::measure(b.angle4, b.angle4_state, b.rng, x(kPlantTheta4));
  y(kTheta4Dot) = sim::measure(b.rate4, b.rate4_state, b.rng, x(kPlantTheta4Dot));
  return y;
}

inline ExperimentMetrics experiment_metrics(const ExperimentSpec& s, const ExperimentTrace& tr,
                                            int planned, double tilt_min, double tilt_max) {
  ExperimentMetrics m;
  m.samples = static_cast<int>(tr.t.size());
  m.planned_samples = planned;
  const double band = 0.5 * M_PI / 180.0, window = 2.0;
  m.settled = m.samples == planned;
  for (const auto& name : tracked_outputs(s.controller)) {
    const int idx = name == "theta1" ? kTheta1 : name == "theta2" ? kTheta2 : kTheta4;
    std::vector<double> y(tr.t.size()), r(tr.t.size());
    for (std::size_t k = 0; k < tr.t.size(); ++k) {
      y[k] = tr.joints[k](idx);
      r[k] = idx == kTheta1 ? tr.theta1_ref[k] : idx == kTheta2 ? tr.theta2_ref[k] : 0.0;
    }
    TrackedError e;
    e.output = name;
    e.rms = y.empty() ? 0.0 : sim::rms_error(y, r);
    e.final_error = y.empty() ? 0.0 : y.back() - r.back();
    e.settled = !y.empty() && sim::settled_over_last(tr.t, y, r, band, window);
    m.settled = m.settled && e.settled;
    m.tracked.push_back(e);
  }
  m.commands_tilt = commands_tilt(s.controller);
  std::vector<double> tilts, th1_tail;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    if (m.commands_tilt) {
      tilts.push_back(tr.command[k](2));
      tilts.push_back(tr.command[k](3));
    }
    if (tr.t[k] >= tr.t.back() - 5.0) th1_tail.push_back(tr.joints[k](kTheta1));
    m.qp_failures += tr.fallback[k] != 0;
  }
  if (!tilts.empty()) {
    m.tilt_command_min = *std::min_element(tilts.begin(), tilts.end());
    m.tilt_command_max = *std::max_element(tilts.begin(), tilts.end());
    m.max_constraint_violation = sim::constraint_violation(tilts, tilt_min, tilt_max);
  }
  if (!th1_tail.empty())
    m.theta1_oscillation = 0.5 * (*std::max_element(th1_tail.begin(), th1_tail.end()) -
                                  *std::min_element(th1_tail.begin(), th1_tail.end()));
  const auto lat = sim::summarize_latency(tr.step_time_us);
  m.step_time_median_us = lat.median;
  m.step_time_p99_us = lat.p99;
  m.step_time_max_us = lat.max;
  return m;
}

}  // namespace detail

/// Told the progress of a run: `done` of `planned` samples (about every 1 % of them, and once at
/// the end). Called on the running thread.
using ExperimentProgress = std::function<void(int done, int planned)>;

/// Runs the experiment. \return the traces and metrics; `InvalidArgument` naming the field for
/// a spec that cannot run (duration or Ts not > 0, substeps < 1, ...), or the design's status
/// when the controller cannot be designed. A run whose state leaves the bench's envelope or
/// stops being finite is not an error: it ends early with `metrics.diverged` set and
/// `metrics.divergence` saying where (an initial state outside: no sample runs).
/// \param progress optional, see ExperimentProgress
inline Result<ExperimentResult> run_experiment(const ExperimentSpec& spec,
                                               const ExperimentProgress& progress = {}) {
  using Out = Result<ExperimentResult>;
  const std::string bad = detail::check_experiment(spec);
  if (!bad.empty()) return Out::failure(Status::InvalidArgument, "experiment: " + bad);
  auto controller = make_bench_controller(spec);
  if (!controller.ok()) return Out::failure(controller.status(), controller.message());
  auto sensors = detail::make_bench_sensors(spec);
  if (!sensors.ok()) return Out::failure(sensors.status(), sensors.message());
  BenchController& ctrl = controller.value();
  detail::BenchSensors& sens = sensors.value();

  const int planned = static_cast<int>(std::lround(spec.duration / spec.Ts));
  ExperimentResult res;
  res.spec = spec;
  ExperimentTrace& tr = res.trace;
  const auto n = static_cast<std::size_t>(planned);
  tr.t.reserve(n), tr.theta1_ref.reserve(n), tr.theta2_ref.reserve(n), tr.joints.reserve(n);
  tr.measured.reserve(n), tr.command.reserve(n), tr.applied.reserve(n), tr.tilt.reserve(n);
  tr.qp_iterations.reserve(n), tr.fallback.reserve(n), tr.step_time_us.reserve(n);

  const BenchPlant<double>& plant = spec.plant;
  const bool servo = plant.options.tilt == TiltActuator::Servo;
  PlantVector<double> x = spec.initial_state;
  BenchCommand<double> held = hover_command(plant);  // what the ideal tilts last received
  int invalid = 0;
  const int every = std::max(1, planned / 100);
  // One sample: sensors, the (timed) controller step, the record; the loop integrates after.
  auto sample = [&](int k, double t, const PlantVector<double>& xs, BenchCommand<double>& u) {
    if (progress && k % every == 0) progress(k, planned);
    BenchMeasurement<double> m;
    m.y = detail::read_bench_sensors(sens, xs, spec.Ts);
    if (servo) {
      m.tilt_state << xs(kPlantAlpha1), xs(kPlantAlpha1Dot), xs(kPlantAlpha2), xs(kPlantAlpha2Dot);
    } else {
      const BenchCommand<double> a = limited_command(plant, held);
      m.tilt_state << a(2), 0.0, a(3), 0.0;
    }
    const BenchReference<double> r{reference_at(spec.theta1_reference, t),
                                   reference_at(spec.theta2_reference, t)};
    const auto t0 = std::chrono::steady_clock::now();
    const ControlReport<double> rep = ctrl.step(m, r);
    const auto t1 = std::chrono::steady_clock::now();
    invalid += rep.status == Status::InvalidArgument;
    held = u = rep.u;

    Vector<double, 6> joints;
    joints << xs(kPlantTheta1), xs(kPlantTheta2), xs(kPlantTheta4), xs(kPlantTheta1Dot),
        xs(kPlantTheta2Dot), xs(kPlantTheta4Dot);
    const BenchCommand<double> applied = limited_command(plant, rep.u);
    tr.t.push_back(t);
    tr.theta1_ref.push_back(r.theta1);
    tr.theta2_ref.push_back(r.theta2);
    tr.joints.push_back(joints);
    tr.measured.push_back(m.y);
    tr.command.push_back(rep.u);
    tr.applied.push_back(applied);
    tr.tilt.push_back(servo ? Vector<double, 2>(xs(kPlantAlpha1), xs(kPlantAlpha2))
                            : Vector<double, 2>(applied(2), applied(3)));
    tr.qp_iterations.push_back(rep.qp_iterations);
    tr.fallback.push_back(rep.fallback ? 1 : 0);
    tr.step_time_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    return true;
  };
  auto rhs = [&](const PlantVector<double>& xs, const BenchCommand<double>& u,
                 PlantVector<double>& ds) noexcept { plant_rhs(plant, xs, u, ds); };
  const auto envelope = bench_envelope(plant);
  const sim::ClosedLoopRun run = sim::run_closed_loop<BenchCommand<double>>(
      rhs, sample, x, spec.Ts, spec.substeps, planned, envelope);
  if (progress) progress(run.samples, planned);
  res.metrics = detail::experiment_metrics(spec, tr, planned, ctrl.tilt_min, ctrl.tilt_max);
  res.metrics.invalid_measurements = invalid;
  res.metrics.diverged = run.diverged;
  if (run.diverged) {
    res.metrics.settled = false;
    Divergence& d = res.metrics.divergence;
    d.left_envelope = run.left_envelope;
    d.t = static_cast<double>(run.samples) * spec.Ts;
    if (run.left_envelope) {
      d.state = run.envelope_state;
      d.value = x(d.state);
      d.lower = envelope.lower(d.state);
      d.upper = envelope.upper(d.state);
    }
  }
  return Out(std::move(res));
}

}  // namespace tiltctl::bench
