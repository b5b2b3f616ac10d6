// Bench controllers of ch. VII: the gains they run with are the ones tests/control verifies
// against the thesis (same models, same recipe), and the steps apply them around hover.

#include <catch2/catch.hpp>

#include <cmath>

#include <tiltctl/bench/lqt_controllers.hpp>

#include "tiltctl_test/json.hpp"

namespace tb = tiltctl::bench;
using Eigen::MatrixXd;

TEST_CASE("the attitude controller runs eq 7.15's gain around the hover thrust", "[bench]") {
  const auto c = tiltctl_test::thesis_case("att_lqr_eq7_15");
  const auto a = tb::design_attitude_controller<double>(tb::identified_parameters<double>());
  REQUIRE(a.ok());
  const MatrixXd K = a.value().law.K;
  CHECK((K - c["K_reproduced"].matrix()).cwiseAbs().maxCoeff() < 1e-9);
  CHECK((K - c["K_expected_thesis"].matrix()).cwiseAbs().maxCoeff() < 1e-4);
  tb::BenchMeasurement<double> m;
  m.y(tb::kTheta4) = 0.1;
  m.y(tb::kTheta4Dot) = -0.2;
  const auto rep = tb::attitude_step(a.value(), m);
  CHECK(rep.status == tiltctl::Status::Ok);
  const Eigen::Vector2d want = Eigen::Vector2d::Constant(1.7) - K * Eigen::Vector2d(0.1, -0.2);
  CHECK((rep.u.head<2>() - want).cwiseAbs().maxCoeff() < 1e-15);
  CHECK(rep.u(2) == 0.0);  // tilts vertical (§7.2.2)
  m.y(tb::kTheta4) = std::nan("");
  const auto bad = tb::attitude_step(a.value(), m);
  CHECK(bad.status == tiltctl::Status::InvalidArgument);
  CHECK(bad.u(0) == 1.7);  // holds hover
}

TEST_CASE("the LQT controllers run the §7.3.3 gains", "[bench]") {
  const auto p = tb::lqt_design_parameters<double>();
  const auto fixed = tb::design_lqt_controller<double, 2>(p, tb::LqtDesign{false});
  REQUIRE(fixed.ok());
  const auto cf = tiltctl_test::thesis_case("lqt_fixed_rotor_sec7_3_3");
  CHECK((fixed.value().law.K_i - cf["K1_reproduced"].matrix()).cwiseAbs().maxCoeff() < 1e-9);
  CHECK((fixed.value().law.K_x - cf["Kx_reproduced"].matrix()).cwiseAbs().maxCoeff() < 1e-9);
  const auto tilt = tb::design_lqt_controller<double, 4>(p, tb::LqtDesign{true});
  REQUIRE(tilt.ok());
  const auto ct = tiltctl_test::thesis_case("lqt_tilt_rotor_sec7_3_3");
  CHECK((tilt.value().law.K_x - ct["Kx_reproduced"].matrix()).cwiseAbs().maxCoeff() < 1e-9);
  // The design flag must agree with the controller's inputs.
  CHECK(tb::design_lqt_controller<double, 2>(p, tb::LqtDesign{true}).status() ==
        tiltctl::Status::InvalidArgument);
}

TEST_CASE("one LQT step is u = trim − K1 ξ − Kx χ; the next, with χ held, has ξ += Ts e", "[bench]") {
  const auto c = tb::design_lqt_controller<double, 4>(tb::lqt_design_parameters<double>());
  REQUIRE(c.ok());
  tb::LqtState<double> s;
  s.xi << 0.01, -0.02;
  tb::BenchMeasurement<double> m;
  m.y << 0.05, 0.1, -0.02, 0.0, 0.3, 0.1;
  const tb::BenchReference<double> r{0.2, 0.3};
  const Eigen::Vector2d xi0 = s.xi;
  const auto rep = tb::lqt_step(c.value(), s, m, r);
  const auto& law = c.value().law;
  Eigen::Vector4d want = law.u_trim - law.K_i * xi0 - law.K_x * m.y;
  CHECK((rep.u - want).cwiseAbs().maxCoeff() < 1e-14);
  CHECK(rep.u(0) > 1.0);  // around the hover thrust
  // The designed (ZOH) integrator advances over an interval once its end is sampled: with the
  // state unchanged across the interval, ξ(k) = ξ(k-1) + Ts e(k-1) exactly.
  CHECK((s.xi - xi0).cwiseAbs().maxCoeff() == 0.0);
  tb::lqt_step(c.value(), s, m, r);
  CHECK((s.xi - (xi0 + 0.02 * (Eigen::Vector2d(0.05, 0.1) - Eigen::Vector2d(0.2, 0.3))))
            .cwiseAbs()
            .maxCoeff() < 1e-15);
}

TEST_CASE("the bench controllers build in float", "[bench]") {
  const auto a = tb::design_attitude_controller<float>(tb::identified_parameters<double>());
  REQUIRE(a.ok());
  tb::BenchMeasurement<float> m;
  m.y(tb::kTheta4) = 0.1f;
  CHECK(std::abs(tb::attitude_step(a.value(), m).u(0) - (1.7f - 0.1f * a.value().law.K(0, 0))) <
        1e-6f);
}
