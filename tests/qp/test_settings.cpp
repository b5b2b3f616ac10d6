// ActiveSetSettings: the defaults are usable and scale with the scalar type; bad settings are
// refused by setup() instead of being silently used.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include <tiltctl/qp/active_set_solver.hpp>
#include <tiltctl/qp/settings.hpp>

TEMPLATE_TEST_CASE("ActiveSetSettings defaults are valid for the scalar", "[qp][settings]", float,
                   double) {
  const tiltctl::qp::ActiveSetSettings<TestType> s;
  CHECK(s.max_iterations > 0);
  CHECK(s.tolerance > TestType(0));
  CHECK(s.dual_tolerance > TestType(0));
  CHECK(s.singular_tolerance > TestType(0));
  CHECK(s.refinement_steps >= 0);
  CHECK(s.cycle_limit >= 0);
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
}
