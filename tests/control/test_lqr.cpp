// design_lqr: the thesis attitude gain (eq 7.15) and the properties of any LQR design.

#include <catch2/catch.hpp>

#include <tiltctl/control/lqr.hpp>
#include <tiltctl/core/c2d.hpp>

#include "tiltctl_test/json.hpp"
#include "tiltctl_test/random.hpp"

using Eigen::MatrixXd;

namespace {
// Each computed pole matched to the nearest reference pole.
double worst_pole_mismatch(const Eigen::VectorXcd& got, const Eigen::VectorXcd& want) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < got.size(); ++i) {
    double best = 1e300;
    for (Eigen::Index j = 0; j < want.size(); ++j)
      best = std::min(best, std::abs(got(i) - want(j)));
    worst = std::max(worst, best);
  }
  return worst;
}
}  // namespace

TEST_CASE("design_lqr reproduces the thesis attitude gain (eq 7.15)", "[control][lqr][thesis]") {
  const auto c = tiltctl_test::thesis_case("att_lqr_eq7_15");
  const auto d = tiltctl::c2d_zoh(c["A"].matrix(), c["B"].matrix(), c["Ts"].number);
  REQUIRE(d.ok());
  CHECK((d.value().A - c["Ad"].matrix()).cwiseAbs().maxCoeff() < 1e-14);
  CHECK((d.value().B - c["Bd"].matrix()).cwiseAbs().maxCoeff() < 1e-14);
  const auto g = tiltctl::design_lqr(d.value().A, d.value().B, c["Q"].matrix(), c["R"].matrix());
  REQUIRE(g.ok());
  const MatrixXd K = g.value().K;
  CHECK((K - c["K_expected_thesis"].matrix()).cwiseAbs().maxCoeff() < 1e-4);
  CHECK((K - c["K_reproduced"].matrix()).cwiseAbs().maxCoeff() < 1e-9);
  const MatrixXd P = c["P"].matrix();
  CHECK((g.value().P - P).norm() <= 1e-9 * P.norm());
  CHECK(worst_pole_mismatch(g.value().closed_loop_poles, c["eig_closed_loop"].complex_vector()) <
        1e-9);
  // The printed poles of §7.2.2: 0.938 and 0.688.
  CHECK(worst_pole_mismatch(g.value().closed_loop_poles, Eigen::Vector2cd(0.938, 0.688)) < 5e-4);
}

TEST_CASE("design_lqr: K is optimal against perturbations", "[control][lqr]") {
  // The infinite-horizon cost x0'P x0 of u = -Kx is minimal: any perturbed gain costs more.
  tiltctl_test::Random rnd(11);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Index n = rnd.integer(2, 6), m = rnd.integer(1, 3);
    const MatrixXd A = rnd.with_spectral_radius(n, rnd.uniform(0.5, 1.2));
    const MatrixXd B = rnd.gaussian(n, m);
    const MatrixXd Q = rnd.spd(n, 0.1, 2.0), R = rnd.spd(m, 0.1, 2.0);
    const auto g = tiltctl::design_lqr(A, B, Q, R);
    REQUIRE(g.ok());
    auto cost = [&](const MatrixXd& K) {
      // x0 = ones; sum of stage costs simulated long enough to converge.
      Eigen::VectorXd x = Eigen::VectorXd::Ones(n);
      double J = 0.0;
      for (int k = 0; k < 4000; ++k) {
        const Eigen::VectorXd u = -K * x;
        J += x.dot(Q * x) + u.dot(R * u);
        x = A * x + B * u;
      }
      return J;
    };
    const double J = cost(g.value().K);
    CHECK(
        J ==
        Approx(Eigen::VectorXd::Ones(n).dot(g.value().P * Eigen::VectorXd::Ones(n))).epsilon(1e-8));
    const MatrixXd dK = 1e-3 * rnd.gaussian(m, n);
    CHECK(cost(g.value().K + dK) > J);
    CHECK(cost(g.value().K - dK) > J);
    for (Eigen::Index i = 0; i < n; ++i) CHECK(std::abs(g.value().closed_loop_poles(i)) < 1.0);
  }
}

TEST_CASE("design_lqr passes the DARE's refusals on, under its own name", "[control][lqr]") {
  MatrixXd A(2, 2), B(2, 1);
  A << 1.1, 0.0, 0.0, 0.5;
  B << 0.0, 1.0;
  const auto g = tiltctl::design_lqr(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
  CHECK(g.status() == tiltctl::Status::NotStabilizable);
  CHECK(std::string(g.message()).rfind("design_lqr: ", 0) == 0);
}

TEST_CASE("design_lqr: float instantiation", "[control][lqr]") {
  const auto c = tiltctl_test::thesis_case("att_lqr_eq7_15");
  const Eigen::Matrix2f Ad = c["Ad"].matrix().cast<float>();
  const Eigen::Matrix<float, 2, 2> Bd = c["Bd"].matrix().cast<float>();
  const auto g = tiltctl::design_lqr(Ad, Bd, Eigen::Matrix2f(c["Q"].matrix().cast<float>()),
                                     Eigen::Matrix2f(c["R"].matrix().cast<float>()));
  REQUIRE(g.ok());
  CHECK((g.value().K.cast<double>() - c["K_reproduced"].matrix()).cwiseAbs().maxCoeff() < 1e-5);
}
