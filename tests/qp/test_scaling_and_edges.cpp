// ActiveSetSolver at the edges: tolerances that hold per constraint (a tiny bound next to a
// huge variable), badly scaled but definite Hessians (equilibrated, never NonConvex),
// overflow (never Ok with a non-finite result), indefinite and semidefinite Hessians.
// Every answer is judged by the independent checker (kkt_checker.hpp) or a closed form.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>

#include <tiltctl/qp.hpp>

#include "qp_test_support.hpp"

using tiltctl::Status;
using tiltctl::qp::ActiveSetSolver;
using namespace qp_test;

namespace edges {

Status run(ActiveSetSolver<double>& s, const Problem& p) {
  return s.solve(p.f, p.lb, p.ub, p.lbA, p.ubA);
}

Kkt residuals(const ActiveSetSolver<double>& s, const Problem& p) {
  return kkt(p, s.x(), s.multipliers_bounds(), s.multipliers_constraints());
}

bool all_finite(const ActiveSetSolver<double>& s) {
  return s.x().allFinite() && s.multipliers_bounds().allFinite() &&
         s.multipliers_constraints().allFinite() && std::isfinite(s.objective());
}

bool mentions(const std::string& text, const char* what) {
  return text.find(what) != std::string::npos;
}

Problem box_problem(const Vec& h, const Vec& f) {
  Problem p;
  p.H = h.asDiagonal();
  p.f = f;
  p.lb = Vec::Constant(h.size(), -kInf);
  p.ub = Vec::Constant(h.size(), kInf);
  p.A = Mat::Zero(0, h.size());
  p.lbA = p.ubA = Vec();
  return p;
}

}  // namespace edges

using edges::all_finite;
using edges::box_problem;
using edges::mentions;

TEST_CASE("a tiny bound next to a huge free variable is enforced on its own scale",
          "[qp][tolerance]") {
  // H = I, x1 = 1e8 free, x2 <= 1e-4 with its unconstrained optimum at 2e-4.
  Problem p = box_problem(Vec::Ones(2), (Vec(2) << -1e8, -2e-4).finished());
  p.ub(1) = 1e-4;
  ActiveSetSolver<double> s;
  REQUIRE(s.setup(p.H, p.A) == Status::Ok);
  SECTION("as a simple bound") {
    REQUIRE(edges::run(s, p) == Status::Ok);
    CHECK(std::abs(s.x()(1) - 1e-4) <= 1e-12 * 1e-4);
    CHECK(std::abs(s.x()(0) - 1e8) <= 1e-12 * 1e8);
    CHECK(std::abs(s.multipliers_bounds()(1) - 1e-4) <= 1e-12 * 1e-4);  // z = 2e-4 - x2
    CHECK(edges::residuals(s, p).max() < 1e-12);
  }
  SECTION("as a row") {
    p.ub(1) = kInf;
    p.A = (Mat(1, 2) << 0.0, 1.0).finished();
    p.lbA = Vec::Constant(1, -kInf);
    p.ubA = Vec::Constant(1, 1e-4);
    REQUIRE(s.setup(p.H, p.A) == Status::Ok);
    REQUIRE(edges::run(s, p) == Status::Ok);
    CHECK(std::abs(s.x()(1) - 1e-4) <= 1e-12 * 1e-4);
    CHECK(edges::residuals(s, p).max() < 1e-12);
  }
  SECTION("as a lower bound, the huge variable bounded too") {
    p.f << 1e8, 2e-4;  // optimum (-1e8, -2e-4) without bounds
    p.ub(1) = kInf;
    p.lb << -5e7, -1e-4;
    REQUIRE(edges::run(s, p) == Status::Ok);
    CHECK(s.x()(0) == -5e7);
    CHECK(std::abs(s.x()(1) + 1e-4) <= 1e-12 * 1e-4);
    CHECK(edges::residuals(s, p).max() < 1e-12);
  }
}

TEST_CASE("1000 random problems with variables spanning 1e-6 to 1e8", "[qp][tolerance][kkt]") {
  int solved = 0, with_active_bound = 0, with_active_row = 0;
  double worst = 0, worst_x = 0;
  for (int t = 0; t < 1000; ++t) {
    Generator g(static_cast<std::uint32_t>(8080 + t));
    const int n = g.integer(2, 12), m = g.chance(0.1) ? 0 : g.integer(1, 2 * n);
    const Problem p = g.random(n, m, 3.0);
    // The same problem in the variables x' = sigma .* x, sigma_i = 10^U(-6, 8):
    // H' = S^-1 H S^-1, f' = S^-1 f, A' = A S^-1, bounds sigma .* bounds, x'* = sigma .* x*.
    Vec sigma(n);
    for (int i = 0; i < n; ++i) sigma(i) = std::pow(10.0, g.uniform(-6.0, 8.0));
    const Vec inv = sigma.cwiseInverse();
    Problem q = p;
    q.H = inv.asDiagonal() * p.H * inv.asDiagonal();
    q.H = (0.5 * (q.H + q.H.transpose())).eval();
    q.f = inv.cwiseProduct(p.f);
    q.A = p.A * inv.asDiagonal();
    q.lb = sigma.cwiseProduct(p.lb);
    q.ub = sigma.cwiseProduct(p.ub);
    ActiveSetSolver<double> ref, s;
    REQUIRE(ref.setup(p.H, p.A) == Status::Ok);
    REQUIRE(edges::run(ref, p) == Status::Ok);
    REQUIRE(s.setup(q.H, q.A) == Status::Ok);
    INFO("problem " << t << " n=" << n << " m=" << m);
    REQUIRE(edges::run(s, q) == Status::Ok);
    const Kkt k = edges::residuals(s, q);
    worst = std::max(worst, k.max());
    CHECK(k.max() < 1e-8);
    // The same optimal value as the unscaled problem (the value, not x: where a constraint
    // is weakly active, KKT residuals of 1e-11 leave x free to ~1e-5 while the value is
    // fixed to their order).
    const double dobj = std::abs(s.objective() - ref.objective()) / (1.0 + std::abs(ref.objective()));
    worst_x = std::max(worst_x, dobj);
    CHECK(dobj < 1e-9);
    CHECK(std::abs(s.objective() - objective(q, s.x())) <= 1e-10 * (1.0 + std::abs(ref.objective())));
    ++solved;
    bool bound = false, row = false;
    for (Eigen::Index q2 = 0; q2 < s.working_set_size(); ++q2)
      (s.working_set_index(q2) < n ? bound : row) = true;
    with_active_bound += bound;
    with_active_row += row;
  }
  INFO("worst KKT " << worst << ", worst objective difference " << worst_x);
  CHECK(solved == 1000);
  CHECK(with_active_bound > 300);  // the set has active bounds and rows
  CHECK(with_active_row > 300);
}

TEST_CASE("badly scaled definite Hessians are equilibrated and solved", "[qp][conditioning]") {
  ActiveSetSolver<double> s;
  SECTION("diag(1e-15, 1e15)") {
    const Vec h = (Vec(2) << 1e-15, 1e15).finished();
    Problem p = box_problem(h, (Vec(2) << -1e-15, 3e15).finished());  // optimum (1, -3)
    REQUIRE(s.setup(p.H, p.A) == Status::Ok);
    CHECK(s.condition_estimate() < 4.0);  // unit diagonal up to powers of two
    CHECK(mentions(s.setup_message(), "positive definite"));
    REQUIRE(edges::run(s, p) == Status::Ok);
    CHECK(s.x()(0) == Approx(1.0).epsilon(1e-14));
    CHECK(s.x()(1) == Approx(-3.0).epsilon(1e-14));
    p.lb << 2.0, -1.0;  // both bounds active
    REQUIRE(edges::run(s, p) == Status::Ok);
    CHECK(s.x()(0) == 2.0);
    CHECK(s.x()(1) == -1.0);
    CHECK(edges::residuals(s, p).max() < 1e-12);
  }
  SECTION("diag(1e308, 1e308)") {
    Problem p = box_problem(Vec::Constant(2, 1e308), Vec::Constant(2, -1e300));
    REQUIRE(s.setup(p.H, p.A) == Status::Ok);
    REQUIRE(edges::run(s, p) == Status::Ok);
    CHECK(s.x()(0) == Approx(1e-8).epsilon(1e-14));
    CHECK(s.x()(1) == Approx(1e-8).epsilon(1e-14));
    CHECK(std::isfinite(s.objective()));
  }
  SECTION("a definite but numerically singular H is not NonConvex unless refused") {
    // Q diag(1, 1e-20) Q': definite in exact arithmetic, semidefinite to working precision.
    Generator g(3);
    const Mat Q = Eigen::HouseholderQR<Mat>(g.random_matrix(3, 3)).householderQ();
    Mat H = Q * Vec((Vec(3) << 1.0, 1.0, 1e-20).finished()).asDiagonal() * Q.transpose();
    H = (0.5 * (H + H.transpose())).eval();
    ActiveSetSolver<double>::Settings no_prox;
    no_prox.proximal_epsilon = 0.0;
    CHECK(s.setup(H, Mat::Zero(0, 3), no_prox) == Status::NonConvex);
    CHECK(mentions(s.setup_message(), "ill-conditioned"));
    CHECK(mentions(s.setup_message(), "condition estimate"));
    REQUIRE(s.setup(H, Mat::Zero(0, 3)) == Status::Ok);
    CHECK(s.proximal());
  }
}

TEST_CASE("only a negative eigenvalue makes H NonConvex", "[qp][conditioning]") {
  ActiveSetSolver<double> s;
  const Mat H = (Mat(2, 2) << 1.0, 2.0, 2.0, 1.0).finished();  // eigenvalues 3, -1
  CHECK(s.setup(H, Mat::Zero(0, 2)) == Status::NonConvex);
  CHECK(mentions(s.setup_message(), "indefinite"));
  CHECK(s.setup(Vec((Vec(2) << 1.0, -1e-300).finished()).asDiagonal().toDenseMatrix(),
                Mat::Zero(0, 2)) == Status::NonConvex);
  // Indefinite with a huge spread of scales: still seen.
  const Mat H2 = (Mat(2, 2) << 1e-20, 2e-5, 2e-5, 1e10).finished();  // det < 0
  CHECK(s.setup(H2, Mat::Zero(0, 2)) == Status::NonConvex);
  CHECK(s.solve(Vec::Zero(2), Vec::Zero(2), Vec::Ones(2), Vec(), Vec()) ==
        Status::InvalidArgument);
}

TEST_CASE("never Ok with a non-finite result", "[qp][overflow]") {
  ActiveSetSolver<double> s;
  SECTION("H = 1e-150 I, f = 1e160: the optimum -1e310 overflows") {
    Problem p = box_problem(Vec::Constant(2, 1e-150), Vec::Constant(2, 1e160));
    REQUIRE(s.setup(p.H, p.A) == Status::Ok);
    const Status st = edges::run(s, p);
    CHECK(st == Status::NotConverged);
    CHECK(mentions(s.status_detail(), "overflow"));
    // Bounded, the same H and f have a finite optimum at the bounds.
    p.lb = Vec::Constant(2, -1.0);
    p.ub = Vec::Constant(2, 1.0);
    REQUIRE(edges::run(s, p) == Status::Ok);
    CHECK(s.x()(0) == Approx(-1.0).epsilon(1e-15));
    CHECK(s.x()(1) == Approx(-1.0).epsilon(1e-15));
    CHECK(all_finite(s));
    CHECK(edges::residuals(s, p).max() < 1e-12);
  }
  SECTION("extreme random data: Ok implies finite and KKT-verified") {
    int ok = 0, refused = 0;
    for (int t = 0; t < 400; ++t) {
      Generator g(static_cast<std::uint32_t>(1234 + t));
      const int n = g.integer(1, 6), m = g.integer(0, 6);
      Problem p = g.random(n, m, 2.0);
      p.H *= std::pow(10.0, g.uniform(-300.0, 300.0));
      p.f *= std::pow(10.0, g.uniform(-300.0, 300.0));
      if (g.chance(0.5)) {  // bounds as large as the data allow
        const double b = std::pow(10.0, g.uniform(0.0, 300.0));
        p.lb = p.lb.cwiseMax(-b) * b;
        p.ub = p.ub.cwiseMin(b) * b;
        p.lb = p.lb.cwiseMin(p.ub);
      }
      if (!p.H.allFinite() || !p.f.allFinite() || !p.lb.allFinite() || !p.ub.allFinite() ||
          (p.lb.array() > p.ub.array()).any())
        continue;
      ActiveSetSolver<double> s2;
      if (s2.setup(p.H, p.A) != Status::Ok) continue;
      const Status st = edges::run(s2, p);
      INFO("problem " << t);
      if (st != Status::Ok) {
        ++refused;
        continue;
      }
      ++ok;
      CHECK(all_finite(s2));
      CHECK(edges::residuals(s2, p).max() < 1e-8);
    }
    CHECK(ok > 50);  // (coverage: both outcomes occur often)
    CHECK(refused > 10);
  }
}

TEST_CASE("semidefinite H: proximal-point iterations", "[qp][semidefinite]") {
  ActiveSetSolver<double> s;
  SECTION("H = diag(1, 0) bounded by x2 <= 3") {
    Problem p = box_problem((Vec(2) << 1.0, 0.0).finished(), Vec::Constant(2, -1.0));
    p.ub(1) = 3.0;
    REQUIRE(s.setup(p.H, p.A) == Status::Ok);
    CHECK(s.proximal());
    CHECK(mentions(s.setup_message(), "proximal"));
    REQUIRE(edges::run(s, p) == Status::Ok);
    CHECK(s.x()(0) == Approx(1.0).epsilon(1e-10));
    CHECK(s.x()(1) == Approx(3.0).epsilon(1e-12));
    CHECK(s.objective() == Approx(-0.5 - 3.0).epsilon(1e-10));
    CHECK(edges::residuals(s, p).max() < 1e-9);
    // Warm: the next solve with a moved bound.
    p.ub(1) = 7.0;
    REQUIRE(edges::run(s, p) == Status::Ok);
    CHECK(s.x()(1) == Approx(7.0).epsilon(1e-12));
  }
  SECTION("H = diag(1, 0) unbounded below along x2") {
    const Problem p = box_problem((Vec(2) << 1.0, 0.0).finished(), Vec::Constant(2, -1.0));
    REQUIRE(s.setup(p.H, p.A) == Status::Ok);
    CHECK(edges::run(s, p) == Status::NotConverged);
    CHECK(mentions(s.status_detail(), "unbounded"));
    // A row that stops the ray: x1 + x2 <= 10 -> optimum x1 = 1 - y... solved.
    Problem q = p;
    q.A = (Mat(1, 2) << 1.0, 1.0).finished();
    q.lbA = Vec::Constant(1, -kInf);
    q.ubA = Vec::Constant(1, 10.0);
    REQUIRE(s.setup(q.H, q.A) == Status::Ok);
    REQUIRE(edges::run(s, q) == Status::Ok);
    // Stationarity: x1 - 1 + y = 0, -1 + y = 0  =>  y = 1, x1 = 0, x2 = 10.
    CHECK(std::abs(s.x()(0)) < 1e-9);
    CHECK(s.x()(1) == Approx(10.0).epsilon(1e-10));
    CHECK(edges::residuals(s, q).max() < 1e-9);
  }
  SECTION("H = 0: a linear program on a box") {
    Problem p = box_problem(Vec::Zero(3), (Vec(3) << 1.0, -2.0, 0.5).finished());
    p.lb = Vec::Constant(3, -1.0);
    p.ub = Vec::Constant(3, 2.0);
    REQUIRE(s.setup(p.H, p.A) == Status::Ok);
    REQUIRE(edges::run(s, p) == Status::Ok);
    CHECK(s.x() == (Vec(3) << -1.0, 2.0, -1.0).finished());
    CHECK(edges::residuals(s, p).max() < 1e-9);
  }
  SECTION("random rank-deficient H with bounded feasible sets") {
    int solved = 0;
    for (int t = 0; t < 200; ++t) {
      Generator g(static_cast<std::uint32_t>(4711 + t));
      const int n = g.integer(2, 10), m = g.integer(0, 12), r = g.integer(0, n - 1);
      Problem p = g.random(n, m, 2.0);
      const Mat B = g.random_matrix(n, r);
      p.H = B * B.transpose();
      // Every variable boxed (the generator's point x0 ~ N(0, 1) stays inside): bounded.
      p.lb = p.lb.cwiseMax(-1e3);
      p.ub = p.ub.cwiseMin(1e3);
      p.f = g.random_vector(n);
      ActiveSetSolver<double> s2;
      REQUIRE(s2.setup(p.H, p.A) == Status::Ok);
      INFO("problem " << t << " n=" << n << " rank " << r);
      const Status st = edges::run(s2, p);
      REQUIRE(st == Status::Ok);
      CHECK(edges::residuals(s2, p).max() < 1e-8);
      ++solved;
    }
    CHECK(solved == 200);
  }
}
