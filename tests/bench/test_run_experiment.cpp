// The thesis experiments on the simulated bench (nonlinear plant, encoder quantisation, IMU
// noise; seeds fixed): which claims the model reproduces, and the two it does not reproduce
// as printed, asserted as what the model does (docs/reproduction.md gives the evidence).

#include <catch2/catch.hpp>

#include <cmath>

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
  const auto c2 = run(case_8_5_1(2));  // eq 6.11's lightly damped pair, excited by bang-bang α
  CHECK_FALSE(c2.settled);
  CHECK(c2.theta1_oscillation > 10 * kDeg);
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
