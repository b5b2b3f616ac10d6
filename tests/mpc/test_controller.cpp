// Mpc: the run-time controller against independent references (batch least squares, the DARE
// of the delta-u augmented model), the thesis closed loop of §8.5.2, the inner-loop constraints
// of appendix B, soft constraints, preview, fallbacks, float and fixed/dynamic sizes.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/QR>

#include <tiltctl/control/lqr.hpp>
#include <tiltctl/mpc.hpp>

#include "mpc_test_support.hpp"

using mpc_test::Problem;
using tiltctl::Status;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

Eigen::VectorXd controller_test_random(Eigen::Index n, std::mt19937& rng, double scale) {
  std::normal_distribution<double> N(0.0, scale);
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) v(i) = N(rng);
  return v;
}

// Unconstrained optimum by batch least squares on a map dU -> Y built column by column from
// forward simulations:  min || Lq (Y0 + M dU - r) ||^2 + || Lr dU ||^2.
Eigen::VectorXd batch_least_squares(const Problem& p, const Eigen::VectorXd& x0,
                                    const Eigen::VectorXd& u_prev, const Eigen::VectorXd& rbar) {
  const Eigen::Index m = p.B.cols(), ny = p.C.rows(), nu = p.Nu * m, NY = p.Nx * ny;
  const Eigen::VectorXd Y0 = mpc_test::simulate(p, x0, u_prev, Eigen::VectorXd::Zero(nu)).Y;
  Eigen::MatrixXd M(NY, nu);
  for (Eigen::Index c = 0; c < nu; ++c)
    M.col(c) = mpc_test::simulate(p, x0, u_prev, Eigen::VectorXd::Unit(nu, c)).Y - Y0;
  const Eigen::MatrixXd Lq = Eigen::MatrixXd(p.Q.llt().matrixU());
  const Eigen::MatrixXd Lr = Eigen::MatrixXd(p.R.llt().matrixU());
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(NY + nu, nu);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(NY + nu);
  for (int i = 0; i < p.Nx; ++i) {
    S.middleRows(i * ny, ny) = Lq * M.middleRows(i * ny, ny);
    b.segment(i * ny, ny) = Lq * (rbar - Y0).segment(i * ny, ny);
  }
  for (int i = 0; i < p.Nu; ++i) S.block(NY + i * m, i * m, m, m) = Lr;
  return S.colPivHouseholderQr().solve(b);
}

// The thesis problem with a tilt rate limit of 0.05 rad per sample (2.5 rad/s; the thesis
// gives none, the acceptance asks that rate limits hold).
Problem controller_test_thesis_rate_limited() {
  Problem p = mpc_test::thesis_problem();
  p.du_min = Eigen::Vector2d::Constant(-0.05);
  p.du_max = Eigen::Vector2d::Constant(0.05);
  return p;
}

// One closed-loop run of the thesis problem on its own (nominal) model: θ1 reference +10°
// for 15 s, then -10° for 15 s; θ1d reference 0 (the slow mode of θ1 needs about 10 s to
// reach 1e-6 rad).
struct ThesisRun {
  std::vector<Eigen::Vector2d> u;
  std::vector<double> theta1, ref;
  int failures = 0, fallbacks = 0, max_iterations = 0;
  double mean_iterations = 0.0, max_violation = 0.0, max_rate_violation = 0.0, max_rate = 0.0;
  double u_lo = 1e9, u_hi = -1e9;
};

template <class Ctrl>
ThesisRun controller_test_thesis_run(Ctrl& mpc, const Problem& p, bool cold, int steps = 1500) {
  using S = typename std::decay_t<decltype(mpc.output().u)>::Scalar;
  ThesisRun run;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(8);
  Eigen::Vector2d u = Eigen::Vector2d::Zero();
  long iterations = 0;
  for (int k = 0; k < steps; ++k) {
    const double th_ref = (k < steps / 2 ? 10.0 : -10.0) * kDeg;
    const Eigen::Matrix<S, 2, 1> r(static_cast<S>(th_ref), S(0));
    if (cold) mpc.reset_working_set();
    const Eigen::Matrix<S, 8, 1> xs = x.cast<S>();
    const Eigen::Matrix<S, 2, 1> us = u.cast<S>();
    const Status st = mpc.step(xs, us, r);
    const auto& out = mpc.output();
    if (st != Status::Ok) ++run.failures;
    if (out.fallback) ++run.fallbacks;
    iterations += out.iterations;
    run.max_iterations = std::max(run.max_iterations, out.iterations);
    const Eigen::Vector2d du = out.u.template cast<double>() - u;
    u = out.u.template cast<double>();
    for (int i = 0; i < 2; ++i) {
      if (p.du_min.size() > 0)
        run.max_rate_violation =
            std::max({run.max_rate_violation, du(i) - p.du_max(i), p.du_min(i) - du(i)});
      run.max_rate = std::max(run.max_rate, std::abs(du(i)));
      run.max_violation = std::max({run.max_violation, u(i) - p.u_max(i), p.u_min(i) - u(i)});
      run.u_lo = std::min(run.u_lo, u(i));
      run.u_hi = std::max(run.u_hi, u(i));
    }
    run.u.push_back(u);
    x = p.A * x + p.B * u;
    run.theta1.push_back(x(2));
    run.ref.push_back(th_ref);
  }
  run.mean_iterations = static_cast<double>(iterations) / steps;
  return run;
}

// Largest |θ1 - ref| at the last sample before each reference change (the steady state).
double controller_test_steady_error(const ThesisRun& run) {
  const std::size_t half = run.theta1.size() / 2, last = run.theta1.size() - 1;
  return std::max(std::abs(run.theta1[half - 1] - run.ref[half - 1]),
                  std::abs(run.theta1[last] - run.ref[last]));
}

}  // namespace

TEST_CASE("Mpc: unconstrained moves equal batch least squares", "[mpc][controller]") {
  std::mt19937 rng(21);
  const Problem p = mpc_test::small_plant();
  tiltctl::mpc::Mpc<double> mpc;
  REQUIRE(mpc.setup(p).ok());
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd x0 = controller_test_random(3, rng, 1.0);
    const Eigen::VectorXd u_prev = controller_test_random(2, rng, 0.5);
    const Eigen::VectorXd rbar = controller_test_random(p.Nx * 2, rng, 1.0);
    const Eigen::VectorXd ref = batch_least_squares(p, x0, u_prev, rbar);
    REQUIRE(mpc.step(x0, u_prev, rbar) == Status::Ok);
    const Eigen::VectorXd dU = mpc.solver().x();
    const double scale = std::max(1.0, ref.cwiseAbs().maxCoeff());
    CHECK((dU - ref).cwiseAbs().maxCoeff() <= 1e-9 * scale);
    CHECK((mpc.output().u - (u_prev + ref.head(2))).cwiseAbs().maxCoeff() <= 1e-9 * scale);
    CHECK_FALSE(mpc.output().fallback);
  }
}

TEST_CASE("Mpc: Nu = Nx with the DARE solution as terminal weight gives LQR's first move",
          "[mpc][controller]") {
  Problem p = mpc_test::small_plant();
  const Eigen::Index n = 3, m = 2;
  // The delta-u augmented model built here from its definition: xi = [x; u(k-1)].
  Eigen::MatrixXd At = Eigen::MatrixXd::Zero(n + m, n + m), Bt(n + m, m), Ct(2, n + m);
  At << p.A, p.B, Eigen::MatrixXd::Zero(m, n), Eigen::MatrixXd::Identity(m, m);
  Bt << p.B, Eigen::MatrixXd::Identity(m, m);
  Ct << p.C, Eigen::MatrixXd::Zero(2, m);
  const Eigen::MatrixXd Qt = Ct.transpose() * p.Q * Ct;
  const auto lqr = tiltctl::design_lqr(At, Bt, Qt, p.R);
  REQUIRE(lqr.ok());
  // sum_{i=1}^{N-1} xi'Qt xi + sum_{i=0}^{N-1} du'R du + xi_N'P xi_N is the LQR cost-to-go
  // minus the constant xi_0'Qt xi_0, so both minimisers agree for every N.
  for (int N : {1, 6, 15}) {
    p.Nx = p.Nu = N;
    p.Q_terminal = lqr.value().P;
    tiltctl::mpc::Mpc<double> mpc;
    REQUIRE(mpc.setup(p).ok());
    std::mt19937 rng(static_cast<unsigned>(N));
    for (int trial = 0; trial < 4; ++trial) {
      const Eigen::VectorXd x0 = controller_test_random(n, rng, 1.0);
      const Eigen::VectorXd u_prev = controller_test_random(m, rng, 1.0);
      Eigen::VectorXd xi(n + m);
      xi << x0, u_prev;
      const Eigen::VectorXd du_lqr = -lqr.value().K * xi;
      REQUIRE(mpc.step(x0, u_prev, Eigen::Vector2d::Zero()) == Status::Ok);
      CHECK((mpc.output().du - du_lqr).cwiseAbs().maxCoeff() <=
            1e-8 * std::max(1.0, du_lqr.cwiseAbs().maxCoeff()));
    }
  }
}

TEST_CASE("Mpc: thesis §8.5.2 closed loop (Nx = 18, Nu = 6, 0 <= alpha <= 0.3491)",
          "[mpc][controller][thesis]") {
  const Problem p = controller_test_thesis_rate_limited();
  tiltctl::mpc::Mpc<double, 8, 2, 2, 12, 12> warm, cold;
  REQUIRE(warm.setup(p).ok());
  REQUIRE(cold.setup(p).ok());
  const ThesisRun w = controller_test_thesis_run(warm, p, false);
  const ThesisRun c = controller_test_thesis_run(cold, p, true);
  // Every QP solved, never at the iteration cap, no fallback.
  CHECK(w.failures == 0);
  CHECK(w.fallbacks == 0);
  CHECK(c.failures == 0);
  CHECK(w.max_iterations < warm.solver().settings().max_iterations);
  CHECK(c.max_iterations < cold.solver().settings().max_iterations);
  // The tilt and rate constraints hold and are used: the limits are reached in the transients.
  CHECK(w.max_violation <= 1e-9);
  CHECK(w.max_rate_violation <= 1e-9);
  CHECK(w.u_hi >= p.u_max(0) - 1e-9);
  CHECK(w.u_lo <= p.u_min(0) + 1e-9);
  CHECK(w.max_rate >= p.du_max(0) - 1e-9);
  // θ1 settles at each reference with zero steady-state error (the model is exact here).
  CHECK(controller_test_steady_error(w) < 1e-6);
  // Warm and cold starts reach the same optimum; warm needs fewer iterations.
  double diff = 0.0;
  for (std::size_t k = 0; k < w.u.size(); ++k)
    diff = std::max(diff, (w.u[k] - c.u[k]).cwiseAbs().maxCoeff());
  CHECK(diff <= 1e-9);
  CHECK(w.mean_iterations < c.mean_iterations);

  // Eigen::Dynamic sizes: the same inputs.
  tiltctl::mpc::Mpc<double> dyn;
  const auto sizes = dyn.setup(p);
  REQUIRE(sizes.ok());
  CHECK(sizes.value().nv == 12);
  CHECK(sizes.value().nc == 12);
  const ThesisRun d = controller_test_thesis_run(dyn, p, false);
  double ddiff = 0.0;
  for (std::size_t k = 0; k < w.u.size(); ++k)
    ddiff = std::max(ddiff, (w.u[k] - d.u[k]).cwiseAbs().maxCoeff());
  CHECK(ddiff <= 1e-12);
}

TEST_CASE("Mpc: float controller (designed in double) on the thesis problem",
          "[mpc][controller][float]") {
  const Problem p = controller_test_thesis_rate_limited();
  const auto c = tiltctl::mpc::condense(p);
  REQUIRE(c.ok());
  tiltctl::mpc::Mpc<float, 8, 2, 2, 12, 12> mf;
  REQUIRE(mf.setup(c.value().cast<float>()).ok());
  tiltctl::mpc::Mpc<double, 8, 2, 2, 12, 12> md;
  REQUIRE(md.setup(c.value()).ok());
  const ThesisRun f = controller_test_thesis_run(mf, p, false);
  const ThesisRun d = controller_test_thesis_run(md, p, false);
  CHECK(f.failures == 0);
  CHECK(f.max_violation <= 1e-5);  // the float QP's feasibility tolerance
  CHECK(f.max_rate_violation <= 1e-5);
  CHECK(controller_test_steady_error(f) < 1e-5);
  // Same closed loop as in double to well below a degree of tilt.
  double diff = 0.0;
  for (std::size_t k = 0; k < f.u.size(); ++k)
    diff = std::max(diff, (f.u[k] - d.u[k]).cwiseAbs().maxCoeff());
  CHECK(diff < 1e-4);

  // A float problem condensed directly (internally in double) works too.
  tiltctl::mpc::MpcProblem<float> pf;
  pf.A = p.A.cast<float>(), pf.B = p.B.cast<float>(), pf.C = p.C.cast<float>();
  pf.Q = p.Q.cast<float>(), pf.R = p.R.cast<float>(), pf.Nx = p.Nx, pf.Nu = p.Nu;
  pf.u_min = p.u_min.cast<float>(), pf.u_max = p.u_max.cast<float>();
  pf.du_min = p.du_min.cast<float>(), pf.du_max = p.du_max.cast<float>();
  tiltctl::mpc::Mpc<float> mfd;
  REQUIRE(mfd.setup(pf).ok());
  const ThesisRun fd = controller_test_thesis_run(mfd, p, false);
  CHECK(fd.failures == 0);
  CHECK(fd.max_violation <= 1e-5);
}

TEST_CASE("Mpc: appendix B, input bounds on u - K x with an inner loop (both ways)",
          "[mpc][controller][inner_loop]") {
  Eigen::MatrixXd Ap, Bp;
  mpc_test::double_integrator(Ap, Bp);
  const auto inner = tiltctl::design_lqr(Ap, Bp, Eigen::Matrix2d::Identity().eval(),
                                         Eigen::MatrixXd::Identity(1, 1));
  REQUIRE(inner.ok());
  const Eigen::MatrixXd K = inner.value().K;
  Problem p;
  p.A = Ap - Bp * K;  // inner loop closed in the prediction model, as eqs 8.10/8.14 do
  p.B = Bp;
  p.C = Eigen::MatrixXd(Eigen::RowVector2d(1.0, 0.0));
  p.Q = Eigen::MatrixXd::Identity(1, 1) * 10.0;
  p.R = Eigen::MatrixXd::Identity(1, 1) * 0.1;
  p.Nx = 20;
  p.Nu = 20;
  p.u_min = Eigen::VectorXd::Constant(1, -0.5);
  p.u_max = Eigen::VectorXd::Constant(1, 0.5);
  Problem naive = p;  // the same bounds put on the MPC's own input u only
  p.K_inner = K;

  // Closed loop on the plant: moving at 1 m/s, reference at the origin.
  auto run = [&](const Problem& pr, int& failures) {
    tiltctl::mpc::Mpc<double> mpc;
    REQUIRE(mpc.setup(pr).ok());
    Eigen::VectorXd x(2), u = Eigen::VectorXd::Zero(1);
    x << 0.0, 1.0;
    double violation = 0.0;
    for (int k = 0; k < 150; ++k) {
      if (mpc.step(x, u, Eigen::VectorXd::Zero(1)) != Status::Ok) ++failures;
      u = mpc.output().u;
      const Eigen::VectorXd u_t = u - K * x;  // what the actuator receives
      violation = std::max({violation, u_t(0) - 0.5, -0.5 - u_t(0)});
      x = Ap * x + Bp * u_t;
    }
    CHECK(std::abs(x(0)) < 1e-3);  // both settle; only one respects the actuator
    return violation;
  };
  int failures_b = 0, failures_naive = 0;
  const double v_b = run(p, failures_b);
  const double v_naive = run(naive, failures_naive);
  CHECK(failures_b == 0);
  CHECK(failures_naive == 0);
  CHECK(v_b <= 1e-9);
  CHECK(v_naive > 0.1);

  // The fallback respects the shifted box too: u - K x is clipped into [u_min, u_max].
  tiltctl::mpc::Mpc<double> mpc;
  REQUIRE(mpc.setup(p).ok());
  Eigen::VectorXd x(2);
  x << 0.3, -2.0;
  const Eigen::VectorXd u_prev = Eigen::VectorXd::Constant(1, 5.0);
  Eigen::VectorXd bad_r = Eigen::VectorXd::Constant(1, std::numeric_limits<double>::quiet_NaN());
  CHECK(mpc.step(x, u_prev, bad_r) == Status::InvalidArgument);
  CHECK(mpc.output().fallback);
  CHECK(std::abs((mpc.output().u - K * x)(0) - 0.5) < 1e-14);
}

TEST_CASE("Mpc: soft output constraints", "[mpc][controller][soft]") {
  Eigen::MatrixXd Ap, Bp;
  mpc_test::double_integrator(Ap, Bp);
  Problem p;
  p.A = Ap;
  p.B = Bp;
  p.C = Eigen::MatrixXd(Eigen::RowVector2d(1.0, 0.0));
  p.Q = Eigen::MatrixXd::Identity(1, 1);
  p.R = Eigen::MatrixXd::Identity(1, 1) * 0.01;
  p.Nx = 30;
  p.Nu = 10;
  p.u_min = Eigen::VectorXd::Constant(1, -1.0);
  p.u_max = Eigen::VectorXd::Constant(1, 1.0);
  Problem soft = p;
  soft.y_min = Eigen::VectorXd::Constant(1, -std::numeric_limits<double>::infinity());
  soft.y_max = Eigen::VectorXd::Constant(1, 0.8);
  soft.soft_weight = 1.0;
  soft.soft_linear_weight = 1e3;

  auto peak = [&](const Problem& pr, Eigen::VectorXd x, double& max_slack) {
    tiltctl::mpc::Mpc<double> mpc;
    REQUIRE(mpc.setup(pr).ok());
    Eigen::VectorXd u = Eigen::VectorXd::Zero(1);
    double y_peak = -1e9;
    max_slack = 0.0;
    for (int k = 0; k < 200; ++k) {
      REQUIRE(mpc.step(x, u, Eigen::VectorXd::Constant(1, 1.0)) == Status::Ok);
      u = mpc.output().u;
      max_slack = std::max(max_slack, mpc.output().max_slack);
      x = Ap * x + Bp * u;
      y_peak = std::max(y_peak, x(0));
    }
    return y_peak;
  };
  double slack = 0.0;
  const double y_hard = peak(p, Eigen::Vector2d::Zero(), slack);
  const double y_soft = peak(soft, Eigen::Vector2d::Zero(), slack);
  CHECK(y_hard > 0.95);         // without the output bound it tracks the reference
  CHECK(y_soft <= 0.8 + 1e-6);  // exact penalty: the bound holds when it can
  CHECK(y_soft > 0.79);
  CHECK(slack <= 1e-6);
  // Starting beyond the bound: the QP stays feasible and the slack reports the violation
  // (position after one step >= 1.2 - 0.005).
  peak(soft, Eigen::Vector2d(1.2, 0.0), slack);
  CHECK(slack >= 0.39);
}

TEST_CASE("Mpc: reference preview", "[mpc][controller]") {
  const Problem p = mpc_test::small_plant();
  tiltctl::mpc::Mpc<double> mpc;
  REQUIRE(mpc.setup(p).ok());
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(3), u0 = Eigen::VectorXd::Zero(2);
  const Eigen::Vector2d r(0.4, -0.2);
  REQUIRE(mpc.step(x0, u0, r) == Status::Ok);
  const Eigen::VectorXd u_const = mpc.output().u;
  REQUIRE(mpc.step(x0, u0, r.replicate(p.Nx, 1)) == Status::Ok);
  CHECK((mpc.output().u - u_const).cwiseAbs().maxCoeff() <= 1e-12);
  // At rest at the reference nothing moves; a step announced 6 samples ahead already does.
  REQUIRE(mpc.step(x0, u0, Eigen::Vector2d::Zero()) == Status::Ok);
  CHECK(mpc.output().du.cwiseAbs().maxCoeff() <= 1e-12);
  Eigen::VectorXd rbar = Eigen::VectorXd::Zero(p.Nx * 2);
  rbar.tail((p.Nx - 6) * 2) = r.replicate(p.Nx - 6, 1);
  REQUIRE(mpc.step(x0, u0, rbar) == Status::Ok);
  CHECK(mpc.output().du.cwiseAbs().maxCoeff() > 1e-3);
  // The predicted outputs are those of the move sequence on the model.
  Eigen::VectorXd Y(p.Nx * 2);
  REQUIRE(mpc.predicted_outputs(Y) == Status::Ok);
  const Eigen::VectorXd Y_sim = mpc_test::simulate(p, x0, u0, mpc.solver().x()).Y;
  CHECK((Y - Y_sim).cwiseAbs().maxCoeff() <= 1e-12);
  Eigen::VectorXd wrong(3);
  CHECK(mpc.predicted_outputs(wrong) == Status::InvalidArgument);
}

TEST_CASE("Mpc: every QP failure applies the reported fallback", "[mpc][controller][fallback]") {
  Problem p = mpc_test::thesis_problem();
  p.du_min = Eigen::Vector2d::Constant(-0.01);
  p.du_max = Eigen::Vector2d::Constant(0.01);
  tiltctl::mpc::Mpc<double, 8, 2, 2, 12, 12> mpc;
  REQUIRE(mpc.setup(p).ok());
  const Eigen::Matrix<double, 8, 1> x = Eigen::Matrix<double, 8, 1>::Zero();
  const Eigen::Vector2d r(10.0 * kDeg, 0.0);

  // Infeasible: u(k-1) = 0.5 cannot come back under 0.3491 with 6 moves of 0.01.
  const Eigen::Vector2d u_high(0.5, 0.1);
  CHECK(mpc.step(x, u_high, r) == Status::Infeasible);
  CHECK(mpc.output().qp_status == Status::Infeasible);
  CHECK(mpc.output().fallback);
  CHECK(mpc.output().u(0) == p.u_max(0));
  CHECK(mpc.output().u(1) == 0.1);
  CHECK(std::abs(mpc.output().du(0) - (p.u_max(0) - 0.5)) < 1e-15);
  // Recovers on the next feasible problem.
  CHECK(mpc.step(x, Eigen::Vector2d(0.1, 0.1), r) == Status::Ok);
  CHECK_FALSE(mpc.output().fallback);

  // NaN in the state, in the previous input, or in the reference.
  Eigen::Matrix<double, 8, 1> x_nan = x;
  x_nan(3) = std::numeric_limits<double>::quiet_NaN();
  CHECK(mpc.step(x_nan, Eigen::Vector2d(-0.2, 0.2), r) == Status::InvalidArgument);
  CHECK(mpc.output().fallback);
  CHECK(mpc.output().qp_status == Status::InvalidArgument);
  CHECK(mpc.output().u == Eigen::Vector2d(0.0, 0.2));
  CHECK(mpc.step(x, Eigen::Vector2d(std::numeric_limits<double>::infinity(), 0.2), r) ==
        Status::InvalidArgument);
  CHECK(mpc.output().u == Eigen::Vector2d(0.0, 0.2));  // non-finite entry -> box point near 0
  // Wrong sizes.
  CHECK(mpc.step(Eigen::VectorXd::Zero(7), Eigen::Vector2d(0.1, 0.1), r) ==
        Status::InvalidArgument);
  CHECK(mpc.output().fallback);
  CHECK(mpc.step(x, Eigen::Vector2d(0.1, 0.1), Eigen::VectorXd::Zero(5)) ==
        Status::InvalidArgument);

  // The iteration cap.
  Problem p2 = mpc_test::thesis_problem();
  tiltctl::mpc::Mpc<double, 8, 2, 2, 12, 12> capped;
  tiltctl::mpc::Mpc<double, 8, 2, 2, 12, 12>::Settings s;
  s.max_iterations = 1;
  REQUIRE(capped.setup(p2, s).ok());
  // (a 40° step from rest: the unconstrained minimiser leaves the box in several rows)
  CHECK(capped.step(x, Eigen::Vector2d(0.3, 0.0), Eigen::Vector2d(40.0 * kDeg, 0.0)) ==
        Status::MaxIterations);
  CHECK(capped.output().fallback);
  CHECK(capped.output().iterations == 1);
  CHECK(capped.output().u == Eigen::Vector2d(0.3, 0.0));

  // Not set up.
  tiltctl::mpc::Mpc<double> none;
  CHECK(none.step(x, Eigen::Vector2d(0.1, 0.1), r) == Status::InvalidArgument);
  CHECK(none.output().fallback);
}

TEST_CASE("Mpc: never a non-finite command, whatever finite data it is given",
          "[mpc][controller][fallback]") {
  // References and states up to the edge of the double range: the QP's linear term grows
  // until it overflows; every step either solves with a finite command or reports the QP's
  // status (InvalidArgument, NotConverged, ...) with the clipped fallback.
  const Problem p = mpc_test::thesis_problem();
  tiltctl::mpc::Mpc<double, 8, 2, 2, 12, 12> mpc;
  REQUIRE(mpc.setup(p).ok());
  int ok = 0, fallbacks = 0;
  for (const double mag : {1e10, 1e100, 1e200, 1e300, 1e308}) {
    for (const double sign : {1.0, -1.0}) {
      const Eigen::Vector2d r(sign * mag, -sign * mag);
      Eigen::Matrix<double, 8, 1> x = Eigen::Matrix<double, 8, 1>::Zero();
      x(1) = sign * mag;
      for (int k = 0; k < 2; ++k) {
        const Status st = k == 0 ? mpc.step(Eigen::Matrix<double, 8, 1>::Zero().eval(),
                                            Eigen::Vector2d(0.1, 0.0), r)
                                 : mpc.step(x, Eigen::Vector2d(0.1, 0.0), Eigen::Vector2d::Zero());
        INFO("magnitude " << mag << " sign " << sign << " case " << k);
        CHECK(mpc.output().u.allFinite());
        CHECK(mpc.output().du.allFinite());
        CHECK((st == Status::Ok) == !mpc.output().fallback);
        CHECK(mpc.output().status == st);
        (st == Status::Ok ? ok : fallbacks) += 1;
      }
    }
  }
  CHECK(ok > 0);
  CHECK(fallbacks > 0);
}

TEST_CASE("Mpc: setup refuses fixed sizes that do not match the problem", "[mpc][controller]") {
  const Problem p = mpc_test::thesis_problem();
  tiltctl::mpc::Mpc<double, 8, 2, 2, 12, 10> wrong_rows;
  const auto s = wrong_rows.setup(p);
  CHECK(s.status() == Status::InvalidArgument);
  CHECK(std::string(s.message()).find("Nc (QP rows) = 10") != std::string::npos);
  CHECK_FALSE(wrong_rows.ready());
  tiltctl::mpc::Mpc<double, 6, 2, 2, 12, 12> wrong_states;
  CHECK(std::string(wrong_states.setup(p).message()).find("has 8") != std::string::npos);
  Problem bad = p;
  bad.Nu = 30;
  tiltctl::mpc::Mpc<double> dyn;
  const auto r = dyn.setup(bad);
  CHECK(r.status() == Status::InvalidArgument);
  CHECK(std::string(r.message()).find("Nu = 30 exceeds Nx = 18") != std::string::npos);
}

TEST_CASE("Mpc: setup refuses an inconsistent hand-edited CondensedMpc", "[mpc][controller]") {
  auto c = tiltctl::mpc::condense(mpc_test::thesis_problem());
  REQUIRE(c.ok());
  auto edited = c.value();
  edited.E = Eigen::MatrixXd::Zero(12, 9);
  tiltctl::mpc::Mpc<double, 8, 2, 2, 12, 12> fixed;
  const auto s = fixed.setup(edited);
  CHECK(s.status() == Status::InvalidArgument);
  CHECK(std::string(s.message()).find("CondensedMpc::E is 12x9 but must be 12x10") !=
        std::string::npos);
  tiltctl::mpc::Mpc<double> dyn;
  CHECK_FALSE(dyn.setup(tiltctl::mpc::CondensedMpc<double>{}).ok());
  CHECK(dyn.setup(c.value()).ok());
}
