// ActiveSetSolver: KKT conditions on seeded random problems, brute-force optima of tiny
// problems, degenerate and infeasible sets, statuses, fixed sizes and float.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include <tiltctl/qp.hpp>

#include "qp_test_support.hpp"

using tiltctl::Status;
using tiltctl::qp::ActiveSetSolver;
using namespace qp_test;

// Every member of the public templates compiles.
template class tiltctl::qp::ActiveSetSolver<double>;
template class tiltctl::qp::ActiveSetSolver<float>;
template class tiltctl::qp::ActiveSetSolver<double, 4, 3>;
template class tiltctl::qp::ActiveSetSolver<float, 12, 12>;
template class tiltctl::qp::ActiveSetSolver<double, 1, 1>;
template class tiltctl::qp::ActiveSetSolver<double, 2, 1>;
template class tiltctl::qp::ActiveSetSolver<double, 1, 2>;

namespace {

Status solve(ActiveSetSolver<double>& s, const Problem& p) {
  return s.solve(p.f, p.lb, p.ub, p.lbA, p.ubA);
}

Kkt kkt_of(const ActiveSetSolver<double>& s, const Problem& p) {
  return kkt(p, s.x(), s.multipliers_bounds(), s.multipliers_constraints());
}

// Sizes: 98 % small (1..12 variables, 0..24 rows), 2 % up to 60 variables and 120 rows.
// Skewed so that the sanitizer build stays fast, while covering the whole range.
void random_size(Generator& g, int& n, int& m) {
  if (g.chance(0.02)) {
    n = g.integer(16, 60);
    m = g.integer(0, std::min(120, 2 * n + 10));
  } else {
    n = g.integer(1, 12);
    m = g.chance(0.1) ? 0 : g.integer(0, 2 * n);
  }
}

}  // namespace

TEST_CASE("random problems satisfy the KKT conditions", "[qp][kkt]") {
  constexpr int kProblems = 10000;
  int failures = 0, worst_seed = -1;
  double worst = 0;
  int full = 0, empty = 0, partial = 0, with_eq = 0, max_n = 0, max_m = 0;
  for (int t = 0; t < kProblems; ++t) {
    Generator g(static_cast<std::uint32_t>(20261213 + t));
    int n = 0, m = 0;
    random_size(g, n, m);
    const Problem p = g.random(n, m);
    max_n = std::max(max_n, n);
    max_m = std::max(max_m, m);
    for (int i = 0; i < n; ++i) with_eq += p.lb(i) == p.ub(i);
    ActiveSetSolver<double> s;
    REQUIRE(s.setup(p.H, p.A) == Status::Ok);
    const Status st = solve(s, p);
    REQUIRE(s.iterations() <= s.settings().max_iterations);
    const double r = st == Status::Ok ? kkt_of(s, p).max() : 1.0;
    if (r > worst) worst = r, worst_seed = t;
    if (st != Status::Ok || !(r < 1e-8)) ++failures;
    const auto ws = s.working_set_size();
    if (ws == 0)
      ++empty;
    else if (ws == n)
      ++full;
    else
      ++partial;
  }
  INFO("worst scaled KKT residual " << worst << " (problem " << worst_seed << ")");
  CHECK(failures == 0);
  CHECK(worst < 1e-8);
  // The set spans the intended range: empty and full working sets, sizes 1..60 x 0..120.
  CHECK(empty > 100);
  CHECK(full > 100);
  CHECK(partial > 1000);
  CHECK(with_eq > 100);
  CHECK(max_n >= 55);
  CHECK(max_m >= 100);
}

TEST_CASE("tiny problems: the optimum equals brute-force active-set enumeration", "[qp][kkt]") {
  int compared = 0;
  for (int t = 0; t < 400; ++t) {
    Generator g(static_cast<std::uint32_t>(777 + t));
    const int n = g.integer(1, 3), m = g.integer(0, 3);
    const Problem p = g.random(n, m, 2.0);
    Vec xb;
    double ob = 0;
    REQUIRE(brute_force(p, xb, ob));
    ActiveSetSolver<double> s;
    REQUIRE(s.setup(p.H, p.A) == Status::Ok);
    REQUIRE(solve(s, p) == Status::Ok);
    INFO("problem " << t << " n=" << n << " m=" << m);
    CHECK(std::abs(s.objective() - ob) <= 1e-9 * (1.0 + std::abs(ob)));
    CHECK((s.x() - xb).lpNorm<Eigen::Infinity>() <= 1e-7 * (1.0 + xb.lpNorm<Eigen::Infinity>()));
    CHECK(std::abs(s.objective() - objective(p, s.x())) <= 1e-10 * (1.0 + std::abs(ob)));
    ++compared;
  }
  CHECK(compared == 400);
}

TEST_CASE("equality-only problems match a direct KKT solve", "[qp]") {
  for (int t = 0; t < 50; ++t) {
    Generator g(static_cast<std::uint32_t>(99 + t));
    const int n = g.integer(2, 20), m = g.integer(1, n);
    Problem p;
    p.H = g.spd(n, 100.0);
    p.A = g.random_matrix(m, n);
    p.f = g.random_vector(n);
    p.lb = Vec::Constant(n, -kInf);
    p.ub = Vec::Constant(n, kInf);
    p.lbA = g.random_vector(m);
    p.ubA = p.lbA;
    Mat K = Mat::Zero(n + m, n + m);
    K.topLeftCorner(n, n) = p.H;
    K.topRightCorner(n, m) = p.A.transpose();
    K.bottomLeftCorner(m, n) = p.A;
    Vec rhs(n + m);
    rhs << -p.f, p.lbA;
    const Vec sol = K.fullPivLu().solve(rhs);
    ActiveSetSolver<double> s;
    REQUIRE(s.setup(p.H, p.A) == Status::Ok);
    REQUIRE(solve(s, p) == Status::Ok);
    CHECK((s.x() - sol.head(n)).lpNorm<Eigen::Infinity>() <
          1e-9 * (1 + sol.head(n).lpNorm<Eigen::Infinity>()));
    CHECK((s.multipliers_constraints() - sol.tail(m)).lpNorm<Eigen::Infinity>() <
          1e-8 * (1 + sol.tail(m).lpNorm<Eigen::Infinity>()));
  }
}

TEST_CASE("degenerate constraint sets", "[qp][degenerate]") {
  // min 1/2||x - (-3,-3)||^2 with x >= 1, y >= 1 as bounds and as (duplicated, scaled) rows,
  // x + y >= 2 and x - y <= 0 / >= 0: the vertex (1,1) has 8 active constraints in 2 variables.
  Problem p;
  p.H = Mat::Identity(2, 2);
  p.f = Vec::Constant(2, 3.0);
  p.lb = Vec::Constant(2, 1.0);
  p.ub = Vec::Constant(2, kInf);
  p.A.resize(7, 2);
  p.A << 1, 0, 1, 0, 2, 0, 0, 1, 1, 1, 1, -1, 1, -1;
  p.lbA.resize(7);
  p.ubA.resize(7);
  p.lbA << 1, 1, 2, 1, 2, -kInf, 0;
  p.ubA << kInf, kInf, kInf, 5, kInf, 0, kInf;
  ActiveSetSolver<double> s;
  REQUIRE(s.setup(p.H, p.A) == Status::Ok);
  SECTION("vertex with more active constraints than variables") {
    REQUIRE(solve(s, p) == Status::Ok);
    CHECK((s.x() - Vec::Constant(2, 1.0)).norm() < 1e-12);
    CHECK(kkt_of(s, p).max() < 1e-12);
    CHECK(s.working_set_size() <= 2);
  }
  SECTION("coincident bounds (lb = ub) and redundant bounds") {
    p.lb << 1, -kInf;
    p.ub << 1, 7;      // x fixed at 1; y <= 7 never binds
    p.lbA(3) = -kInf;  // y <= 5 row redundant with nothing
    REQUIRE(solve(s, p) == Status::Ok);
    CHECK(s.x()(0) == Approx(1.0).margin(1e-12));
    CHECK(s.x()(1) == Approx(1.0).margin(1e-12));
    CHECK(kkt_of(s, p).max() < 1e-12);
  }
  SECTION("equal rows as equalities twice") {
    p.lbA(0) = p.ubA(0) = 2.0;
    p.lbA(1) = p.ubA(1) = 2.0;
    p.lbA(2) = p.ubA(2) = 4.0;  // 2x = 4, the same hyperplane once more
    REQUIRE(solve(s, p) == Status::Ok);
    CHECK(s.x()(0) == Approx(2.0).margin(1e-12));
    CHECK(s.x()(1) == Approx(2.0).margin(1e-12));  // x - y <= 0 and x - y >= 0
    CHECK(kkt_of(s, p).max() < 1e-12);
  }
}

TEST_CASE("random degenerate sets: many copies of active rows", "[qp][degenerate]") {
  for (int t = 0; t < 300; ++t) {
    Generator g(static_cast<std::uint32_t>(5150 + t));
    const int n = g.integer(2, 10);
    // Rows active at a vertex x0: every bound plus random combinations, all tight at x0.
    const Vec x0 = g.random_vector(n);
    const int m = g.integer(n, 4 * n);
    Problem p;
    p.H = g.spd(n, 10.0);
    p.A = g.random_matrix(m, n);
    for (int j = 0; j < m; ++j)
      if (g.chance(0.3))
        p.A.row(j) = g.chance(0.5) ? Mat(p.A.row(g.integer(0, m - 1)))
                                   : Mat(Mat::Identity(n, n).row(g.integer(0, n - 1)));
    p.lb = x0;
    p.ub = Vec::Constant(n, kInf);
    p.lbA = p.A * x0;
    p.ubA = Vec::Constant(m, kInf);
    p.f = -(p.H * (x0 - Vec::Constant(n, 1.0) - g.random_vector(n).cwiseAbs()));
    ActiveSetSolver<double> s;
    REQUIRE(s.setup(p.H, p.A) == Status::Ok);
    REQUIRE(solve(s, p) == Status::Ok);
    CHECK(kkt_of(s, p).max() < 1e-8);
  }
}

TEST_CASE("infeasible problems are reported within the iteration cap", "[qp][infeasible]") {
  ActiveSetSolver<double> s;
  SECTION("bound contradicts a row") {
    Problem p;
    p.H = Mat::Identity(2, 2);
    p.f = Vec::Zero(2);
    p.lb = Vec::Constant(2, -1.0);
    p.ub = Vec::Constant(2, 1.0);
    p.A.resize(1, 2);
    p.A << 1, 1;
    p.lbA = Vec::Constant(1, 3.0);
    p.ubA = Vec::Constant(1, kInf);
    REQUIRE(s.setup(p.H, p.A) == Status::Ok);
    CHECK(solve(s, p) == Status::Infeasible);
    CHECK(s.iterations() <= s.settings().max_iterations);
  }
  SECTION("empty intersection of boxes") {
    Problem p;
    p.H = Mat::Identity(3, 3);
    p.f = Vec::Constant(3, 1.0);
    p.lb = Vec::Constant(3, 0.0);
    p.ub = Vec::Constant(3, 1.0);
    p.A = Mat::Identity(3, 3);  // a second box, shifted away in x_2
    p.lbA = Vec::Constant(3, 0.5);
    p.ubA = Vec::Constant(3, 2.0);
    p.lbA(1) = 1.5;
    REQUIRE(s.setup(p.H, p.A) == Status::Ok);
    CHECK(solve(s, p) == Status::Infeasible);
    CHECK(s.iterations() <= s.settings().max_iterations);
  }
  SECTION("contradicting equalities and rows") {
    Problem p;
    p.H = Mat::Identity(2, 2);
    p.f = Vec::Zero(2);
    p.lb = Vec::Constant(2, -kInf);
    p.ub = Vec::Constant(2, kInf);
    p.A.resize(3, 2);
    p.A << 1, 1, 1, -1, 2, 0;  // x+y = 1, x-y = 1  =>  x = 1; but 2x <= 1
    p.lbA.resize(3);
    p.ubA.resize(3);
    p.lbA << 1, 1, -kInf;
    p.ubA << 1, 1, 1;
    REQUIRE(s.setup(p.H, p.A) == Status::Ok);
    CHECK(solve(s, p) == Status::Infeasible);
  }
  SECTION("random infeasible problems") {
    for (int t = 0; t < 300; ++t) {
      Generator g(static_cast<std::uint32_t>(31337 + t));
      const int n = g.integer(1, 15), m = g.integer(1, 30);
      const Problem feasible = g.random(n, m);
      Problem p = feasible;
      // Row j and a negated copy with disjoint intervals: a'x >= 1 and -a'x >= 0.
      const int j = g.integer(0, m - 1);
      p.A.conservativeResize(m + 1, n);
      p.lbA.conservativeResize(m + 1);
      p.ubA.conservativeResize(m + 1);
      p.A.row(m) = -2.0 * p.A.row(j);
      p.lbA(j) = 1.0;
      p.ubA(j) = kInf;
      p.lbA(m) = -1.0;
      p.ubA(m) = kInf;  // -2 a'x >= -1  <=> a'x <= 0.5 < 1
      ActiveSetSolver<double> s2;
      REQUIRE(s2.setup(p.H, p.A) == Status::Ok);
      CHECK(solve(s2, p) == Status::Infeasible);
      CHECK(s2.iterations() <= s2.settings().max_iterations);
      // The working set is dropped: a feasible problem afterwards solves from cold.
      // The next solve of the same solver (infeasible working set dropped) on feasible bounds:
      // row j restored, its contradicting copy made free.
      p.lbA(j) = feasible.lbA(j);
      p.ubA(j) = feasible.ubA(j);
      p.lbA(m) = -kInf;
      p.ubA(m) = kInf;
      CHECK(solve(s2, p) == Status::Ok);
      CHECK(kkt_of(s2, p).max() < 1e-8);
    }
  }
}

TEST_CASE("ill-conditioned Hessian (condition 1e8) still solves", "[qp][conditioning]") {
  for (int t = 0; t < 100; ++t) {
    Generator g(static_cast<std::uint32_t>(4242 + t));
    const int n = g.integer(2, 30), m = g.integer(0, 40);
    Problem p = g.random(n, m);
    p.H = g.spd(n, 1e8);
    ActiveSetSolver<double> s;
    REQUIRE(s.setup(p.H, p.A) == Status::Ok);
    REQUIRE(solve(s, p) == Status::Ok);
    INFO("problem " << t);
    CHECK(kkt_of(s, p).max() < 1e-8);
  }
}

TEST_CASE("statuses: NonConvex, InvalidArgument, MaxIterations, Cycling", "[qp][status]") {
  Generator g(1);
  const Problem p = g.random(6, 8);
  ActiveSetSolver<double> s;
  SECTION("H not positive definite") {
    Mat H = Mat::Identity(3, 3);
    H(2, 2) = -1.0;
    CHECK(s.setup(H, Mat::Zero(0, 3)) == Status::NonConvex);
    CHECK(s.solve(Vec::Zero(3), Vec::Zero(3), Vec::Ones(3), Vec(), Vec()) ==
          Status::InvalidArgument);
    // A zero eigenvalue: refused when the proximal iterations are switched off, else solved
    // (tests/qp/test_semidefinite.cpp).
    H(2, 2) = 0.0;
    ActiveSetSolver<double>::Settings no_prox;
    no_prox.proximal_epsilon = 0.0;
    CHECK(s.setup(H, Mat::Zero(0, 3), no_prox) == Status::NonConvex);
    CHECK(s.setup_message().find("semidefinite") != std::string::npos);
    CHECK(s.setup(H, Mat::Zero(0, 3)) == Status::Ok);
    CHECK(s.proximal());
  }
  SECTION("bad setup data") {
    Mat H = p.H;
    H(0, 1) += 1.0;  // not symmetric
    CHECK(s.setup(H, p.A) == Status::InvalidArgument);
    H = p.H;
    H(1, 1) = std::numeric_limits<double>::quiet_NaN();
    CHECK(s.setup(H, p.A) == Status::InvalidArgument);
    CHECK(s.setup(p.H, Mat::Zero(2, 5)) == Status::InvalidArgument);
    CHECK(s.setup(Mat::Zero(0, 0), Mat::Zero(0, 0)) == Status::InvalidArgument);
    ActiveSetSolver<double>::Settings bad;
    bad.tolerance = -1;
    CHECK(s.setup(p.H, p.A, bad) == Status::InvalidArgument);
  }
  SECTION("bad solve data") {
    REQUIRE(s.setup(p.H, p.A) == Status::Ok);
    Problem q = p;
    q.lb(2) = q.ub(2) + 1.0;
    CHECK(solve(s, q) == Status::InvalidArgument);
    q = p;
    q.lbA(1) = q.ubA(1) + 1.0;
    if (std::isfinite(q.ubA(1))) CHECK(solve(s, q) == Status::InvalidArgument);
    q = p;
    q.f(0) = std::numeric_limits<double>::quiet_NaN();
    CHECK(solve(s, q) == Status::InvalidArgument);
    q = p;
    q.ubA(0) = std::numeric_limits<double>::quiet_NaN();
    CHECK(solve(s, q) == Status::InvalidArgument);
    q = p;
    q.lb(0) = kInf;
    CHECK(solve(s, q) == Status::InvalidArgument);
    CHECK(s.solve(Vec::Zero(5), p.lb, p.ub, p.lbA, p.ubA) == Status::InvalidArgument);
    CHECK(s.solve(p.f, p.lb, p.ub, Vec::Zero(3), p.ubA) == Status::InvalidArgument);
    CHECK(solve(s, p) == Status::Ok);  // still usable afterwards
  }
  SECTION("iteration cap keeps the best point") {
    Generator g2(5);
    Problem q = g2.random(20, 30);
    q.f = -(q.H * Vec::Constant(20, 50.0));  // far outside: many constraints become active
    ActiveSetSolver<double>::Settings set;
    REQUIRE(s.setup(q.H, q.A) == Status::Ok);
    REQUIRE(solve(s, q) == Status::Ok);
    const int needed = s.iterations();
    const double optimum = s.objective();
    REQUIRE(needed > 3);
    set.max_iterations = needed / 2;
    REQUIRE(s.setup(q.H, q.A, set) == Status::Ok);
    CHECK(solve(s, q) == Status::MaxIterations);
    CHECK(s.iterations() == set.max_iterations);
    CHECK(s.x().allFinite());
    // A dual iterate: its objective is a lower bound on the optimum.
    CHECK(s.objective() <= optimum + 1e-9 * (1 + std::abs(optimum)));
    set.max_iterations = 0;
    REQUIRE(s.setup(q.H, q.A, set) == Status::Ok);
    CHECK(solve(s, q) == Status::MaxIterations);
    CHECK(s.iterations() == 0);
  }
  SECTION("cycling guard: refactorise, then report Cycling") {
    // A guard of one iteration without strict dual progress: solution paths with two
    // consecutive removals trip it twice (first refactorise, then Cycling). With the default
    // guard the same problems solve.
    int cycled = 0;
    for (int t = 0; t < 100; ++t) {
      Generator g3(static_cast<std::uint32_t>(2024 + t));
      Problem q = g3.random(g3.integer(8, 16), g3.integer(16, 32));
      ActiveSetSolver<double>::Settings set;
      set.cycle_limit = 1;
      REQUIRE(s.setup(q.H, q.A, set) == Status::Ok);
      const Status st = solve(s, q);
      CHECK((st == Status::Ok || st == Status::Cycling));
      CHECK(s.iterations() <= set.max_iterations);
      if (st != Status::Cycling) continue;
      ++cycled;
      CHECK(s.x().allFinite());
      REQUIRE(s.setup(q.H, q.A) == Status::Ok);
      REQUIRE(solve(s, q) == Status::Ok);
      CHECK(kkt_of(s, q).max() < 1e-8);
    }
    CHECK(cycled > 0);
  }
}

TEST_CASE("zero rows, infinite bounds and the unconstrained minimum", "[qp]") {
  Generator g(8);
  Problem p = g.random(7, 0);
  p.lb = Vec::Constant(7, -kInf);
  p.ub = Vec::Constant(7, kInf);
  ActiveSetSolver<double> s;
  REQUIRE(s.setup(p.H, p.A) == Status::Ok);
  REQUIRE(solve(s, p) == Status::Ok);
  CHECK(s.iterations() == 0);
  const Vec x = p.H.llt().solve(-p.f);
  CHECK((s.x() - x).lpNorm<Eigen::Infinity>() < 1e-10 * (1 + x.lpNorm<Eigen::Infinity>()));
  CHECK(s.objective() == Approx(objective(p, x)).epsilon(1e-12));
}

TEST_CASE("fixed-size solver agrees with the dynamic one", "[qp][fixed]") {
  using Fixed = ActiveSetSolver<double, 4, 3>;
  for (int t = 0; t < 200; ++t) {
    Generator g(static_cast<std::uint32_t>(60 + t));
    const Problem p = g.random(4, 3);
    Fixed fs;
    ActiveSetSolver<double> ds;
    REQUIRE(fs.setup(Fixed::MatrixNvNv(p.H), Fixed::MatrixNcNv(p.A)) == Status::Ok);
    REQUIRE(ds.setup(p.H, p.A) == Status::Ok);
    const Status a = fs.solve(Fixed::VectorNv(p.f), Fixed::VectorNv(p.lb), Fixed::VectorNv(p.ub),
                              Fixed::VectorNc(p.lbA), Fixed::VectorNc(p.ubA));
    REQUIRE(a == solve(ds, p));
    CHECK((fs.x() - ds.x()).lpNorm<Eigen::Infinity>() <
          1e-12 * (1 + ds.x().lpNorm<Eigen::Infinity>()));
    CHECK(fs.iterations() == ds.iterations());
    CHECK(kkt(p, fs.x(), fs.multipliers_bounds(), fs.multipliers_constraints()).max() < 1e-8);
  }
}

TEST_CASE("fixed sizes at the edges: one variable, one row", "[qp][fixed]") {
  // Compile-time vectors (Nv = 1 or Nc = 1) take other Eigen code paths than matrices.
  for (int t = 0; t < 100; ++t) {
    Generator g(static_cast<std::uint32_t>(313 + t));
    const Problem p21 = g.random(2, 1);
    ActiveSetSolver<double, 2, 1> a;
    REQUIRE(a.setup(p21.H, p21.A) == Status::Ok);
    REQUIRE(a.solve(p21.f, p21.lb, p21.ub, p21.lbA, p21.ubA) == Status::Ok);
    CHECK(kkt(p21, a.x(), a.multipliers_bounds(), a.multipliers_constraints()).max() < 1e-8);
    const Problem p12 = g.random(1, 2);
    ActiveSetSolver<double, 1, 2> b;
    REQUIRE(b.setup(p12.H, p12.A) == Status::Ok);
    REQUIRE(b.solve(p12.f, p12.lb, p12.ub, p12.lbA, p12.ubA) == Status::Ok);
    CHECK(kkt(p12, b.x(), b.multipliers_bounds(), b.multipliers_constraints()).max() < 1e-8);
    const Problem p11 = g.random(1, 1);
    ActiveSetSolver<double, 1, 1> c;
    REQUIRE(c.setup(p11.H, p11.A) == Status::Ok);
    REQUIRE(c.solve(p11.f, p11.lb, p11.ub, p11.lbA, p11.ubA) == Status::Ok);
    CHECK(kkt(p11, c.x(), c.multipliers_bounds(), c.multipliers_constraints()).max() < 1e-8);
  }
}

TEMPLATE_TEST_CASE("float and double on random problems", "[qp][float]", float, double) {
  using S = TestType;
  using Solver = ActiveSetSolver<S>;
  // Float tolerance: a few hundred ulps of the scaled residual.
  const double tol = std::is_same<S, float>::value ? 2e-4 : 1e-8;
  double worst = 0;
  for (int t = 0; t < 500; ++t) {
    Generator g(static_cast<std::uint32_t>(900 + t));
    const int n = g.integer(1, 20), m = g.integer(0, 30);
    Problem p = g.random(n, m, 2.0);
    // The test data are the values the solver sees (rounded to S).
    auto round = [](const auto& M) { return M.template cast<S>().template cast<double>().eval(); };
    p.H = round(p.H);
    p.H = (0.5 * (p.H + p.H.transpose())).eval();
    p.H = round(p.H);
    p.A = round(p.A);
    p.f = round(p.f);
    p.lb = round(p.lb);
    p.ub = round(p.ub);
    p.lbA = round(p.lbA);
    p.ubA = round(p.ubA);
    Solver s;
    REQUIRE(s.setup(p.H.cast<S>(), p.A.cast<S>()) == Status::Ok);
    const Status st =
        s.solve(p.f.cast<S>(), p.lb.cast<S>(), p.ub.cast<S>(), p.lbA.cast<S>(), p.ubA.cast<S>());
    INFO("problem " << t);
    REQUIRE(st == Status::Ok);
    const Kkt k =
        kkt(p, s.x().template cast<double>(), s.multipliers_bounds().template cast<double>(),
            s.multipliers_constraints().template cast<double>());
    worst = std::max(worst, k.max());
    CHECK(k.max() < tol);
  }
  INFO("worst " << worst);
  CHECK(worst < tol);
}
