// ExperimentSpec helpers: reference steps, which controllers command tilts, tracked outputs,
// and the defaults (the §8.5.2 experiment on the identified servo plant).

#include <catch2/catch.hpp>

#include <tiltctl/bench/experiment.hpp>

namespace tb = tiltctl::bench;

TEST_CASE("reference steps hold their value from their time on", "[bench]") {
  const std::vector<tb::ReferenceStep> r = {{0, 0.1}, {10, 0.2}};
  CHECK(tb::reference_at(r, -1) == 0.0);
  CHECK(tb::reference_at(r, 0) == 0.1);
  CHECK(tb::reference_at(r, 9.99) == 0.1);
  CHECK(tb::reference_at(r, 10) == 0.2);
  CHECK(tb::reference_at({}, 5) == 0.0);
}

TEST_CASE("tilt commands and tracked outputs per controller", "[bench]") {
  CHECK_FALSE(tb::commands_tilt(tb::ControllerKind::AttitudeLqr));
  CHECK_FALSE(tb::commands_tilt(tb::ControllerKind::LqtFixed));
  CHECK(tb::commands_tilt(tb::ControllerKind::LqtTilt));
  CHECK(tb::commands_tilt(tb::ControllerKind::Decoupled));
  CHECK(tb::tracked_outputs(tb::ControllerKind::AttitudeLqr) == std::vector<std::string>{"theta4"});
  CHECK(tb::tracked_outputs(tb::ControllerKind::Decoupled) ==
        std::vector<std::string>({"theta1", "theta2"}));
}

TEST_CASE("the default experiment is §8.5.2's set-up at hover", "[bench]") {
  const tb::ExperimentSpec s;
  CHECK(s.controller == tb::ControllerKind::Decoupled);
  CHECK(s.plant.options.tilt == tb::TiltActuator::Servo);
  CHECK(s.plant.p.e_tilt == tb::identified_parameters<double>().e_tilt);
  CHECK(s.initial_state == tb::hover_state(s.plant));
  CHECK(s.sensors.encoder_counts_per_rev == 4000);
  CHECK(s.Ts == 0.02);
  CHECK(s.decoupled.Nx == 18);
  CHECK(s.decoupled.Nu == 6);
}
