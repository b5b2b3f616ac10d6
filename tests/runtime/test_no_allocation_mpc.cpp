// Mpc::step allocates nothing: Eigen's malloc check (EIGEN_RUNTIME_NO_MALLOC) and the global
// operator-new counter, over a closed-loop run of the thesis problem (warm and cold) and over
// every fallback path, for fixed and dynamic sizes, double and float, with an inner loop,
// applied-increment bounds, soft constraints and a preview reference.

#include <catch2/catch.hpp>

#include <limits>

#include <tiltctl/mpc.hpp>

#include "tiltctl_test/json.hpp"
#include "tiltctl_test/no_allocation.hpp"

using tiltctl::Status;

namespace {

tiltctl::mpc::MpcProblem<double> no_alloc_thesis_problem() {
  const auto c = tiltctl_test::thesis_case("mpc_models_sec8_1")["eq8_14"];
  tiltctl::mpc::MpcProblem<double> p;
  p.A = c["A"].matrix();
  p.B = c["B"].matrix();
  p.C = c["C"].matrix();
  p.Q = c["Q_mpc"].matrix();
  p.R = c["R_mpc"].matrix();
  p.Nx = static_cast<int>(c["Nx"].number);
  p.Nu = static_cast<int>(c["Nu"].number);
  p.u_min = c["u_min"].matrix();
  p.u_max = c["u_max"].matrix();
  return p;
}

// 300 closed-loop steps (reference steps +-10°, then the fallback paths), all inside one
// no-allocation scope; returns the number of allocations and counts the Ok steps.
template <class Ctrl, class S>
std::size_t no_alloc_run(Ctrl& mpc, const Eigen::Matrix<S, 8, 8>& A,
                         const Eigen::Matrix<S, 8, 2>& B, bool cold, int& ok) {
  Eigen::Matrix<S, 8, 1> x = Eigen::Matrix<S, 8, 1>::Zero(), x_nan = x;
  x_nan(0) = std::numeric_limits<S>::quiet_NaN();
  Eigen::Matrix<S, 2, 1> u = Eigen::Matrix<S, 2, 1>::Zero();
  const Eigen::Matrix<S, 2, 1> high(S(0.9), S(0.9));
  Eigen::Matrix<S, 36, 1> preview = Eigen::Matrix<S, 36, 1>::Zero();
  for (int i = 0; i < 18; ++i) preview(2 * i) = i < 9 ? S(0) : S(0.2);
  Eigen::Matrix<S, 36, 1> Y;
  ok = 0;
  tiltctl_test::NoAllocationScope guard;
  for (int k = 0; k < 300; ++k) {
    const Eigen::Matrix<S, 2, 1> r(S(k < 150 ? 0.1745 : -0.1745), S(0));
    if (cold) mpc.reset_working_set();
    ok += mpc.step(x, u, r) == Status::Ok;
    u = mpc.output().u;
    x = A * x + B * u;
  }
  ok += mpc.step(x, u, preview) == Status::Ok;
  ok += mpc.predicted_outputs(Y) == Status::Ok;
  mpc.step(x_nan, u, preview);  // InvalidArgument -> fallback
  mpc.step(x, high, preview);   // Infeasible with du bounds -> fallback (see the problem)
  mpc.step(Eigen::Matrix<S, 3, 1>::Zero(), u, preview);  // wrong size -> fallback
  return guard.release();
}

}  // namespace

TEST_CASE("Mpc step allocates nothing (thesis problem, fixed and dynamic sizes)",
          "[runtime][mpc]") {
  auto p = no_alloc_thesis_problem();
  p.du_min = Eigen::Vector2d::Constant(-0.05);
  p.du_max = Eigen::Vector2d::Constant(0.05);
  const auto c = tiltctl::mpc::condense(p);
  REQUIRE(c.ok());
  const Eigen::Matrix<double, 8, 8> A = p.A;
  const Eigen::Matrix<double, 8, 2> B = p.B;
  for (int cold = 0; cold < 2; ++cold) {
    int ok = 0;
    tiltctl::mpc::Mpc<double, 8, 2, 2, 12, 12> fixed;
    REQUIRE(fixed.setup(c.value()).ok());
    CHECK(no_alloc_run(fixed, A, B, cold != 0, ok) == 0);
    CHECK(ok == 302);
    tiltctl::mpc::Mpc<double> dyn;
    REQUIRE(dyn.setup(c.value()).ok());
    CHECK(no_alloc_run(dyn, A, B, cold != 0, ok) == 0);
    CHECK(ok == 302);
  }
  int ok = 0;
  tiltctl::mpc::Mpc<float, 8, 2, 2, 12, 12> flt;
  REQUIRE(flt.setup(c.value().cast<float>()).ok());
  const Eigen::Matrix<float, 8, 8> Af = A.cast<float>();
  const Eigen::Matrix<float, 8, 2> Bf = B.cast<float>();
  CHECK(no_alloc_run(flt, Af, Bf, false, ok) == 0);
  CHECK(ok == 302);
}

TEST_CASE("Mpc step allocates nothing (inner loop and soft constraints, dynamic)",
          "[runtime][mpc]") {
  tiltctl::mpc::MpcProblem<double> p;
  p.A.resize(2, 2);
  p.A << 1.0, 0.1, -0.05, 0.92;  // double integrator with an inner loop K = [0.5 0.8] closed
  p.B.resize(2, 1);
  p.B << 0.005, 0.1;
  p.C = Eigen::MatrixXd::Identity(2, 2);
  p.Q = Eigen::Vector2d(1.0, 0.1).asDiagonal();
  p.R = Eigen::MatrixXd::Identity(1, 1) * 0.1;
  p.Nx = 20;
  p.Nu = 8;
  p.u_min = Eigen::VectorXd::Constant(1, -1.0);
  p.u_max = Eigen::VectorXd::Constant(1, 1.0);
  p.K_inner.resize(1, 2);
  p.K_inner << 0.5, 0.8;
  p.C_soft = Eigen::MatrixXd(Eigen::RowVector2d(1.0, 0.0));
  p.y_min = Eigen::VectorXd::Constant(1, -0.5);
  p.y_max = Eigen::VectorXd::Constant(1, 0.5);
  tiltctl::mpc::Mpc<double> mpc;
  REQUIRE(mpc.setup(p).ok());
  // Dynamic-size vectors for the controller; the plant runs in fixed sizes (a dynamic
  // product assigned to its own operand would allocate a temporary in the test itself).
  const Eigen::Matrix2d A = p.A;
  const Eigen::Vector2d B = p.B;
  Eigen::Vector2d xf(0.8, 0.0);  // beyond the soft bound: the slack is active
  Eigen::VectorXd x = xf, u = Eigen::VectorXd::Zero(1), Y(40);
  const Eigen::Vector2d r(1.0, 0.0);
  int ok = 0;
  tiltctl_test::NoAllocationScope guard;
  for (int k = 0; k < 100; ++k) {
    ok += mpc.step(x, u, r) == Status::Ok;
    u = mpc.output().u;
    xf = A * xf + B * u(0);
    x = xf;
  }
  ok += mpc.predicted_outputs(Y) == Status::Ok;
  const std::size_t allocations = guard.release();
  CHECK(allocations == 0);
  CHECK(ok == 101);
}

// Applied-increment rows (appendix B, A.17–A.27): u_t(k-1) from the stored x(k-1) and given,
// an infeasible QP (a jump of u(k-1) that du_max cannot undo), the fallback paths; fixed and
// dynamic sizes.
template <class Ctrl>
std::size_t no_alloc_applied_run(Ctrl& mpc, int& ok, Status& jump) {
  Eigen::Matrix2d A;
  A << 1.0, 0.1, -0.05, 0.92;  // the plant of the test above, inner loop K = [0.5 0.8] closed
  const Eigen::Vector2d B(0.005, 0.1);
  const Eigen::RowVector2d K(0.5, 0.8);
  Eigen::Vector2d x(0.0, 1.0), x_nan(std::numeric_limits<double>::quiet_NaN(), 0.0);
  Eigen::Matrix<double, 1, 1> u = Eigen::Matrix<double, 1, 1>::Zero(), ut = u, r = u, far = u;
  far(0) = 50.0;
  ok = 0;
  tiltctl_test::NoAllocationScope guard;
  for (int k = 0; k < 100; ++k) {
    ok += (k % 2 == 0 ? mpc.step(x, u, r) : mpc.step(x, u, r, ut)) == Status::Ok;
    u = mpc.output().u;
    ut(0) = u(0) - K.dot(x);
    x = A * x + B * ut(0);
  }
  jump = mpc.step(x, far, r, ut);  // |du| <= 0.5 cannot bring u_t back: Infeasible -> fallback
  mpc.step(x_nan, u, r);    // InvalidArgument -> fallback
  mpc.step(x, u, r, Eigen::Vector2d::Zero());  // wrong size of u_t(k-1) -> fallback
  mpc.forget_previous_state();
  ok += mpc.step(x, u, r) == Status::Ok;
  return guard.release();
}

TEST_CASE("Mpc step allocates nothing (applied-increment bounds, fixed and dynamic)",
          "[runtime][mpc]") {
  tiltctl::mpc::MpcProblem<double> p;
  p.A.resize(2, 2);
  p.A << 1.0, 0.1, -0.05, 0.92;
  p.B.resize(2, 1);
  p.B << 0.005, 0.1;
  p.C = Eigen::MatrixXd(Eigen::RowVector2d(1.0, 0.0));
  p.Q = Eigen::MatrixXd::Identity(1, 1);
  p.R = Eigen::MatrixXd::Identity(1, 1) * 0.1;
  p.Nx = 20;
  p.Nu = 5;
  p.u_min = Eigen::VectorXd::Constant(1, -1.0);
  p.u_max = Eigen::VectorXd::Constant(1, 1.0);
  p.K_inner.resize(1, 2);
  p.K_inner << 0.5, 0.8;
  p.du_min = Eigen::VectorXd::Constant(1, -0.5);
  p.du_max = Eigen::VectorXd::Constant(1, 0.5);
  p.dut_min = Eigen::VectorXd::Constant(1, -0.2);
  p.dut_max = Eigen::VectorXd::Constant(1, 0.2);
  const auto c = tiltctl::mpc::condense(p);
  REQUIRE(c.ok());
  REQUIRE(c.value().nc == 40);
  int ok = 0;
  Status jump = Status::Ok;
  tiltctl::mpc::Mpc<double, 2, 1, 1, 5, 40> fixed;
  REQUIRE(fixed.setup(c.value()).ok());
  CHECK(no_alloc_applied_run(fixed, ok, jump) == 0);
  CHECK(ok == 101);
  CHECK(jump == Status::Infeasible);
  tiltctl::mpc::Mpc<double> dyn;
  REQUIRE(dyn.setup(c.value()).ok());
  CHECK(no_alloc_applied_run(dyn, ok, jump) == 0);
  CHECK(ok == 101);
  CHECK(jump == Status::Infeasible);
}
