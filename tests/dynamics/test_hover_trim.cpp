// Hover trim: docs/model.md §4 T2 (closed-form equilibria to 1e-9).

#include <catch2/catch.hpp>

#include <cmath>

#include <tiltctl/dynamics.hpp>

namespace {
constexpr double trim_test_pi = 3.141592653589793;
}

TEST_CASE("T2: quad X and hexa hover at f = m g / n with zero residual", "[dynamics][T2]") {
  const auto quad = tiltctl::make_ryll_quad({}, tiltctl::QuadLayout::X).value();
  const auto tq = tiltctl::hover_trim(quad);
  REQUIRE(tq.ok());
  CHECK(tq.value().level);
  CHECK(tq.value().feasible);
  CHECK((tq.value().f.array() - quad.mass * quad.gravity / 4.0).abs().maxCoeff() < 1e-9);
  CHECK(tq.value().q.cwiseAbs().maxCoeff() < 1e-9);
  CHECK(tq.value().residual < 1e-9);
  const auto hexa = tiltctl::make_fixed_hexa().value();
  const auto th = tiltctl::hover_trim(hexa);
  REQUIRE(th.ok());
  CHECK((th.value().f.array() - hexa.mass * hexa.gravity / 6.0).abs().maxCoeff() < 1e-9);
  CHECK(th.value().Omega(0) == Approx(std::sqrt(hexa.mass * hexa.gravity / 6.0 / 1.0e-5)));
}

TEST_CASE("T2: the tail-tilt tri needs a roll angle; trim equals the closed form",
          "[dynamics][T2]") {
  tiltctl::ExampleVehicleParams<double> p;
  p.mass = 1.5;
  p.arm_length = 0.3;
  p.coefficients.k_m = 0.016 * p.coefficients.k_f;
  const auto v = tiltctl::make_tail_tilt_tricopter(p).value();
  tiltctl::HoverTrimSettings level_only;
  level_only.free_attitude_if_needed = false;
  const auto lvl = tiltctl::hover_trim(v, level_only);
  CHECK(lvl.status() == tiltctl::Status::Infeasible);
  CHECK(std::string(lvl.message()).find("hover_trim: no hover equilibrium") == 0);

  const auto t = tiltctl::hover_trim(v);
  REQUIRE(t.ok());
  CHECK_FALSE(t.value().level);
  CHECK(t.value().feasible);
  // docs/model.md T2: tan b2 = -s2 k / L, f2 = f1 cos b2, tan phi = f2 s b2 / (f1 + f3 + f2 c b2).
  const double b2 = std::atan(-v.rotors[1].sigma * 0.016 / 0.3);
  const double cb = std::cos(b2), sb = std::sin(b2);
  const double phi = std::atan(cb * sb / (2.0 + cb * cb));
  const double f1 = 1.5 * v.gravity * std::cos(phi) / (2.0 + cb * cb);
  CHECK(std::abs(t.value().q(1, 0) - b2) < 1e-9);
  CHECK(std::abs(t.value().roll - phi) < 1e-9);
  CHECK(std::abs(t.value().pitch) < 1e-9);
  CHECK(std::abs(t.value().f(0) - f1) < 1e-9);
  CHECK(std::abs(t.value().f(1) - f1 * cb) < 1e-9);
  CHECK(std::abs(t.value().f(2) - f1) < 1e-9);
  CHECK(t.value().roll * 180.0 / trim_test_pi == Approx(-1.0166).margin(5e-5));
}

TEST_CASE("hover trims of the tilting vehicles; infeasible limits are reported", "[dynamics][T2]") {
  const auto ryll = tiltctl::hover_trim(tiltctl::make_ryll_quad().value());
  REQUIRE(ryll.ok());
  CHECK(ryll.value().level);
  const auto dual = tiltctl::hover_trim(tiltctl::make_dual_axis_quad().value());
  REQUIRE(dual.ok());
  const auto bi = tiltctl::hover_trim(tiltctl::make_thesis_bicopter().value());
  REQUIRE(bi.ok());
  CHECK(bi.value().feasible);
  CHECK(bi.value().f(0) == Approx(0.5 * 9.81).epsilon(1e-12));
  // A hexa whose motors cannot spin fast enough.
  tiltctl::ExampleVehicleParams<double> p;
  p.coefficients.omega_max = 100.0;
  const auto weak = tiltctl::hover_trim(tiltctl::make_fixed_hexa(p).value());
  REQUIRE(weak.ok());
  CHECK_FALSE(weak.value().feasible);
  CHECK(weak.value().limits_note.find("rotor 1: thrust") == 0);
  // float vehicles are trimmed in double.
  const auto tf = tiltctl::hover_trim(tiltctl::make_fixed_hexa<float>().value());
  REQUIRE(tf.ok());
  CHECK(static_cast<double>(tf.value().f(0)) == Approx(1.5 * 9.81 / 6.0).epsilon(1e-6));
}
