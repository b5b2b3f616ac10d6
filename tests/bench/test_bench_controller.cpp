// make_bench_controller / BenchController (bench/bench_controller.hpp): every kind steps exactly
// as its own design and run-time call do, the spec's Ts overrides the weights' Ts, the
// decoupled limits come from its design, and a failing design says "controller: ".

#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include <tiltctl/bench/bench_controller.hpp>

namespace tb = tiltctl::bench;

namespace {

// A measurement sequence off hover: a θ1/θ2/θ4 offset that moves from sample to sample.
tb::BenchMeasurement<double> bc_measurement(int k) {
  tb::BenchMeasurement<double> m;
  const double s = std::sin(0.3 * k);
  m.y << 0.05 * s, 0.1 + 0.02 * s, -0.03 * s, 0.2 * s, -0.1 * s, 0.05 * s;
  return m;
}

tb::ExperimentSpec bc_spec(tb::ControllerKind kind) {
  tb::ExperimentSpec s;
  s.controller = kind;
  s.Ts = 0.01;  // not the weights' 0.02: the spec's Ts must win
  if (kind == tb::ControllerKind::LqtFixed || kind == tb::ControllerKind::LqtTilt)
    s.design_parameters = tb::lqt_design_parameters<double>();
  return s;
}

}  // namespace

TEST_CASE("bench controller: each kind steps as its own design at the spec's Ts", "[bench]") {
  const tb::BenchReference<double> r{0.1, 0.2};
  SECTION("attitude LQR") {
    const auto s = bc_spec(tb::ControllerKind::AttitudeLqr);
    auto c = tb::make_bench_controller(s);
    REQUIRE(c.ok());
    tb::AttitudeDesign w = s.attitude;
    w.Ts = 0.01;
    const auto direct = tb::design_attitude_controller<double>(s.design_parameters, w);
    REQUIRE(direct.ok());
    tb::AttitudeDesign w2 = s.attitude;  // Ts 0.02: different gains, a different command
    const auto at_02 = tb::design_attitude_controller<double>(s.design_parameters, w2);
    REQUIRE(at_02.ok());
    for (int k = 0; k < 20; ++k) {
      const auto m = bc_measurement(k);
      const auto got = c.value().step(m, r);
      CHECK(got.u == tb::attitude_step(direct.value(), m).u);
      if (k > 0) CHECK(got.u != tb::attitude_step(at_02.value(), m).u);
    }
  }
  SECTION("LQT, fixed and tilting rotors (the integrator state is carried)") {
    for (const auto kind : {tb::ControllerKind::LqtFixed, tb::ControllerKind::LqtTilt}) {
      const auto s = bc_spec(kind);
      auto c = tb::make_bench_controller(s);
      REQUIRE(c.ok());
      tb::LqtDesign w = s.lqt;
      w.Ts = 0.01;
      w.tilting = kind == tb::ControllerKind::LqtTilt;
      const auto fixed = tb::design_lqt_controller<double, 2>(s.design_parameters, w);
      const auto tilt = tb::design_lqt_controller<double, 4>(s.design_parameters, w);
      REQUIRE((w.tilting ? tilt.ok() : fixed.ok()));
      tb::LqtState<double> state;
      for (int k = 0; k < 20; ++k) {
        const auto m = bc_measurement(k);
        const auto got = c.value().step(m, r);
        const auto want = w.tilting ? tb::lqt_step(tilt.value(), state, m, r)
                                    : tb::lqt_step(fixed.value(), state, m, r);
        CHECK(got.u == want.u);
      }
    }
  }
  SECTION("decoupled LQR + LQT + MPC, and its declared tilt limits") {
    auto s = bc_spec(tb::ControllerKind::Decoupled);
    s.decoupled.alpha_max = 0.25;
    auto c = tb::make_bench_controller(s);
    REQUIRE(c.ok());
    CHECK(c.value().tilt_min == s.decoupled.alpha_min);
    CHECK(c.value().tilt_max == 0.25);
    tb::DecoupledDesign w = s.decoupled;
    w.attitude.Ts = 0.01;
    const auto d = tb::design_decoupled_controller<double>(s.design_parameters, w);
    REQUIRE(d.ok());
    auto ws = tb::make_decoupled_workspace(d.value());
    REQUIRE(ws.ok());
    for (int k = 0; k < 20; ++k) {
      const auto m = bc_measurement(k);
      const auto got = c.value().step(m, r);
      const auto want = tb::decoupled_step(d.value(), ws.value(), m, r);
      CHECK(got.u == want.u);
      CHECK(got.qp_iterations == want.qp_iterations);
    }
  }
}

TEST_CASE("bench controller: a failing design names the controller", "[bench]") {
  auto s = bc_spec(tb::ControllerKind::AttitudeLqr);
  s.attitude.R = {{0.0, 0.2}};  // R must be positive definite
  const auto c = tb::make_bench_controller(s);
  REQUIRE_FALSE(c.ok());
  CHECK(std::string(c.message()).rfind("controller: ", 0) == 0);
}
