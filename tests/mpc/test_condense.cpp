// condense(): the prediction, cost and constraint matrices against an independent forward
// simulation of the model (plain recursion, no condensed algebra).

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <tiltctl/mpc/condense.hpp>

#include "mpc_test_support.hpp"

using mpc_test::Problem;

namespace {

Eigen::VectorXd condense_test_random(Eigen::Index n, std::mt19937& rng, double scale = 1.0) {
  std::normal_distribution<double> N(0.0, scale);
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) v(i) = N(rng);
  return v;
}

// The inner-loop case of appendix B: a double integrator with an LQR inner loop closed in A.
Problem condense_test_inner_loop_problem() {
  Problem p;
  Eigen::MatrixXd Ap, Bp;
  mpc_test::double_integrator(Ap, Bp);
  Eigen::MatrixXd K(1, 2);
  K << 0.8, 1.1;
  p.A = Ap - Bp * K;
  p.B = Bp;
  p.C = Eigen::MatrixXd::Identity(2, 2);
  p.Q = Eigen::Vector2d(1.0, 0.1).asDiagonal();
  p.R = Eigen::MatrixXd::Identity(1, 1) * 0.1;
  p.Nx = 15;
  p.Nu = 4;
  p.u_min = Eigen::VectorXd::Constant(1, -1.0);
  p.u_max = Eigen::VectorXd::Constant(1, 1.0);
  p.K_inner = K;
  return p;
}

}  // namespace

TEST_CASE("condense: Phi and G reproduce the simulated outputs (eqs A.20, A.21)",
          "[mpc][condense]") {
  std::mt19937 rng(7);
  for (const Problem& p : {mpc_test::thesis_problem(), mpc_test::small_plant()}) {
    const auto c = tiltctl::mpc::condense(p);
    REQUIRE(c.ok());
    const auto& cm = c.value();
    const Eigen::Index n = p.A.rows(), m = p.B.cols(), ny = p.C.rows();
    CHECK(cm.Phi.rows() == p.Nx * ny);
    CHECK(cm.Phi.cols() == n + m);
    CHECK(cm.G.rows() == p.Nx * ny);
    CHECK(cm.G.cols() == p.Nu * m);
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::VectorXd x0 = condense_test_random(n, rng, 0.2);
      const Eigen::VectorXd u_prev = condense_test_random(m, rng, 0.1);
      const Eigen::VectorXd dU = condense_test_random(p.Nu * m, rng, 0.05);
      Eigen::VectorXd xi(n + m);
      xi << x0, u_prev;
      const Eigen::VectorXd Y = cm.Phi * xi + cm.G * dU;
      const Eigen::VectorXd Y_sim = mpc_test::simulate(p, x0, u_prev, dU).Y;
      CHECK((Y - Y_sim).cwiseAbs().maxCoeff() <= 1e-12 * (1.0 + Y_sim.cwiseAbs().maxCoeff()));
    }
  }
}

TEST_CASE("condense: the QP objective plus its constant is the MPC cost (eqs 8.28-8.31)",
          "[mpc][condense]") {
  std::mt19937 rng(11);
  Problem p = mpc_test::small_plant();
  for (int with_terminal = 0; with_terminal < 2; ++with_terminal) {
    if (with_terminal) p.Q_terminal = Eigen::MatrixXd::Identity(5, 5) * 0.7;
    const auto c = tiltctl::mpc::condense(p);
    REQUIRE(c.ok());
    const auto& cm = c.value();
    const Eigen::Index n = 3, m = 2;
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::VectorXd x0 = condense_test_random(n, rng),
                            u_prev = condense_test_random(m, rng);
      const Eigen::VectorXd dU = condense_test_random(p.Nu * m, rng, 0.3);
      const Eigen::VectorXd rbar = condense_test_random(p.Nx * 2, rng);
      Eigen::VectorXd xi(n + m);
      xi << x0, u_prev;
      const Eigen::VectorXd f = cm.f0 + cm.F_xi * xi + cm.F_r * rbar;
      // cte of eq 8.31 (printed with a spurious factor 2 in eq 8.30), plus the terminal term
      // of the free response.
      const Eigen::VectorXd e0 = cm.Phi * xi - rbar;
      double cte = 0.0;
      for (int i = 0; i < (with_terminal ? p.Nx - 1 : p.Nx); ++i)
        cte += e0.segment(2 * i, 2).dot(p.Q * e0.segment(2 * i, 2));
      if (with_terminal) {
        const Eigen::VectorXd xi_free =
            mpc_test::simulate(p, x0, u_prev, Eigen::VectorXd::Zero(p.Nu * m)).x.back();
        Eigen::VectorXd xiN(5);
        xiN << xi_free, u_prev;
        cte += xiN.dot(p.Q_terminal * xiN);
      }
      const double qp_obj = 0.5 * dU.dot(cm.H * dU) + f.dot(dU);
      const double J = mpc_test::cost(p, x0, u_prev, dU, rbar);
      CHECK(std::abs(qp_obj + cte - J) <= 1e-10 * (1.0 + std::abs(J)));
    }
  }
}

TEST_CASE("condense: a held reference is the stacked one repeated", "[mpc][condense]") {
  const auto c = tiltctl::mpc::condense(mpc_test::thesis_problem());
  REQUIRE(c.ok());
  const Eigen::Vector2d r(0.17, 0.0);
  const Eigen::VectorXd rbar = r.replicate(18, 1);
  const Eigen::VectorXd a = c.value().F_r1 * r, b = c.value().F_r * rbar;
  CHECK((a - b).cwiseAbs().maxCoeff() <= 1e-12 * b.cwiseAbs().maxCoeff());
}

TEST_CASE("condense: input rows u_prev + T dU without an inner loop (eq A.13)", "[mpc][condense]") {
  const Problem p = mpc_test::thesis_problem();
  const auto c = tiltctl::mpc::condense(p);
  REQUIRE(c.ok());
  const auto& cm = c.value();
  // The thesis size: 12 variables, 12 rows (u over the control horizon only).
  CHECK(cm.nv == 12);
  CHECK(cm.nc == 12);
  CHECK_FALSE(cm.inner_loop);
  std::mt19937 rng(3);
  const Eigen::VectorXd x0 = condense_test_random(8, rng), u_prev = condense_test_random(2, rng);
  const Eigen::VectorXd dU = condense_test_random(12, rng);
  Eigen::VectorXd xi(10);
  xi << x0, u_prev;
  const Eigen::VectorXd rows = cm.A_qp * dU + cm.E * xi;
  const auto t = mpc_test::simulate(p, x0, u_prev, dU);
  for (int j = 0; j < p.Nu; ++j)
    CHECK((rows.segment(2 * j, 2) - t.u[static_cast<std::size_t>(j)]).norm() < 1e-13);
  CHECK((cm.lbA0 - p.u_min.replicate(6, 1)).norm() == 0.0);
  CHECK((cm.ubA0 - p.u_max.replicate(6, 1)).norm() == 0.0);
}

TEST_CASE(
    "condense: with an inner loop the rows bound u - K x over the whole horizon "
    "(appendix B, A.9-A.16 corrected)",
    "[mpc][condense]") {
  const Problem p = condense_test_inner_loop_problem();
  const auto c = tiltctl::mpc::condense(p);
  REQUIRE(c.ok());
  const auto& cm = c.value();
  CHECK(cm.inner_loop);
  CHECK(cm.nc == p.Nx);  // one row per predicted applied input u_t(k+j), j = 0..Nx-1
  std::mt19937 rng(5);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd x0 = condense_test_random(2, rng), u_prev = condense_test_random(1, rng);
    const Eigen::VectorXd dU = condense_test_random(p.Nu, rng);
    Eigen::VectorXd xi(3);
    xi << x0, u_prev;
    const Eigen::VectorXd rows = cm.A_qp * dU + cm.E * xi;
    const auto t = mpc_test::simulate(p, x0, u_prev, dU);
    double err = 0.0;
    for (int j = 0; j < p.Nx; ++j)
      err = std::max(err, std::abs(rows(j) - t.u_t[static_cast<std::size_t>(j)](0)));
    CHECK(err < 1e-13);
    // ... and they differ from the rows that ignore the inner loop: after the last move u
    // stays constant while u_t keeps following -K x.
    double spread = 0.0;
    for (int j = p.Nu; j < p.Nx; ++j)
      spread = std::max(spread, std::abs(t.u_t[static_cast<std::size_t>(j)](0) -
                                         t.u[static_cast<std::size_t>(j)](0)));
    CHECK(spread > 1e-3);
  }
}

TEST_CASE("condense: soft output rows and the slack variables", "[mpc][condense]") {
  Problem p = mpc_test::small_plant();
  p.y_min = Eigen::Vector2d(-0.5, -1.0);
  p.y_max = Eigen::Vector2d(0.5, std::numeric_limits<double>::infinity());
  p.soft_weight = 10.0;
  p.soft_linear_weight = 100.0;
  const auto c = tiltctl::mpc::condense(p);
  REQUIRE(c.ok());
  const auto& cm = c.value();
  CHECK(cm.q == 2);
  CHECK(cm.nv == p.Nu * 2 + 2);
  CHECK(cm.nc == 2 * p.Nx * 2);
  CHECK(cm.lb.tail(2).isZero());
  CHECK(cm.f0.tail(2).isApproxToConstant(100.0));
  CHECK(cm.H.bottomRightCorner(2, 2).isApprox(Eigen::Matrix2d::Identity() * 20.0));
  std::mt19937 rng(9);
  const Eigen::VectorXd x0 = condense_test_random(3, rng), u_prev = condense_test_random(2, rng);
  Eigen::VectorXd z = condense_test_random(cm.nv, rng);
  Eigen::VectorXd xi(5);
  xi << x0, u_prev;
  const Eigen::VectorXd rows = cm.A_qp * z + cm.E * xi;
  const auto t = mpc_test::simulate(p, x0, u_prev, z.head(p.Nu * 2));
  for (int i = 1; i <= p.Nx; ++i) {
    const Eigen::VectorXd y = p.C * t.x[static_cast<std::size_t>(i)];
    const Eigen::Index r0 = 4 * (i - 1);
    CHECK((rows.segment(r0, 2) - (y - z.tail(2))).norm() < 1e-12);      // y - s <= y_max
    CHECK((rows.segment(r0 + 2, 2) - (y + z.tail(2))).norm() < 1e-12);  // y + s >= y_min
  }
}

TEST_CASE("condense: float problems are condensed in double and rounded once", "[mpc][condense]") {
  const Problem pd = mpc_test::thesis_problem();
  tiltctl::mpc::MpcProblem<float> pf;
  pf.A = pd.A.cast<float>(), pf.B = pd.B.cast<float>(), pf.C = pd.C.cast<float>();
  pf.Q = pd.Q.cast<float>(), pf.R = pd.R.cast<float>(), pf.Nx = pd.Nx, pf.Nu = pd.Nu;
  pf.u_min = pd.u_min.cast<float>(), pf.u_max = pd.u_max.cast<float>();
  const auto cf = tiltctl::mpc::condense(pf);
  REQUIRE(cf.ok());
  // Reference: the double condensation of the float-rounded model, rounded to float.
  Problem pr = pd;
  pr.A = pf.A.cast<double>(), pr.B = pf.B.cast<double>(), pr.C = pf.C.cast<double>();
  pr.Q = pf.Q.cast<double>(), pr.R = pf.R.cast<double>();
  const auto cd = tiltctl::mpc::condense(pr);
  REQUIRE(cd.ok());
  const Eigen::MatrixXf H_ref = cd.value().H.cast<float>();
  CHECK((cf.value().H - H_ref).cwiseAbs().maxCoeff() == 0.0f);
}
