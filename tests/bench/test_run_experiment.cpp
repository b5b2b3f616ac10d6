// The thesis experiments on the simulated bench (nonlinear plant, encoder quantisation, IMU
// noise; seeds fixed): which claims the model reproduces, and the two it does not reproduce
// as printed, asserted as what the model does (docs/reproduction.md gives the evidence); and the
// bench's envelope: a run whose state leaves it ends as diverged, with where and when.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <tiltctl/bench/run_experiment.hpp>

namespace tb = tiltctl::bench;

namespace {
constexpr double kDeg = M_PI / 180.0;

// The bench's sensors: 4000-count encoders, 0.5° / 0.5 °/s white noise on the IMU.
tb::ExperimentSpec bench_experiment(tb::ControllerKind kind) {
  tb::ExperimentSpec s;
  s.controller = kind;
  s.sensors.theta4_noise = 0.5 * kDeg;
  s.sensors.gyro_noise = 0.5 * kDeg;
  s.seed = 1;
  if (kind == tb::ControllerKind::LqtFixed || kind == tb::ControllerKind::LqtTilt)
    s.design_parameters = tb::lqt_design_parameters<double>();
  return s;
}

tb::ExperimentMetrics run(const tb::ExperimentSpec& s) {
  const auto r = tb::run_experiment(s);
  REQUIRE(r.ok());
  REQUIRE_FALSE(r.value().metrics.diverged);
  return r.value().metrics;
}

tb::ExperimentSpec case_8_5_1(int which) {
  auto s = bench_experiment(tb::ControllerKind::Decoupled);
  s.duration = 30;
  s.decoupled.prediction = tb::LateralPrediction::WithoutTiltDynamics;
  s.decoupled.state = tb::StateSource::Measured;
  s.decoupled.mpc_Q = {{5, 0.01}};
  s.decoupled.mpc_R = {{1, 1}};
  s.decoupled.Nx = 12;
  s.decoupled.Nu = 6;
  s.plant.options.tilt = which == 3 ? tb::TiltActuator::Servo : tb::TiltActuator::Ideal;
  if (which == 2) s.plant.options.lateral = tb::LateralResponse::ThirdOrderFit;
  s.theta1_reference = {{0, 30 * kDeg}};
  return s;
}

tb::ExperimentSpec sec_8_5_2(tb::ControllerKind kind) {
  auto s = bench_experiment(kind);
  s.theta1_reference = {{10, 10 * kDeg}};
  s.theta2_reference = {{0, 20 * kDeg}};
  return s;
}
}  // namespace

TEST_CASE("§7.3.3: tilting rotors lower the lateral RMS error of the LQT", "[bench][thesis]") {
  // Same plant (identified, with servos) and seed for both; the thesis reports −28.5 %, a
  // linear study of the same models −21 … −23 %.
  auto fixed = bench_experiment(tb::ControllerKind::LqtFixed);
  auto tilt = bench_experiment(tb::ControllerKind::LqtTilt);
  for (auto* s : {&fixed, &tilt}) {
    s->theta1_reference = {{10, 10 * kDeg}};
    s->theta2_reference = {{0, 18.7 * kDeg}};
  }
  const auto mf = run(fixed), mt = run(tilt);
  const double ratio = mt.tracked[0].rms / mf.tracked[0].rms;
  CHECK(ratio < 0.9);
  CHECK(ratio > 0.7);
  // Vertical: θ2 is decoupled and both LQTs share the θ2 gains, so "similar".
  CHECK(std::abs(mt.tracked[1].rms / mf.tracked[1].rms - 1) < 0.02);
  // The tilt LQT's commands are antisymmetric: one is always below the 0° stop.
  CHECK(mt.tilt_command_min < -1 * kDeg);
  CHECK(mt.max_constraint_violation > 1 * kDeg);
  CHECK(mt.settled);  // stable only because the mechanism clips the negative tilt
}

TEST_CASE("§8.5.1: the MPC without tilt dynamics converges only on its own model",
          "[bench][thesis]") {
  const auto c1 = run(case_8_5_1(1));
  CHECK(c1.settled);
  CHECK(c1.max_constraint_violation < 1e-9);
  // Eq 6.11's lightly damped pair, excited by bang-bang α, swings θ1 past the bench's ±90°
  // travel (the linear study's ±650°, "unphysical"): the run ends there, diverged.
  const auto r2 = tb::run_experiment(case_8_5_1(2));
  REQUIRE(r2.ok());
  const auto& c2 = r2.value().metrics;
  CHECK(c2.diverged);
  CHECK_FALSE(c2.settled);
  CHECK(c2.divergence.left_envelope);
  CHECK(c2.divergence.state == tb::kPlantTheta1);
  CHECK(std::abs(c2.divergence.value) > 90 * kDeg);
  CHECK(c2.samples < c2.planned_samples);
  double swing = 0;  // the recorded trace stays inside the travel and swings widely in it
  for (const auto& j : r2.value().trace.joints) swing = std::max(swing, std::abs(j(tb::kTheta1)));
  CHECK(swing <= 90 * kDeg);
  CHECK(swing > 60 * kDeg);
  const auto c3 = run(case_8_5_1(3));  // the servos of eq 8.13: a limit cycle within the limits
  CHECK_FALSE(c3.settled);
  CHECK(c3.theta1_oscillation > 5 * kDeg);
  for (const auto* m : {&c2, &c3}) {
    CHECK(m->max_constraint_violation < 1e-9);
    CHECK(m->tilt_command_min > -1e-9);
    CHECK(m->tilt_command_max < 0.3491 + 1e-9);
  }
}

TEST_CASE("§8.5.2: the MPC with tilt dynamics tracks within the tilt limits the LQT leaves",
          "[bench][thesis]") {
  auto full = sec_8_5_2(tb::ControllerKind::Decoupled);
  full.decoupled.state = tb::StateSource::Measured;  // the servo states from the simulation
  const auto mpc = run(full);
  const auto lqt = run(sec_8_5_2(tb::ControllerKind::LqtTilt));
  CHECK(mpc.settled);
  CHECK(mpc.tilt_command_min > -1e-9);
  CHECK(mpc.tilt_command_max < 0.3491 + 1e-9);
  CHECK(mpc.tilt_command_max > 19 * kDeg);  // it uses the whole range after the step
  CHECK(mpc.qp_failures == 0);
  CHECK(lqt.tilt_command_min < -1 * kDeg);  // the LQT leaves [0, 20°]
  CHECK(mpc.tracked[0].rms < 0.8 * lqt.tracked[0].rms);
}

TEST_CASE("§8.5.2 with the observer: 4000-count encoders leave a limit cycle", "[bench][thesis]") {
  // The bench reads θ̇1 as Δcount / Ts (0.079 rad/s steps). With the observer weights of the
  // thesis (α states trusted to their model, Q = 1e3), that quantisation reaches the tilt
  // estimates and the loop keeps cycling by about ±1–2°, inside the tilt limits. The thesis's
  // "satisfactory" tracking is reproduced with exact or finer encoders.
  const auto bench = run(sec_8_5_2(tb::ControllerKind::Decoupled));
  CHECK_FALSE(bench.settled);
  CHECK(bench.theta1_oscillation < 3 * kDeg);
  CHECK(std::abs(bench.tracked[0].final_error) < 4 * kDeg);
  CHECK(bench.tracked[1].settled);
  CHECK(bench.max_constraint_violation < 1e-9);
  auto exact = sec_8_5_2(tb::ControllerKind::Decoupled);
  exact.sensors.encoder_counts_per_rev = 0;
  CHECK(run(exact).settled);
  auto fine = sec_8_5_2(tb::ControllerKind::Decoupled);
  fine.sensors.encoder_counts_per_rev = 16000;
  CHECK(run(fine).settled);
}

TEST_CASE("§7.2.2: the attitude LQR brings θ4 back from 7° (Fig 7.1)", "[bench][thesis]") {
  auto s = bench_experiment(tb::ControllerKind::AttitudeLqr);
  s.duration = 10;
  s.plant.options.tilt = tb::TiltActuator::Ideal;
  s.initial_state(tb::kPlantTheta4) = 7 * kDeg;
  const auto m = run(s);
  REQUIRE(m.tracked.size() == 1);
  CHECK(m.tracked[0].output == "theta4");
  CHECK(m.settled);
  CHECK_FALSE(m.commands_tilt);
}

TEST_CASE("experiments are deterministic in their seed", "[bench]") {
  auto s = sec_8_5_2(tb::ControllerKind::Decoupled);
  s.duration = 1;
  const auto a = tb::run_experiment(s), b = tb::run_experiment(s);
  s.seed = 2;
  const auto c = tb::run_experiment(s);
  REQUIRE((a.ok() && b.ok() && c.ok()));
  CHECK(a.value().trace.measured == b.value().trace.measured);
  CHECK(a.value().trace.command == b.value().trace.command);
  CHECK(a.value().trace.measured != c.value().trace.measured);
  CHECK(a.value().metrics.samples == 50);
}

TEST_CASE("a spec that cannot run is refused with the field named", "[bench]") {
  tb::ExperimentSpec s;
  s.Ts = 0;
  CHECK(std::string(tb::run_experiment(s).message()).find("Ts") != std::string::npos);
  s = {};
  s.duration = -1;
  CHECK(std::string(tb::run_experiment(s).message()).find("duration") != std::string::npos);
  s = {};
  s.substeps = 0;
  CHECK(tb::run_experiment(s).status() == tiltctl::Status::InvalidArgument);
  s = {};
  s.decoupled.Nx = 0;
  CHECK(std::string(tb::run_experiment(s).message()).find("Nx") != std::string::npos);
}

TEST_CASE("the bench's envelope: joints within ±90°, servo tilts within the mechanism's stops",
          "[bench]") {
  tb::BenchPlant<double> plant;
  plant.p = tb::identified_parameters<double>();
  plant.options.tilt = tb::TiltActuator::Servo;
  auto e = tb::bench_envelope(plant);
  for (const int i : {tb::kPlantTheta1, tb::kPlantTheta2, tb::kPlantTheta4}) {
    CHECK(e.lower(i) == Approx(-M_PI / 2));
    CHECK(e.upper(i) == Approx(M_PI / 2));
  }
  // alpha 0…20° inside the linkage's 0…35°: [0 − 3.5°, 35° + 3.5°].
  CHECK(e.lower(tb::kPlantAlpha1) == Approx(-3.5 * kDeg));
  CHECK(e.upper(tb::kPlantAlpha2) == Approx(38.5 * kDeg));
  for (const int i : {tb::kPlantTheta1Dot, tb::kPlantF1, tb::kPlantFit0})
    CHECK(std::isinf(e.upper(i)));
  plant.p.alpha_min = -60 * kDeg;  // a wider declared excursion widens the box
  e = tb::bench_envelope(plant);
  CHECK(e.lower(tb::kPlantAlpha1) == Approx(-60 * kDeg - 9.5 * kDeg));
  plant.options.tilt = tb::TiltActuator::Ideal;  // no servo states to bound
  CHECK(std::isinf(tb::bench_envelope(plant).upper(tb::kPlantAlpha1)));
  CHECK(std::string(tb::plant_state_name(tb::kPlantTheta2Dot)) == "theta2_dot");
  CHECK(std::string(tb::plant_state_name(99)) == "?");
}

TEST_CASE("an absurd coupling diverges at once, reported with finite metrics", "[bench]") {
  // a41 = 1e300 (θ4 → θ̈1): without the envelope the state stays finite long enough for the
  // RMS error to overflow to inf; with it the run stops in the first samples.
  auto s = sec_8_5_2(tb::ControllerKind::Decoupled);
  s.duration = 2;
  s.plant.p.a41 = 1e300;
  const auto r = tb::run_experiment(s);
  REQUIRE(r.ok());
  const auto& m = r.value().metrics;
  CHECK(m.diverged);
  CHECK_FALSE(m.settled);
  CHECK(m.samples < 10);
  for (const auto& e : m.tracked) CHECK(std::isfinite(e.rms));
  CHECK(std::isfinite(m.theta1_oscillation));
  CHECK(m.divergence.t == Approx(m.samples * s.Ts));
}

TEST_CASE("an unstable but finite plant leaves the envelope long before it overflows", "[bench]") {
  // Joint 4 turned into an inverted pendulum (c < 0, three times the identified stiffness):
  // the attitude LQR designed for c > 0 cannot hold it; θ4 leaves ±90° within seconds.
  auto s = bench_experiment(tb::ControllerKind::AttitudeLqr);
  s.duration = 10;
  s.plant.p.c = -3 * s.design_parameters.c;
  s.initial_state(tb::kPlantTheta4) = 5 * kDeg;
  const auto r = tb::run_experiment(s);
  REQUIRE(r.ok());
  const auto& m = r.value().metrics;
  CHECK(m.diverged);
  CHECK(m.divergence.left_envelope);
  CHECK(m.divergence.state == tb::kPlantTheta4);
  CHECK(std::abs(m.divergence.value) > 90 * kDeg);
  CHECK(std::abs(m.divergence.value) < 180 * kDeg);  // caught on the way, not after a blow-up
  CHECK(m.divergence.lower == Approx(-M_PI / 2));
  CHECK(m.divergence.upper == Approx(M_PI / 2));
  CHECK(m.samples < m.planned_samples);
}

TEST_CASE("an initial state outside the envelope runs no sample", "[bench]") {
  auto s = sec_8_5_2(tb::ControllerKind::Decoupled);
  s.duration = 1;
  s.initial_state(tb::kPlantTheta1) = 120 * kDeg;
  const auto r = tb::run_experiment(s);
  REQUIRE(r.ok());
  CHECK(r.value().metrics.diverged);
  CHECK(r.value().metrics.samples == 0);
  CHECK(r.value().metrics.divergence.state == tb::kPlantTheta1);
  CHECK(r.value().metrics.divergence.t == 0);
}

TEST_CASE("the progress callback counts the samples up to the end", "[bench]") {
  auto s = sec_8_5_2(tb::ControllerKind::Decoupled);
  s.duration = 1;  // 50 samples: called at every sample (every max(1, 50 / 100)), then at 50
  std::vector<int> seen;
  const auto r = tb::run_experiment(s, [&](int done, int planned) {
    CHECK(planned == 50);
    seen.push_back(done);
  });
  REQUIRE(r.ok());
  REQUIRE(seen.size() == 51);
  for (int k = 0; k <= 50; ++k) CHECK(seen[static_cast<std::size_t>(k)] == k);
}
