#pragma once

/// \file
/// Design-time analysis of the QP Hessian: the diagonal equilibration D H D and the
/// classification of the equilibrated H by its spectrum (definite, semidefinite to working
/// precision, indefinite).
///
/// Equilibration is the symmetric diagonal (Jacobi) scaling that gives D H D a unit diagonal,
/// which is within a factor n of the best diagonal scaling of an SPD matrix (van der Sluis,
/// "Condition numbers and equilibration of matrices", Numer. Math. 14, 1969). Each d_i is
/// rounded to a power of two, so that the scaling of H, A, f, the bounds and x is exact (no
/// rounding, only the exponent moves): the scaled problem is the same problem in other units.

#include <cmath>
#include <limits>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "tiltctl/core/types.hpp"

namespace tiltctl::qp::detail {

/// The power of two nearest 1/sqrt(h) (within a factor sqrt 2): 2^-floor(log2(h)/2), so that
/// d^2 h lies in [1, 4). h > 0 and finite.
template <class Scalar>
Scalar jacobi_factor(Scalar h) noexcept {
  const int e = std::ilogb(h);
  const int half = e >= 0 ? e / 2 : -((-e + 1) / 2);  // floor(e / 2)
  return std::ldexp(Scalar(1), -half);
}

/// Diagonal scaling of variable i: jacobi_factor(H_ii) for H_ii > 0, 1 for H_ii = 0 (no
/// curvature, no unit to choose; such an H is at best semidefinite). Returns false (and leaves d unset) when some H_ii < 0:
/// then H has a negative eigenvalue. Sets `identity` when the scaling is skipped: every
/// diagonal entry within [2^-100, 2^100] and the largest at most 2^10 times the smallest
/// (such an H gains at most a factor 2^10 in condition from the scaling, and nothing in it
/// can overflow), so that a well-scaled problem pays nothing for it at run time.
template <class Scalar, int Nv>
bool jacobi_scaling(const Matrix<Scalar, Nv, Nv>& H, Vector<Scalar, Nv>& d, bool& identity) {
  const Eigen::Index n = H.rows();
  d.setOnes(n);
  Scalar lo = std::numeric_limits<Scalar>::infinity(), hi = Scalar(0);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Scalar h = H(i, i);
    if (h < Scalar(0)) return false;
    if (h == Scalar(0)) continue;
    lo = std::min(lo, h);
    hi = std::max(hi, h);
    d(i) = jacobi_factor(h);
  }
  const Scalar big = std::ldexp(Scalar(1), 100), small = std::ldexp(Scalar(1), -100);
  identity = hi == Scalar(0) || (lo >= small && hi <= big && hi <= Scalar(1024) * lo);
  if (identity) d.setOnes(n);
  return true;
}

/// Extreme eigenvalues of a symmetric matrix and what they say about it.
template <class Scalar>
struct Spectrum {
  Scalar lambda_min = Scalar(0);  ///< smallest eigenvalue
  Scalar lambda_max = Scalar(0);  ///< largest eigenvalue
  /// Eigenvalues within this distance of 0 are zero to working precision: n eps lambda_max
  /// (the backward error of the symmetric eigensolver and of a Cholesky factorisation).
  Scalar zero_tolerance = Scalar(0);
  bool definite() const noexcept { return lambda_min > zero_tolerance; }
  bool indefinite() const noexcept { return lambda_min < -zero_tolerance; }
  /// lambda_max / lambda_min (2-norm condition number); +inf unless definite().
  Scalar condition() const noexcept {
    return definite() ? lambda_max / lambda_min : std::numeric_limits<Scalar>::infinity();
  }
};

/// Design time: the spectrum of the symmetric matrix S (finite, entries of moderate size:
/// an equilibrated H). O(n^3); may allocate (Dynamic sizes).
template <class Scalar, int Nv>
Spectrum<Scalar> spectrum(const Matrix<Scalar, Nv, Nv>& S) {
  Spectrum<Scalar> s;
  Eigen::SelfAdjointEigenSolver<Matrix<Scalar, Nv, Nv>> es(S, Eigen::EigenvaluesOnly);
  if (es.info() != Eigen::Success) {
    s.lambda_min = -std::numeric_limits<Scalar>::infinity();
    return s;
  }
  const auto& ev = es.eigenvalues();  // ascending
  s.lambda_min = ev(0);
  s.lambda_max = ev(ev.size() - 1);
  s.zero_tolerance = Scalar(S.rows()) * std::numeric_limits<Scalar>::epsilon() *
                     std::max(std::abs(s.lambda_max), std::abs(s.lambda_min));
  return s;
}

}  // namespace tiltctl::qp::detail
