// Bench linear models, built from a parameter set, against the matrices of the independent
// reproduction (tests/data/thesis_gains.json: scipy, cross-checked with Octave).

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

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
// Largest |a − b| / |b| over the entries, requiring a == b exactly where b is zero.
double max_rel_diff(const MatrixXd& a, const MatrixXd& b) {
  REQUIRE(a.rows() == b.rows());
  REQUIRE(a.cols() == b.cols());
  double r = 0.0;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      if (b(i, j) == 0.0) {
        if (a(i, j) != 0.0) return std::numeric_limits<double>::infinity();
      } else {
        r = std::max(r, std::abs(a(i, j) - b(i, j)) / std::abs(b(i, j)));
      }
    }
  }
  return r;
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
  // The servo rows come from ServoModel (ωn, ζ), whose ωn² for the printed 28.695 is the
  // nearest square of a double, one ulp off: relative 1e-14 instead of bit equality.
  CHECK(max_rel_diff(m.A, c["A"].matrix()) <= 1e-14);
  CHECK(max_rel_diff(m.B, c["B"].matrix()) <= 1e-14);
  CHECK(max_diff(m.C, c["C"].matrix()) == 0.0);
}

TEST_CASE("the servo terms of eqs 8.14 and 8.16 are the printed 8.13 polynomials to 1e-14",
          "[bench][servo]") {
  // Eq 8.13 as printed: s² + 8.145 s + 28.695 and s² + 8.033 s + 28.228, written out here the
  // way the bench wrote them before the shared servo model.
  const double wn2[2] = {28.695, 28.228}, two_zeta_wn[2] = {8.145, 8.033};
  const auto p = tb::identified_parameters<double>();
  const auto d = tb::decoupled_model(p);
  MatrixXd A16 = MatrixXd::Zero(10, 10), B16 = MatrixXd::Zero(10, 4);
  A16.topLeftCorner(4, 4) = d.A;
  A16(4, 5) = 1.0;
  A16(5, 5) = -p.mu2;
  A16(3, 6) = p.e_tilt[0];
  A16(3, 7) = -p.e_tilt[1];
  B16(1, tb::kF1) = p.L[0];
  B16(1, tb::kF2) = -p.L[1];
  B16(5, tb::kF1) = B16(5, tb::kF2) = p.b2;
  MatrixXd A14 = MatrixXd::Zero(8, 8), B14 = MatrixXd::Zero(8, 4);
  A14.topLeftCorner(4, 4) = d.A;
  B14.topLeftCorner(4, 2) = d.B.leftCols(2);
  for (int i = 0; i < 2; ++i) {
    A16(6 + i, 8 + i) = 1.0;
    A16(8 + i, 6 + i) = -wn2[i];
    A16(8 + i, 8 + i) = -two_zeta_wn[i];
    B16(8 + i, 2 + i) = wn2[i];
    const int a = 4 + 2 * i;
    A14(3, a) = d.B(3, 2 + i);
    A14(a, a + 1) = 1.0;
    A14(a + 1, a) = -wn2[i];
    A14(a + 1, a + 1) = -two_zeta_wn[i];
    B14(a + 1, 2 + i) = wn2[i];
  }
  const auto m16 = tb::observer_model(p);
  CHECK(max_rel_diff(m16.A, A16) <= 1e-14);
  CHECK(max_rel_diff(m16.B, B16) <= 1e-14);
  // Eq 8.14: the ZOH of the hand-written model with the inner loop closed (eqs 8.9–8.10).
  const MatrixXd K_bar = tiltctl_test::thesis_case("mpc_models_sec8_1")["inner_loop_K"].matrix();
  const auto z = tiltctl::c2d_zoh(A14, B14, 0.02);
  REQUIRE(z.ok());
  MatrixXd Ad = z.value().A;
  Ad.leftCols(2) -= z.value().B.leftCols(2) * K_bar;
  const MatrixXd Bd = z.value().B.rightCols(2);
  const auto m14 = tb::lateral_model_with_tilt_dynamics(p, K_bar, 0.02);
  REQUIRE(m14.ok());
  const double rA = (m14.value().model.A - Ad).cwiseAbs().maxCoeff() / Ad.cwiseAbs().maxCoeff();
  const double rB = (m14.value().model.B - Bd).cwiseAbs().maxCoeff() / Bd.cwiseAbs().maxCoeff();
  INFO("eq 8.14: A " << rA << ", B " << rB << " relative to the largest entry");
  CHECK(rA <= 1e-14);
  CHECK(rB <= 1e-14);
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
