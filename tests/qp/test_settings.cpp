// ActiveSetSettings: the defaults are usable and scale with the scalar type; bad settings are
// refused by setup() instead of being silently used.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include <tiltctl/qp/active_set_solver.hpp>
#include <tiltctl/qp/settings.hpp>

#include "qp_test_support.hpp"

TEMPLATE_TEST_CASE("ActiveSetSettings defaults are valid for the scalar", "[qp][settings]", float,
                   double) {
  const tiltctl::qp::ActiveSetSettings<TestType> s;
  CHECK(s.max_iterations > 0);
  CHECK(s.tolerance > TestType(0));
  CHECK(s.dual_tolerance > TestType(0));
  CHECK(s.singular_tolerance > TestType(0));
  CHECK(s.refinement_steps >= 0);
  CHECK(s.cycle_limit >= 0);
  CHECK(s.additions_per_step >= 1);
  // A tolerance below the scalar's resolution could never be met.
  CHECK(s.tolerance >= TestType(10) * std::numeric_limits<TestType>::epsilon());
}

TEST_CASE("ActiveSetSettings: float defaults are looser than double's", "[qp][settings]") {
  const tiltctl::qp::ActiveSetSettings<float> f;
  const tiltctl::qp::ActiveSetSettings<double> d;
  CHECK(static_cast<double>(f.tolerance) > d.tolerance);
  CHECK(static_cast<double>(f.dual_tolerance) > d.dual_tolerance);
}

TEST_CASE("setup() refuses unusable settings", "[qp][settings]") {
  tiltctl::qp::ActiveSetSolver<double, 2, 1> solver;
  const Eigen::Matrix2d H = Eigen::Matrix2d::Identity();
  const Eigen::Matrix<double, 1, 2> A(1.0, 1.0);
  tiltctl::qp::ActiveSetSettings<double> s;
  CHECK(solver.setup(H, A, s) == tiltctl::Status::Ok);
  s.max_iterations = -1;
  CHECK(solver.setup(H, A, s) == tiltctl::Status::InvalidArgument);
  s = {};
  s.tolerance = -1.0;
  CHECK(solver.setup(H, A, s) == tiltctl::Status::InvalidArgument);
  s = {};
  s.tolerance = std::nan("");
  CHECK(solver.setup(H, A, s) == tiltctl::Status::InvalidArgument);
  s = {};
  s.additions_per_step = 0;
  CHECK(solver.setup(H, A, s) == tiltctl::Status::InvalidArgument);
}

TEST_CASE("several additions per step reach the optimum of one addition per step",
          "[qp][settings][kkt]") {
  // Problems of 20..60 variables with many active constraints: the sets built there are large
  // enough for several additions per step to take effect.
  int differing = 0;
  for (int t = 0; t < 200; ++t) {
    qp_test::Generator g(static_cast<std::uint32_t>(4242 + t));
    const int n = g.integer(20, 60), m = g.integer(0, 2 * n);
    const qp_test::Problem p = g.random(n, m);
    tiltctl::qp::ActiveSetSettings<double> one, several;
    one.additions_per_step = 1;
    several.additions_per_step = 4;
    tiltctl::qp::ActiveSetSolver<double> a, b;
    REQUIRE(a.setup(p.H, p.A, one) == tiltctl::Status::Ok);
    REQUIRE(b.setup(p.H, p.A, several) == tiltctl::Status::Ok);
    const tiltctl::Status sa = a.solve(p.f, p.lb, p.ub, p.lbA, p.ubA);
    const tiltctl::Status sb = b.solve(p.f, p.lb, p.ub, p.lbA, p.ubA);
    INFO("problem " << t << ", n = " << n << ", m = " << m);
    REQUIRE(sa == sb);
    if (sa != tiltctl::Status::Ok) continue;
    CHECK(qp_test::kkt(p, b.x(), b.multipliers_bounds(), b.multipliers_constraints()).max() < 1e-8);
    CHECK(std::abs(a.objective() - b.objective()) <= 1e-9 * (1.0 + std::abs(a.objective())));
    differing += a.iterations() != b.iterations();
  }
  CHECK(differing > 20);  // the setting changed the path on a good share of them
}
