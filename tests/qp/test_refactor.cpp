// ActiveSetSolver::refactor(): the run-time re-factorisation for a new H and A gives the same
// answers as a fresh setup() of the same data, refuses what it must, and needs a setup first.

#include <catch2/catch.hpp>

#include <random>

#include <tiltctl/qp.hpp>

#include "kkt_checker.hpp"

TEMPLATE_TEST_CASE("refactor equals a fresh setup on random definite problems", "[qp]", float,
                   double) {
  using S = TestType;
  constexpr int n = 8, m = 4;
  using MH = Eigen::Matrix<S, n, n>;
  using MA = Eigen::Matrix<S, m, n>;
  using VN = Eigen::Matrix<S, n, 1>;
  using VM = Eigen::Matrix<S, m, 1>;
  std::mt19937 g(11);
  std::uniform_real_distribution<double> u(-1, 1);
  tiltctl::qp::ActiveSetSolver<S, n, m> moving, fresh;
  REQUIRE(moving.refactor(MH::Identity(), MA::Zero()) == tiltctl::Status::InvalidArgument);
  REQUIRE(moving.setup(MH::Identity(), MA::Zero()) == tiltctl::Status::Ok);
  const double tol = std::is_same<S, float>::value ? 1e-3 : 1e-8;
  for (int t = 0; t < 50; ++t) {
    Eigen::MatrixXd M = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return u(g); });
    const Eigen::MatrixXd Hd = M * M.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd Ad = Eigen::MatrixXd::NullaryExpr(m, n, [&] { return u(g); });
    const Eigen::VectorXd fd = Eigen::VectorXd::NullaryExpr(n, [&] { return u(g); });
    const MH H = Hd.cast<S>();
    const MA A = Ad.cast<S>();
    const VN f = fd.cast<S>(), lb = VN::Constant(S(-0.3)), ub = VN::Constant(S(0.3));
    const VM lbA = VM::Constant(S(-0.2)), ubA = VM::Constant(S(0.2));
    REQUIRE(moving.refactor(H, A) == tiltctl::Status::Ok);
    REQUIRE(fresh.setup(H, A) == tiltctl::Status::Ok);
    REQUIRE(moving.solve(f, lb, ub, lbA, ubA) == tiltctl::Status::Ok);
    REQUIRE(fresh.solve(f, lb, ub, lbA, ubA) == tiltctl::Status::Ok);
    CHECK((moving.x() - fresh.x()).cwiseAbs().maxCoeff() < S(tol));
    const auto r = kkt_check::check(Hd, fd, Ad, lb.template cast<double>(), ub.template cast<double>(),
                                    lbA.template cast<double>(), ubA.template cast<double>(),
                                    moving.x().template cast<double>(),
                                    moving.multipliers_bounds().template cast<double>(),
                                    moving.multipliers_constraints().template cast<double>());
    CHECK(r.max() < tol);
  }
  // Indefinite or asymmetric H, NaN: refused; solve() then refuses until the next refactor.
  MH bad = MH::Identity();
  bad(0, 0) = S(-1);
  CHECK(moving.refactor(bad, MA::Zero()) == tiltctl::Status::NonConvex);
  const VN z = VN::Zero();
  CHECK(moving.solve(z, z, z, VM::Zero(), VM::Zero()) == tiltctl::Status::InvalidArgument);
  bad = MH::Identity();
  bad(0, 1) = S(0.5);
  CHECK(moving.refactor(bad, MA::Zero()) == tiltctl::Status::InvalidArgument);
  bad = MH::Identity();
  bad(2, 2) = std::numeric_limits<S>::quiet_NaN();
  CHECK(moving.refactor(bad, MA::Zero()) == tiltctl::Status::InvalidArgument);
}
