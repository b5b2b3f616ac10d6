// The robustness sweep: the cases vary the plant only, and threads do not change results.

#include <catch2/catch.hpp>

#include <tiltctl/bench/robustness.hpp>

namespace tb = tiltctl::bench;

TEST_CASE("the sweep varies the plant and keeps the controller's model", "[bench]") {
  tb::ExperimentSpec base;
  base.name = "x";
  const auto cases = tb::robustness_cases(base);
  REQUIRE(cases.size() >= 15);
  CHECK(cases[0].label == "nominal");
  for (const auto& c : cases) {
    CHECK(c.spec.design_parameters.e_tilt == base.design_parameters.e_tilt);
    CHECK(c.spec.controller == base.controller);
  }
  bool found = false;
  for (const auto& c : cases) {
    if (c.label == "plant e_tilt1 x0.8") {
      found = true;
      CHECK(c.spec.plant.p.e_tilt[0] == Approx(0.8 * base.plant.p.e_tilt[0]));
      CHECK(c.spec.plant.p.e_tilt[1] == base.plant.p.e_tilt[1]);
    }
    if (c.label == "plant servo bandwidth x2") {
      CHECK(c.spec.plant.p.servo[0].wn2() == Approx(4 * base.plant.p.servo[0].wn2()));
      CHECK(c.spec.plant.p.servo[0].two_zeta_wn() == Approx(2 * base.plant.p.servo[0].two_zeta_wn()));
    }
  }
  CHECK(found);
}

TEST_CASE("run_sweep gives the same outcomes with one or several threads", "[bench]") {
  tb::ExperimentSpec base;
  base.duration = 0.5;
  base.theta1_reference = {{0, 0.1}};
  auto cases = tb::robustness_cases(base);
  cases.resize(6);
  const auto one = tb::run_sweep(cases, 1), many = tb::run_sweep(cases, 3);
  REQUIRE(one.size() == cases.size());
  REQUIRE(many.size() == cases.size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    CHECK(one[i].label == cases[i].label);
    CHECK(many[i].label == cases[i].label);
    CHECK(one[i].status == tiltctl::Status::Ok);
    CHECK(one[i].metrics.tracked[0].rms == many[i].metrics.tracked[0].rms);
    CHECK(one[i].metrics.samples == 25);
  }
}
