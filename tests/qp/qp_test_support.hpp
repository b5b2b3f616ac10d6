#pragma once

// Independent checks for the QP tests: a problem container, a seeded generator and the KKT
// residuals computed from the original data (H, f, A, bounds), never from solver internals
// (by the independent checker of kkt_checker.hpp).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "kkt_checker.hpp"

namespace qp_test {

using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Problem {
  Mat H, A;
  Vec f, lb, ub, lbA, ubA;
  int n() const { return static_cast<int>(H.rows()); }
  int m() const { return static_cast<int>(A.rows()); }
};

/// KKT residuals of (x, multipliers) for `p` by the independent checker (kkt_checker.hpp:
/// each condition on its own scale); multipliers > 0 at the upper side. Non-finite: +inf.
struct Kkt {
  double stationarity = 0, primal = 0, dual = 0, complementarity = 0;
  bool finite = true;
  double max() const {
    if (!finite) return kInf;
    return std::max(std::max(stationarity, primal), std::max(dual, complementarity));
  }
};

inline Kkt kkt(const Problem& p, const Vec& x, const Vec& yb, const Vec& ya) {
  const kkt_check::Residuals r = kkt_check::check(p.H, p.f, p.A, p.lb, p.ub, p.lbA, p.ubA, x, yb, ya);
  Kkt k;
  k.stationarity = r.stationarity;
  k.primal = r.primal;
  k.dual = r.sign;
  k.complementarity = r.complementarity;
  k.finite = r.finite;
  return k;
}

inline double objective(const Problem& p, const Vec& x) {
  return 0.5 * x.dot(p.H * x) + p.f.dot(x);
}

/// Seeded random problems. Feasible by construction (bounds placed around a point x0), with
/// mixed one/two-sided, infinite, equality bounds and duplicated/parallel rows.
class Generator {
 public:
  explicit Generator(std::uint32_t seed) : rng_(seed) {}

  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  double normal() { return std::normal_distribution<double>(0.0, 1.0)(rng_); }
  int integer(int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng_); }
  bool chance(double p) { return uniform(0, 1) < p; }

  Mat random_matrix(int r, int c) {
    Mat M(r, c);
    for (int j = 0; j < c; ++j)
      for (int i = 0; i < r; ++i) M(i, j) = normal();
    return M;
  }

  /// SPD matrix with condition number `cond` (eigenvalues log-spaced in [1/cond, 1] * scale).
  Mat spd(int n, double cond, double scale = 1.0) {
    const Mat Q = Eigen::HouseholderQR<Mat>(random_matrix(n, n)).householderQ();
    Vec e(n);
    for (int i = 0; i < n; ++i)
      e(i) = scale * std::pow(cond, -(n == 1 ? 0.0 : double(i) / double(n - 1)));
    Mat H = Q * e.asDiagonal() * Q.transpose();
    return 0.5 * (H + H.transpose());
  }

  /// Bounds around `val` with the given kinds: 0 two-sided, 1 lower only, 2 upper only,
  /// 3 free, 4 equality.
  void bounds(double val, double& lo, double& hi) {
    const int kind = pick_kind();
    const double a = uniform(0.0, 1.0) * spread_, b = uniform(0.0, 1.0) * spread_;
    lo = val - a;
    hi = val + b;
    if (kind == 1) hi = kInf;
    if (kind == 2) lo = -kInf;
    if (kind == 3) lo = -kInf, hi = kInf;
    if (kind == 4) lo = hi = val;
  }

  Problem random(int n, int m, double max_log10_cond = 4.0) {
    Problem p;
    p.H = spd(n, std::pow(10.0, uniform(0.0, max_log10_cond)), std::pow(10.0, uniform(-1.0, 1.0)));
    p.A = random_matrix(m, n);
    spread_ = std::pow(10.0, uniform(-2.0, 0.5));
    eq_prob_ = chance(0.5) ? 0.0 : uniform(0.0, 0.3);
    // Degenerate structure: duplicated, scaled (parallel) rows.
    for (int j = 1; j < m; ++j) {
      if (chance(0.08))
        p.A.row(j) = p.A.row(integer(0, j - 1)) * (chance(0.5) ? 1.0 : uniform(0.2, 5.0));
    }
    const Vec x0 = random_vector(n);
    p.lb.resize(n);
    p.ub.resize(n);
    for (int i = 0; i < n; ++i) bounds(x0(i), p.lb(i), p.ub(i));
    const Vec Ax0 = p.A * x0;
    p.lbA.resize(m);
    p.ubA.resize(m);
    for (int j = 0; j < m; ++j) bounds(Ax0(j), p.lbA(j), p.ubA(j));
    // Unconstrained minimiser far away (many active constraints) or close (few).
    const Vec xt = x0 + std::pow(10.0, uniform(-2.0, 1.5)) * random_vector(n);
    p.f = -(p.H * xt);
    return p;
  }

  Vec random_vector(int n) {
    Vec v(n);
    for (int i = 0; i < n; ++i) v(i) = normal();
    return v;
  }

 private:
  int pick_kind() {
    if (chance(eq_prob_)) return 4;
    const double u = uniform(0, 1);
    return u < 0.5 ? 0 : u < 0.7 ? 1 : u < 0.9 ? 2 : 3;
  }
  std::mt19937 rng_;
  double spread_ = 1.0;
  double eq_prob_ = 0.0;
};

}  // namespace qp_test

namespace qp_test {

/// Reference optimum of a tiny problem by enumerating every active set (each constraint free,
/// at its lower or at its upper side; equalities always active) and solving the KKT system of
/// each; the optimum is the KKT point that is primal feasible with correctly signed
/// multipliers. Returns false when no active set qualifies (infeasible).
inline bool brute_force(const Problem& p, Vec& x_best, double& obj_best) {
  const int n = p.n(), m = p.m(), R = n + m;
  Mat C(R, n);
  C.topRows(n).setIdentity();
  if (m > 0) C.bottomRows(m) = p.A;
  Vec lo(R), hi(R);
  lo << p.lb, p.lbA;
  hi << p.ub, p.ubA;
  long combos = 1;
  for (int r = 0; r < R; ++r) combos *= 3;
  bool found = false;
  obj_best = kInf;
  for (long c = 0; c < combos; ++c) {
    long code = c;
    std::vector<int> act, side;
    bool skip = false;
    for (int r = 0; r < R; ++r) {
      const int s = static_cast<int>(code % 3);
      code /= 3;
      const bool eq = lo(r) == hi(r);
      // An equality is active (state 1) or left to the feasibility check (state 0, so that
      // duplicated equalities need not all enter the KKT system); sides must be finite.
      if ((eq && s == 2) || (s == 1 && !std::isfinite(lo(r))) ||
          (s == 2 && !std::isfinite(hi(r)))) {
        skip = true;
        break;
      }
      if (s != 0) {
        act.push_back(r);
        side.push_back(s);
      }
    }
    if (skip) continue;
    const int k = static_cast<int>(act.size());
    if (k > n) continue;
    Mat K = Mat::Zero(n + k, n + k);
    Vec rhs(n + k);
    K.topLeftCorner(n, n) = p.H;
    rhs.head(n) = -p.f;
    for (int i = 0; i < k; ++i) {
      K.block(n + i, 0, 1, n) = C.row(act[static_cast<std::size_t>(i)]);
      K.block(0, n + i, n, 1) = C.row(act[static_cast<std::size_t>(i)]).transpose();
      rhs(n + i) = side[static_cast<std::size_t>(i)] == 1 ? lo(act[static_cast<std::size_t>(i)])
                                                          : hi(act[static_cast<std::size_t>(i)]);
    }
    Eigen::FullPivLU<Mat> lu(K);
    if (lu.rank() < n + k) continue;
    const Vec sol = lu.solve(rhs);
    const Vec x = sol.head(n);
    const Vec y = sol.tail(k);
    const Vec Cx = C * x;
    bool ok = true;
    for (int r = 0; r < R && ok; ++r) {
      const double tol = 1e-9 * (1.0 + std::abs(Cx(r)));
      ok = Cx(r) >= lo(r) - tol && Cx(r) <= hi(r) + tol;
    }
    for (int i = 0; i < k && ok; ++i) {
      if (lo(act[static_cast<std::size_t>(i)]) == hi(act[static_cast<std::size_t>(i)])) continue;
      ok = side[static_cast<std::size_t>(i)] == 2 ? y(i) >= -1e-9 : y(i) <= 1e-9;
    }
    if (!ok) continue;
    const double obj = objective(p, x);
    if (obj < obj_best) {
      obj_best = obj;
      x_best = x;
      found = true;
    }
  }
  return found;
}

}  // namespace qp_test
