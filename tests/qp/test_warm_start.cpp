// Warm start on the MPC sequences (tests/data/qp_sequences): fewer iterations than cold
// starts, and the same solutions.
#include <catch2/catch.hpp>

#include <string>

#include <tiltctl/io/qp_file.hpp>
#include <tiltctl/qp.hpp>

#include "qp_test_support.hpp"

using tiltctl::Status;
using tiltctl::qp::ActiveSetSolver;

namespace {

void check_sequence(const std::string& name) {
  const auto seq =
      tiltctl::io::read_qps<double>(std::string(TILTCTL_TEST_DATA_DIR) + "/qp_sequences/" + name);
  REQUIRE(seq.ok());
  const auto& s = seq.value();
  ActiveSetSolver<double> warm, cold;
  REQUIRE(warm.setup(s.H, s.A) == Status::Ok);
  REQUIRE(cold.setup(s.H, s.A) == Status::Ok);
  long it_warm = 0, it_cold = 0;
  double max_diff = 0, worst_kkt = 0;
  qp_test::Problem p;
  p.H = s.H;
  p.A = s.A;
  for (const auto& q : s.qps) {
    REQUIRE(warm.solve(q.f, q.lb, q.ub, q.lbA, q.ubA) == Status::Ok);
    cold.reset_working_set();
    REQUIRE(cold.solve(q.f, q.lb, q.ub, q.lbA, q.ubA) == Status::Ok);
    REQUIRE(warm.iterations() <= warm.settings().max_iterations);
    REQUIRE(cold.iterations() <= cold.settings().max_iterations);
    it_warm += warm.iterations();
    it_cold += cold.iterations();
    max_diff = std::max(max_diff, (warm.x() - cold.x()).lpNorm<Eigen::Infinity>());
    p.f = q.f;
    p.lb = q.lb;
    p.ub = q.ub;
    p.lbA = q.lbA;
    p.ubA = q.ubA;
    worst_kkt = std::max(
        worst_kkt,
        qp_test::kkt(p, warm.x(), warm.multipliers_bounds(), warm.multipliers_constraints()).max());
  }
  const double k = static_cast<double>(s.qps.size());
  INFO(name << ": mean iterations warm " << static_cast<double>(it_warm) / k << " cold "
            << static_cast<double>(it_cold) / k << ", max |x_warm - x_cold| " << max_diff
            << ", worst KKT " << worst_kkt);
  CHECK(it_warm < it_cold);
  CHECK(max_diff < 1e-8);
  CHECK(worst_kkt < 1e-8);
}

}  // namespace

TEST_CASE("warm start on the 12-variable MPC sequence", "[qp][warm]") {
  check_sequence("mpc18x6.qps");
}

TEST_CASE("warm start on the 80-variable MPC sequence", "[qp][warm]") {
  check_sequence("mpc40x20.qps");
}

TEST_CASE("warm start after the bounds change side or become infinite", "[qp][warm]") {
  qp_test::Generator g(123);
  for (int t = 0; t < 200; ++t) {
    const int n = g.integer(2, 12), m = g.integer(0, 12);
    qp_test::Problem p = g.random(n, m);
    ActiveSetSolver<double> s;
    REQUIRE(s.setup(p.H, p.A) == Status::Ok);
    REQUIRE(s.solve(p.f, p.lb, p.ub, p.lbA, p.ubA) == Status::Ok);
    // The next QP drops some bounds, fixes some variables at the previous solution (which
    // stays feasible) and changes f, so working-set entries lose their side or become
    // equalities.
    const qp_test::Vec x_prev = s.x();
    for (int i = 0; i < n; ++i) {
      if (g.chance(0.3))
        p.lb(i) = -qp_test::kInf;
      else if (g.chance(0.2))
        p.lb(i) = p.ub(i) = x_prev(i);
    }
    for (int j = 0; j < m; ++j) {
      if (g.chance(0.3)) p.ubA(j) = qp_test::kInf;
    }
    p.f += g.random_vector(n);
    REQUIRE(s.solve(p.f, p.lb, p.ub, p.lbA, p.ubA) == Status::Ok);
    CHECK(qp_test::kkt(p, s.x(), s.multipliers_bounds(), s.multipliers_constraints()).max() < 1e-8);
  }
}
