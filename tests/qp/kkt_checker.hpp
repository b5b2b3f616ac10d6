#pragma once

// An independent KKT checker for the QP tests. It shares no code with the solver and reads
// only the problem data (H, f, A, bounds) and the claimed answer (x, z, y); sums are taken
// in long double. Every condition is measured against its own scale, so that a small
// variable next to a huge one is judged on its own terms:
//
//   primal, bound i:   viol_i / (1 + |b_i|)                               b_i the violated bound
//   primal, row j:     viol_j / (1 + |b_j| + sum_k |A_jk x_k|)
//   stationarity, i:   |(H x + f + z + A'y)_i| / (1 + |f_i| + sum_k |H_ik x_k| + |z_i|
//                                                 + sum_j |A_ji y_j|)
//   sign, bound i:     z_i > 0 needs a finite ub_i, z_i < 0 a finite lb_i: the wrong part
//                      over (1 + max |multiplier|)
//   complementarity:   a constraint with a multiplier must be at its bound:
//                      min(|z_i| / (1 + max |multiplier|), |x_i - b_i| / (1 + |b_i|)),
//                      and for rows the same with the row's primal scale
//
// Each residual is the largest ratio over its constraints; a test compares them with its
// tolerance (e.g. 1e-8 for double). Multipliers: > 0 at the upper side, < 0 at the lower.

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>

namespace kkt_check {

struct Residuals {
  double primal = 0, stationarity = 0, sign = 0, complementarity = 0;
  bool finite = true;  ///< x, z, y all finite
  double max() const {
    if (!finite) return std::numeric_limits<double>::infinity();
    return std::max(std::max(primal, stationarity), std::max(sign, complementarity));
  }
};

using LMat = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
using LVec = Eigen::Matrix<long double, Eigen::Dynamic, 1>;

/// Residuals of (x, z, y) for min 1/2 x'Hx + f'x s.t. lb <= x <= ub, lbA <= A x <= ubA.
inline Residuals check(const Eigen::MatrixXd& H, const Eigen::VectorXd& f,
                       const Eigen::MatrixXd& A, const Eigen::VectorXd& lb,
                       const Eigen::VectorXd& ub, const Eigen::VectorXd& lbA,
                       const Eigen::VectorXd& ubA, const Eigen::VectorXd& x,
                       const Eigen::VectorXd& z, const Eigen::VectorXd& y) {
  Residuals r;
  const Eigen::Index n = H.rows(), m = A.rows();
  r.finite = x.allFinite() && z.allFinite() && (m == 0 || y.allFinite());
  if (!r.finite) return r;
  const LMat Hl = H.cast<long double>(), Al = A.cast<long double>();
  const LVec xl = x.cast<long double>(), zl = z.cast<long double>();
  const LVec yl = m > 0 ? LVec(y.cast<long double>()) : LVec::Zero(0);
  long double mult_max = 0;
  for (Eigen::Index i = 0; i < n; ++i) mult_max = std::max(mult_max, std::abs(zl(i)));
  for (Eigen::Index j = 0; j < m; ++j) mult_max = std::max(mult_max, std::abs(yl(j)));
  const long double mult_scale = 1 + mult_max;

  // Stationarity, component by component.
  for (Eigen::Index i = 0; i < n; ++i) {
    long double s = static_cast<long double>(f(i)) + zl(i);
    long double scale = 1 + std::abs(static_cast<long double>(f(i))) + std::abs(zl(i));
    for (Eigen::Index k = 0; k < n; ++k) {
      s += Hl(i, k) * xl(k);
      scale += std::abs(Hl(i, k) * xl(k));
    }
    for (Eigen::Index j = 0; j < m; ++j) {
      s += Al(j, i) * yl(j);
      scale += std::abs(Al(j, i) * yl(j));
    }
    r.stationarity = std::max(r.stationarity, static_cast<double>(std::abs(s) / scale));
  }

  // One constraint: value v with primal scale `mag` (0 for a bound, sum |a_jk x_k| for a
  // row), bounds lo/hi and multiplier w.
  const auto one = [&](long double v, long double mag, double lo, double hi, long double w) {
    const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
    const long double L = static_cast<long double>(lo), U = static_cast<long double>(hi);
    if (has_hi && v > U)
      r.primal = std::max(r.primal, static_cast<double>((v - U) / (1 + std::abs(U) + mag)));
    if (has_lo && v < L)
      r.primal = std::max(r.primal, static_cast<double>((L - v) / (1 + std::abs(L) + mag)));
    if (w > 0 && !has_hi) r.sign = std::max(r.sign, static_cast<double>(w / mult_scale));
    if (w < 0 && !has_lo) r.sign = std::max(r.sign, static_cast<double>(-w / mult_scale));
    if (w > 0 && has_hi) {
      const long double gap = std::abs(v - U) / (1 + std::abs(U) + mag);
      r.complementarity =
          std::max(r.complementarity, static_cast<double>(std::min(w / mult_scale, gap)));
    }
    if (w < 0 && has_lo) {
      const long double gap = std::abs(v - L) / (1 + std::abs(L) + mag);
      r.complementarity =
          std::max(r.complementarity, static_cast<double>(std::min(-w / mult_scale, gap)));
    }
  };
  for (Eigen::Index i = 0; i < n; ++i) one(xl(i), 0, lb(i), ub(i), zl(i));
  for (Eigen::Index j = 0; j < m; ++j) {
    long double v = 0, mag = 0;
    for (Eigen::Index k = 0; k < n; ++k) {
      v += Al(j, k) * xl(k);
      mag += std::abs(Al(j, k) * xl(k));
    }
    one(v, mag, lbA(j), ubA(j), yl(j));
  }
  return r;
}

}  // namespace kkt_check
