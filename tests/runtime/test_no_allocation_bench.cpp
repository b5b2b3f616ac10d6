// The bench's run-time steps allocate nothing: the controllers of ch. VII (attitude LQR, LQT
// fixed and tilting) and the decoupled controller of Fig 8.1 with each state source, and the
// nonlinear plant's right-hand side, over closed loops with reference steps and a NaN sample.

#include <catch2/catch.hpp>

#include <limits>

#include <tiltctl/bench/decoupled_controller.hpp>
#include <tiltctl/bench/lqt_controllers.hpp>
#include <tiltctl/bench/plant.hpp>
#include <tiltctl/sim/rk4.hpp>

#include "tiltctl_test/no_allocation.hpp"

namespace tb = tiltctl::bench;

namespace {
// 400 samples of a closed loop on the nonlinear plant with `step`, inside one no-allocation
// scope; sample 200 measures NaN. Returns the allocations.
template <class Step>
std::size_t no_alloc_loop(Step&& step) {
  tb::BenchPlant<double> plant{tb::identified_parameters<double>(), {}};
  tb::PlantVector<double> x = tb::hover_state(plant);
  tb::BenchMeasurement<double> m;
  tiltctl_test::NoAllocationScope guard;
  for (int k = 0; k < 400; ++k) {
    m.y << x(tb::kPlantTheta1), x(tb::kPlantTheta2), x(tb::kPlantTheta4), x(tb::kPlantTheta1Dot),
        x(tb::kPlantTheta2Dot), x(tb::kPlantTheta4Dot);
    m.tilt_state << x(tb::kPlantAlpha1), x(tb::kPlantAlpha1Dot), x(tb::kPlantAlpha2),
        x(tb::kPlantAlpha2Dot);
    if (k == 200) m.y(0) = std::numeric_limits<double>::quiet_NaN();
    const tb::BenchReference<double> r{k < 100 ? 0.0 : 0.17, 0.2};
    const tb::ControlReport<double> rep = step(m, r);
    auto rhs = [&](double, const tb::PlantVector<double>& s, tb::PlantVector<double>& ds) noexcept {
      tb::plant_rhs(plant, s, rep.u, ds);
    };
    tiltctl::sim::rk4_sample(rhs, 0.02 * k, 0.02, 10, x);
  }
  return guard.release();
}
}  // namespace

TEST_CASE("the ch. VII bench controllers allocate nothing", "[runtime][bench]") {
  const auto att = tb::design_attitude_controller<double>(tb::identified_parameters<double>());
  const auto fixed = tb::design_lqt_controller<double, 2>(tb::lqt_design_parameters<double>(),
                                                          tb::LqtDesign{false});
  const auto tilt = tb::design_lqt_controller<double, 4>(tb::lqt_design_parameters<double>());
  REQUIRE((att.ok() && fixed.ok() && tilt.ok()));
  CHECK(no_alloc_loop(
            [&](const auto& m, const auto&) { return tb::attitude_step(att.value(), m); }) == 0);
  tb::LqtState<double> s2, s4;
  CHECK(no_alloc_loop([&](const auto& m, const auto& r) {
          return tb::lqt_step(fixed.value(), s2, m, r);
        }) == 0);
  CHECK(no_alloc_loop([&](const auto& m, const auto& r) {
          return tb::lqt_step(tilt.value(), s4, m, r);
        }) == 0);
}

TEST_CASE("the decoupled controller's step allocates nothing", "[runtime][bench]") {
  for (const auto source :
       {tb::StateSource::Observer, tb::StateSource::ObserverPredictor, tb::StateSource::Measured}) {
    for (const auto prediction :
         {tb::LateralPrediction::WithTiltDynamics, tb::LateralPrediction::WithoutTiltDynamics}) {
      tb::DecoupledDesign w;
      w.state = source;
      w.prediction = prediction;
      w.dalpha_max = 0.05;
      const auto c =
          tb::design_decoupled_controller<double>(tb::identified_parameters<double>(), w);
      REQUIRE(c.ok());
      auto ws = tb::make_decoupled_workspace(c.value());
      REQUIRE(ws.ok());
      int fallbacks = 0;
      CHECK(no_alloc_loop([&](const auto& m, const auto& r) {
              const auto rep = tb::decoupled_step(c.value(), ws.value(), m, r);
              fallbacks += rep.fallback;
              return rep;
            }) == 0);
      CHECK(fallbacks <= 1);  // at most the NaN sample
    }
  }
}
