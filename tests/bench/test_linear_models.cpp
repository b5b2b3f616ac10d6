// Bench linear models, built from a parameter set, against the matrices of the independent
// reproduction (tests/data/thesis_gains.json: scipy, cross-checked with Octave).

#include <catch2/catch.hpp>

#include <tiltctl/bench/linear_models.hpp>

#include "tiltctl_test/json.hpp"

using Eigen::MatrixXd;
namespace tb = tiltctl::bench;

namespace {
double max_diff(const MatrixXd& a, const MatrixXd& b) {
  REQUIRE(a.rows() == b.rows());
  REQUIRE(a.cols() == b.cols());
  return (a - b).cwiseAbs().maxCoeff();
}
}  // namespace

TEST_CASE("eq 5.40 with the LQT design set is the plant of the §7.3.3 gains", "[bench]") {
  for (const bool tilting : {false, true}) {
    const auto c =
        tiltctl_test::thesis_case(tilting ? "lqt_tilt_rotor_sec7_3_3" : "lqt_fixed_rotor_sec7_3_3");
    const auto m = tb::lqt_design_model(tb::lqt_design_parameters<double>(), tilting);
    CHECK(max_diff(m.A, c["A_plant"].matrix()) == 0.0);
    CHECK(max_diff(m.B, c["B_plant"].matrix()) == 0.0);
    CHECK(max_diff(m.C, c["C"].matrix()) == 0.0);
  }
}

TEST_CASE("attitude and altitude models are the plants of eq 7.15 and §8.5.2", "[bench]") {
  const auto p = tb::identified_parameters<double>();
  const auto att = tiltctl_test::thesis_case("att_lqr_eq7_15");
  CHECK(max_diff(tb::attitude_model(p).A, att["A"].matrix()) == 0.0);
  CHECK(max_diff(tb::attitude_model(p).B, att["B"].matrix()) == 0.0);
  const auto alt = tiltctl_test::thesis_case("alt_lqt_sec8_5_2");
  CHECK(max_diff(tb::altitude_model(p).A, alt["A_plant"].matrix()) == 0.0);
  CHECK(max_diff(tb::altitude_model(p).B, alt["B_plant"].matrix()) == 0.0);
  CHECK(max_diff(tb::altitude_model(p).C, alt["C"].matrix()) == 0.0);
}

TEST_CASE("eqs 8.2, 8.10 and 8.14 from the identified set", "[bench]") {
  const auto p = tb::identified_parameters<double>();
  const auto c = tiltctl_test::thesis_case("mpc_models_sec8_1");
  const MatrixXd K_bar = c["inner_loop_K"].matrix();
  const auto m82 = tb::decoupled_model(p);
  CHECK(max_diff(m82.A, c["eq8_2"]["A"].matrix()) == 0.0);
  CHECK(max_diff(m82.B, c["eq8_2"]["B"].matrix()) == 0.0);

  const auto m810 = tb::lateral_model_without_tilt_dynamics(p, K_bar, 0.02);
  REQUIRE(m810.ok());
  CHECK(max_diff(m810.value().model.A, c["eq8_10"]["A"].matrix()) < 1e-12);
  CHECK(max_diff(m810.value().model.B, c["eq8_10"]["B"].matrix()) < 1e-12);
  CHECK(max_diff(m810.value().C, c["eq8_10"]["C"].matrix()) == 0.0);

  const auto m814 = tb::lateral_model_with_tilt_dynamics(p, K_bar, 0.02);
  REQUIRE(m814.ok());
  CHECK(max_diff(m814.value().model.A, c["eq8_14"]["A"].matrix()) < 1e-12);
  CHECK(max_diff(m814.value().model.B, c["eq8_14"]["B"].matrix()) < 1e-12);
  CHECK(max_diff(m814.value().C, c["eq8_14"]["C"].matrix()) == 0.0);
  CHECK(m814.value().model.Ts == 0.02);
}

TEST_CASE("eq 8.16 observer model from the identified set", "[bench]") {
  const auto c = tiltctl_test::thesis_case("observer_model_sec8_2");
  const auto m = tb::observer_model(tb::identified_parameters<double>());
  CHECK(max_diff(m.A, c["A"].matrix()) == 0.0);
  CHECK(max_diff(m.B, c["B"].matrix()) == 0.0);
  CHECK(max_diff(m.C, c["C"].matrix()) == 0.0);
}

TEST_CASE("the lateral models refuse a wrong inner-loop gain and a bad Ts", "[bench]") {
  const auto p = tb::identified_parameters<double>();
  const auto bad_size = tb::lateral_model_with_tilt_dynamics(p, MatrixXd::Zero(2, 3), 0.02);
  CHECK(bad_size.status() == tiltctl::Status::InvalidArgument);
  CHECK(std::string(bad_size.message()).find("K_bar") != std::string::npos);
  MatrixXd nan_k = MatrixXd::Zero(2, 2);
  nan_k(0, 0) = std::nan("");
  CHECK_FALSE(tb::lateral_model_without_tilt_dynamics(p, nan_k, 0.02).ok());
  const auto bad_ts = tb::lateral_model_without_tilt_dynamics(p, MatrixXd::Zero(2, 2), 0.0);
  CHECK(bad_ts.status() == tiltctl::Status::InvalidArgument);
  CHECK(std::string(bad_ts.message()).find("lateral model") != std::string::npos);
}
