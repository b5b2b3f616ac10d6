// Applied-input increment bounds with an inner loop (thesis appendix B, eqs A.17–A.27
// corrected): the condensed rows against a forward simulation of the applied input, a closed
// loop where the bound is needed and then holds, the fallback, float, and validation.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <tiltctl/control/lqr.hpp>
#include <tiltctl/mpc.hpp>

#include "mpc_test_support.hpp"

using mpc_test::Problem;
using tiltctl::Status;

namespace {

Eigen::VectorXd applied_inc_random(Eigen::Index n, std::mt19937& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) v(i) = N(rng);
  return v;
}

// Double integrator (Ts = 0.1 s) with an inner LQR closed in the model, as in the appendix-B
// test of test_controller.cpp; the actuator box is |u_t| <= 0.5.
struct AppliedIncPlant {
  Eigen::MatrixXd Ap, Bp, K;
  Problem p;
};

AppliedIncPlant applied_inc_plant() {
  AppliedIncPlant s;
  mpc_test::double_integrator(s.Ap, s.Bp);
  const auto inner = tiltctl::design_lqr(s.Ap, s.Bp, Eigen::Matrix2d::Identity().eval(),
                                         Eigen::MatrixXd::Identity(1, 1));
  REQUIRE(inner.ok());
  s.K = inner.value().K;
  s.p.A = s.Ap - s.Bp * s.K;
  s.p.B = s.Bp;
  s.p.C = Eigen::MatrixXd(Eigen::RowVector2d(1.0, 0.0));
  s.p.Q = Eigen::MatrixXd::Identity(1, 1) * 10.0;
  s.p.R = Eigen::MatrixXd::Identity(1, 1) * 0.1;
  s.p.Nx = 20;
  s.p.Nu = 20;
  s.p.u_min = Eigen::VectorXd::Constant(1, -0.5);
  s.p.u_max = Eigen::VectorXd::Constant(1, 0.5);
  s.p.K_inner = s.K;
  return s;
}

constexpr double kAppliedIncBound = 0.05;  // |u_t(k) - u_t(k-1)| per sample

struct AppliedIncRun {
  double max_increment = 0.0;  // max |u_t(k) - u_t(k-1)| over the run (u_t(-1) = 0)
  double max_box_violation = 0.0;
  double final_position = 0.0;
  int failures = 0;
};

// Closed loop on the plant from x = [0; 1] (moving at 1 m/s, actuator at rest: u_t(-1) = 0),
// reference at the origin. given_ut: pass u_t(k-1) to step(); otherwise the controller takes
// x(k-1) from its previous call, so the first increment is not bounded and is not measured.
template <class S>
AppliedIncRun applied_inc_closed_loop(tiltctl::mpc::Mpc<S>& mpc, const AppliedIncPlant& s,
                                      bool given_ut) {
  AppliedIncRun run;
  Eigen::VectorXd x(2), u = Eigen::VectorXd::Zero(1), ut_prev = Eigen::VectorXd::Zero(1);
  x << 0.0, 1.0;
  for (int k = 0; k < 150; ++k) {
    const tiltctl::VectorX<S> xs = x.cast<S>(), us = u.cast<S>(), uts = ut_prev.cast<S>();
    const tiltctl::VectorX<S> r = tiltctl::VectorX<S>::Zero(1);
    const Status st = given_ut ? mpc.step(xs, us, r, uts) : mpc.step(xs, us, r);
    if (st != Status::Ok) ++run.failures;
    u = mpc.output().u.template cast<double>();
    const Eigen::VectorXd u_t = u - s.K * x;  // what the actuator receives
    if (given_ut || k > 0)
      run.max_increment = std::max(run.max_increment, (u_t - ut_prev).cwiseAbs().maxCoeff());
    run.max_box_violation = std::max({run.max_box_violation, u_t(0) - 0.5, -0.5 - u_t(0)});
    ut_prev = u_t;
    x = s.Ap * x + s.Bp * u_t;
  }
  run.final_position = x(0);
  return run;
}

}  // namespace

TEST_CASE("Applied-increment rows equal the forward-simulated u_t(k+j) - u_t(k+j-1)",
          "[mpc][condense][inner_loop]") {
  // 3 states, 2 inputs, Nu < Nx (u held after Nu while u_t keeps moving), with the actuator
  // box and soft outputs present so that the row offsets are exercised.
  Problem p = mpc_test::small_plant();
  Eigen::MatrixXd K(2, 3);
  K << 0.4, 0.2, -0.1, 0.1, 0.3, 0.5;
  p.A = p.A - p.B * K;
  p.K_inner = K;
  p.u_min = Eigen::Vector2d(-1.0, -2.0);
  p.u_max = Eigen::Vector2d(1.0, 2.0);
  p.dut_min = Eigen::Vector2d(-0.1, -std::numeric_limits<double>::infinity());
  p.dut_max = Eigen::Vector2d(0.2, 0.3);
  p.y_min = Eigen::Vector2d(-1.0, -1.0);
  p.y_max = Eigen::Vector2d(1.0, 1.0);
  const auto cr = tiltctl::mpc::condense(p);
  REQUIRE(cr.ok());
  const auto& c = cr.value();
  const Eigen::Index m = 2, n = 3, nu = p.Nu * m;
  CHECK(c.nc_u == p.Nx * m);
  CHECK(c.nc_dut == p.Nx * m);
  CHECK(c.nc == c.nc_u + c.nc_dut + 2 * p.Nx * 2);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd x0 = applied_inc_random(n, rng), u_prev = applied_inc_random(m, rng);
    const Eigen::VectorXd ut_prev = applied_inc_random(m, rng);
    const Eigen::VectorXd dU = applied_inc_random(nu, rng);
    Eigen::VectorXd z = Eigen::VectorXd::Zero(c.nv), xi(n + m);
    z.head(nu) = dU;
    xi << x0, u_prev;
    const mpc_test::Trajectory t = mpc_test::simulate(p, x0, u_prev, dU);
    // Rows: A_qp z + E xi, with u_t(k-1) subtracted in block 0 (Mpc::step adds it to the
    // bounds instead).
    const Eigen::VectorXd rows =
        c.A_qp.middleRows(c.nc_u, c.nc_dut) * z + c.E.middleRows(c.nc_u, c.nc_dut) * xi;
    double err = 0.0;
    for (int j = 0; j < p.Nx; ++j) {
      const Eigen::VectorXd before = j == 0 ? ut_prev : t.u_t[static_cast<std::size_t>(j - 1)];
      Eigen::VectorXd row = rows.segment(j * m, m);
      if (j == 0) row -= ut_prev;
      err = std::max(err, (row - (t.u_t[static_cast<std::size_t>(j)] - before)).cwiseAbs()
                              .maxCoeff());
    }
    CHECK(err <= 1e-12);
    // After the control horizon the applied input still moves (otherwise the rows beyond Nu
    // would be redundant).
    CHECK((t.u_t.back() - t.u_t[t.u_t.size() - 2]).norm() > 1e-6);
    // The bounds of the block: dut_min/dut_max everywhere.
    for (int j = 0; j < p.Nx; ++j) {
      CHECK((c.lbA0.segment(c.nc_u + j * m, m) == p.dut_min));
      CHECK((c.ubA0.segment(c.nc_u + j * m, m) == p.dut_max));
    }
  }
}

TEST_CASE("Mpc: applied-increment bounds hold in closed loop with an inner loop",
          "[mpc][controller][inner_loop]") {
  const AppliedIncPlant s = applied_inc_plant();
  Problem bounded = s.p;
  bounded.dut_min = Eigen::VectorXd::Constant(1, -kAppliedIncBound);
  bounded.dut_max = Eigen::VectorXd::Constant(1, kAppliedIncBound);
  tiltctl::mpc::Mpc<double> plain_mpc, given_mpc, stored_mpc;
  REQUIRE(plain_mpc.setup(s.p).ok());
  const auto sizes = given_mpc.setup(bounded);
  REQUIRE(sizes.ok());
  CHECK(sizes.value().nc == 2 * 20);  // actuator box + applied increments, Nx·m each
  REQUIRE(stored_mpc.setup(bounded).ok());
  const AppliedIncRun plain = applied_inc_closed_loop(plain_mpc, s, true);
  const AppliedIncRun given = applied_inc_closed_loop(given_mpc, s, true);
  const AppliedIncRun stored = applied_inc_closed_loop(stored_mpc, s, false);
  // Without the rows the applied input jumps by far more than the bound; with them every
  // increment is within it. All three runs are feasible, respect the actuator box and settle.
  CHECK(plain.max_increment > 4.0 * kAppliedIncBound);
  CHECK(given.max_increment <= kAppliedIncBound + 1e-9);
  CHECK(stored.max_increment <= kAppliedIncBound + 1e-9);
  CHECK(given.max_increment >= kAppliedIncBound - 1e-9);  // the bound is active
  for (const AppliedIncRun* r : {&plain, &given, &stored}) {
    CHECK(r->failures == 0);
    CHECK(r->max_box_violation <= 1e-9);
    CHECK(std::abs(r->final_position) < 1e-3);
  }
}

TEST_CASE("Mpc: float controller with applied-increment bounds", "[mpc][controller][float]") {
  const AppliedIncPlant s = applied_inc_plant();
  Problem bounded = s.p;
  bounded.dut_min = Eigen::VectorXd::Constant(1, -kAppliedIncBound);
  bounded.dut_max = Eigen::VectorXd::Constant(1, kAppliedIncBound);
  const auto c = tiltctl::mpc::condense(bounded);
  REQUIRE(c.ok());
  tiltctl::mpc::Mpc<float> mpc;
  REQUIRE(mpc.setup(c.value().cast<float>()).ok());
  const AppliedIncRun f = applied_inc_closed_loop(mpc, s, true);
  CHECK(f.failures == 0);
  CHECK(f.max_increment <= kAppliedIncBound + 1e-5);  // the float QP's feasibility tolerance
  CHECK(f.max_box_violation <= 1e-5);
  CHECK(std::abs(f.final_position) < 1e-3);
}

TEST_CASE("Mpc: the fallback clips the applied increment", "[mpc][controller][fallback]") {
  const AppliedIncPlant s = applied_inc_plant();
  Problem bounded = s.p;
  bounded.dut_min = Eigen::VectorXd::Constant(1, -kAppliedIncBound);
  bounded.dut_max = Eigen::VectorXd::Constant(1, kAppliedIncBound);
  tiltctl::mpc::Mpc<double> mpc;
  REQUIRE(mpc.setup(bounded).ok());
  const Eigen::VectorXd bad_r =
      Eigen::VectorXd::Constant(1, std::numeric_limits<double>::quiet_NaN());
  Eigen::VectorXd x(2);
  x << 0.3, -2.0;
  const Eigen::VectorXd u_prev = Eigen::VectorXd::Constant(1, 5.0);

  // u_t(k-1) given: holding u_prev would apply u_prev - K x, far outside the increment box.
  const Eigen::VectorXd ut_prev = Eigen::VectorXd::Constant(1, 0.2);
  CHECK(mpc.step(x, u_prev, bad_r, ut_prev) == Status::InvalidArgument);
  CHECK(mpc.output().fallback);
  CHECK(std::abs((mpc.output().u - s.K * x)(0) - (0.2 + kAppliedIncBound)) < 1e-14);
  CHECK(std::abs(mpc.output().du(0) - (mpc.output().u(0) - 5.0)) < 1e-14);
  // Where the increment box and the actuator box do not meet, the actuator box wins.
  CHECK(mpc.step(x, u_prev, bad_r, Eigen::VectorXd::Constant(1, 0.7)) ==
        Status::InvalidArgument);
  CHECK(std::abs((mpc.output().u - s.K * x)(0) - 0.5) < 1e-14);

  // u_t(k-1) from the stored x(k-1): a successful step, then a failed one. The calls above
  // stored x; forget it (u_t(k-1) = 0 - K x would be outside the actuator box).
  mpc.forget_previous_state();
  Eigen::VectorXd x1(2);
  x1 << 0.0, 1.0;
  const Eigen::VectorXd u0 = Eigen::VectorXd::Zero(1);
  REQUIRE(mpc.step(x1, u0, Eigen::VectorXd::Zero(1)) == Status::Ok);
  const Eigen::VectorXd u1 = mpc.output().u;
  const Eigen::VectorXd ut1 = u1 - s.K * x1;
  CHECK(mpc.step(x, u1, bad_r) == Status::InvalidArgument);
  const Eigen::VectorXd ut2 = mpc.output().u - s.K * x;
  CHECK(std::abs(ut2(0) - ut1(0)) <= kAppliedIncBound + 1e-14);
  // Holding u1 would have moved the applied input by -K (x - x1), beyond the bound.
  CHECK(std::abs((s.K * (x - x1))(0)) > kAppliedIncBound);
  // After forget_previous_state() u_t(k-1) is unknown: only the actuator box is applied.
  mpc.forget_previous_state();
  CHECK(mpc.step(x, u1, bad_r) == Status::InvalidArgument);
  const double held = (u1 - s.K * x)(0);
  CHECK(std::abs((mpc.output().u - s.K * x)(0) - std::min(std::max(held, -0.5), 0.5)) < 1e-14);

  // A mis-sized or non-finite u_t(k-1) is refused like any other input.
  CHECK(mpc.step(x1, u0, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(2)) ==
        Status::InvalidArgument);
  CHECK(mpc.output().fallback);
  CHECK(mpc.step(x1, u0, Eigen::VectorXd::Zero(1), bad_r) == Status::InvalidArgument);
  CHECK(mpc.output().fallback);
  CHECK(mpc.step(x1, u0, Eigen::VectorXd::Zero(1), u0) == Status::Ok);
}

TEST_CASE("MpcProblem: applied-increment bounds are validated", "[mpc][problem]") {
  const AppliedIncPlant s = applied_inc_plant();
  auto message = [](const Problem& p) {
    const auto c = tiltctl::mpc::condense(p);
    CHECK(c.status() == Status::InvalidArgument);
    const std::string msg = c.message();
    CHECK(msg.rfind("condense: ", 0) == 0);
    return msg;
  };
  auto has = [](const std::string& msg, const char* what) {
    return msg.find(what) != std::string::npos;
  };
  Problem p = s.p;
  p.dut_min = Eigen::VectorXd::Constant(1, -0.1);
  p.dut_max = Eigen::VectorXd::Constant(1, 0.1);
  CHECK(tiltctl::mpc::condense(p).ok());
  Problem no_inner = p;
  no_inner.K_inner.resize(0, 0);
  no_inner.A = s.Ap;
  const std::string m1 = message(no_inner);
  CHECK(has(m1, "K_inner is empty"));
  CHECK(has(m1, "use du_min/du_max instead"));
  Problem one_sided = p;
  one_sided.dut_max.resize(0);
  CHECK(has(message(one_sided), "dut_min and dut_max have 1 and 0 entries"));
  Problem wrong_size = p;
  wrong_size.dut_min = Eigen::VectorXd::Constant(2, -0.1);
  wrong_size.dut_max = Eigen::VectorXd::Constant(2, 0.1);
  CHECK(has(message(wrong_size), "must both have 1"));
  Problem crossed = p;
  crossed.dut_min(0) = 0.2;
  CHECK(has(message(crossed), "empty feasible box: dut_min(0) = 0.2 is not below dut_max(0)"));
  Problem no_zero = p;
  no_zero.dut_min(0) = 0.01;
  CHECK(has(message(no_zero), "zero applied-input increment must be admissible"));
  Problem nan_bound = p;
  nan_bound.dut_max(0) = std::numeric_limits<double>::quiet_NaN();
  CHECK(has(message(nan_bound), "is NaN"));
  Problem inf_bound = p;
  inf_bound.dut_min(0) = -std::numeric_limits<double>::infinity();
  CHECK(tiltctl::mpc::condense(inf_bound).ok());

  // A hand-edited CondensedMpc with applied-increment rows but no inner loop is refused.
  auto c = tiltctl::mpc::condense(p);
  REQUIRE(c.ok());
  auto edited = c.value();
  edited.inner_loop = false;
  tiltctl::mpc::Mpc<double> mpc;
  const auto st = mpc.setup(edited);
  CHECK(st.status() == Status::InvalidArgument);
  CHECK(has(st.message(), "nc_dut"));
  CHECK(mpc.setup(c.value()).ok());
}
