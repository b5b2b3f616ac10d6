// The decoupled controller of Fig 8.1: its parts are the verified designs (eq 7.15, the
// §8.5.2 altitude gains, the §8.2 observer's reference gain, the eq 8.14 MPC model), and one
// step combines them as eq 8.6 + eq 8.24 + eq 8.33 say.

#include <catch2/catch.hpp>

#include <cmath>

#include <tiltctl/bench/decoupled_controller.hpp>

#include "tiltctl_test/json.hpp"

namespace tb = tiltctl::bench;
using Eigen::MatrixXd;

TEST_CASE("the decoupled controller is built from the verified designs", "[bench]") {
  const auto d = tb::design_decoupled_controller<double>(tb::identified_parameters<double>());
  REQUIRE(d.ok());
  const auto& c = d.value();
  const auto att = tiltctl_test::thesis_case("att_lqr_eq7_15");
  CHECK((MatrixXd(c.attitude.law.K) - att["K_reproduced"].matrix()).cwiseAbs().maxCoeff() < 1e-9);
  const auto alt = tiltctl_test::thesis_case("alt_lqt_sec8_5_2");
  CHECK((MatrixXd(c.altitude.K_i) - alt["K1_reproduced"].matrix()).cwiseAbs().maxCoeff() < 1e-9);
  CHECK((MatrixXd(c.altitude.K_x) - alt["Kx_reproduced"].matrix()).cwiseAbs().maxCoeff() < 1e-9);
  const auto obs = tiltctl_test::thesis_case("observer_model_sec8_2");
  CHECK((MatrixXd(c.observer.L) - obs["L_obs_predictor_reference"].matrix()).cwiseAbs().maxCoeff() <
        1e-6);
  const auto mpc = tiltctl_test::thesis_case("mpc_models_sec8_1")["eq8_14"];
  CHECK((c.mpc_problem.A - mpc["A"].matrix()).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(c.mpc_problem.Nx == 18);
  CHECK(c.mpc_problem.Nu == 6);
  CHECK(c.mpc_problem.u_max(0) == 0.3491);
}

TEST_CASE("one decoupled step: thrust from the LQR and LQT, tilts from the MPC", "[bench]") {
  tb::DecoupledDesign w;
  w.state = tb::StateSource::Measured;
  const auto d = tb::design_decoupled_controller<double>(tb::identified_parameters<double>(), w);
  REQUIRE(d.ok());
  auto ws = tb::make_decoupled_workspace(d.value());
  REQUIRE(ws.ok());
  tb::BenchMeasurement<double> m;
  m.y << 0.0, 0.05, 0.02, 0.0, 0.0, 0.0;
  m.tilt_state.setZero();
  const tb::BenchReference<double> r{0.1, 0.2};
  const auto rep = tb::decoupled_step(d.value(), ws.value(), m, r);
  CHECK(rep.status == tiltctl::Status::Ok);
  CHECK_FALSE(rep.fallback);
  const auto& c = d.value();
  const Eigen::Vector2d f_att =
      Eigen::Vector2d::Constant(1.7) - c.attitude.law.K * Eigen::Vector2d(0.02, 0);
  const Eigen::Vector2d f_alt = -c.altitude.K_x * Eigen::Vector2d(0.05, 0);  // ξ starts at 0
  CHECK((rep.u.head<2>() - (f_att + f_alt)).cwiseAbs().maxCoeff() < 1e-14);
  // θ1 is short of its reference: the MPC tilts within [0, 20°].
  CHECK(rep.u.tail<2>().minCoeff() >= -1e-12);  // the QP's rounding
  CHECK(rep.u.tail<2>().maxCoeff() <= 0.3491 + 1e-12);
  CHECK(rep.u.tail<2>().maxCoeff() > 0.0);
  CHECK(rep.qp_iterations > 0);
}

TEST_CASE("a NaN measurement is reported and held safe", "[bench]") {
  for (const auto source :
       {tb::StateSource::Observer, tb::StateSource::ObserverPredictor, tb::StateSource::Measured}) {
    tb::DecoupledDesign w;
    w.state = source;
    const auto d = tb::design_decoupled_controller<double>(tb::identified_parameters<double>(), w);
    REQUIRE(d.ok());
    auto ws = tb::make_decoupled_workspace(d.value());
    REQUIRE(ws.ok());
    tb::BenchMeasurement<double> m;
    m.tilt_state.setZero();
    m.y(tb::kTheta1) = std::nan("");
    const auto rep = tb::decoupled_step(d.value(), ws.value(), m, {0.1, 0.2});
    CHECK(rep.status == tiltctl::Status::InvalidArgument);
    CHECK(rep.u.allFinite());
    CHECK(rep.u.tail<2>().minCoeff() >= -1e-12);  // the QP's rounding
    CHECK(rep.u.tail<2>().maxCoeff() <= 0.3491 + 1e-12);
  }
}

TEST_CASE("the decoupled design refuses what it cannot build", "[bench]") {
  tb::DecoupledDesign w;
  w.Nu = 0;
  const auto d = tb::design_decoupled_controller<double>(tb::identified_parameters<double>(), w);
  CHECK(d.status() == tiltctl::Status::InvalidArgument);
  CHECK(std::string(d.message()).find("Nu") != std::string::npos);
  tb::DecoupledDesign v;
  v.mpc_R = {{0.2, 0.0}};
  CHECK_FALSE(tb::design_decoupled_controller<double>(tb::identified_parameters<double>(), v).ok());
}
