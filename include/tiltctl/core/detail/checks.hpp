#pragma once

/// \file
/// Argument checks shared by the design-time functions. Each returns an empty string when the
/// argument is fine and otherwise a sentence naming the argument and what is wrong with it.

#include <cmath>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"

namespace tiltctl::detail {

template <class Derived>
std::string check_finite(const char* name, const Eigen::MatrixBase<Derived>& M) {
  for (Eigen::Index j = 0; j < M.cols(); ++j) {
    for (Eigen::Index i = 0; i < M.rows(); ++i) {
      if (!std::isfinite(static_cast<double>(M(i, j)))) {
        return format("%s(%ld,%ld) is %s; every entry must be finite", name, static_cast<long>(i),
                      static_cast<long>(j),
                      std::isnan(static_cast<double>(M(i, j))) ? "NaN" : "inf");
      }
    }
  }
  return {};
}

template <class Derived>
std::string check_size(const char* name, const Eigen::MatrixBase<Derived>& M, Eigen::Index rows,
                       Eigen::Index cols, const char* why) {
  if (M.rows() != rows || M.cols() != cols) {
    return format("%s is %ldx%ld but must be %ldx%ld (%s)", name, static_cast<long>(M.rows()),
                  static_cast<long>(M.cols()), static_cast<long>(rows), static_cast<long>(cols),
                  why);
  }
  return {};
}

/// Relative symmetry defect ||M - M'||_max / max(1, ||M||_max).
template <class Derived>
double symmetry_defect(const Eigen::MatrixBase<Derived>& M) {
  const double scale = std::max(1.0, static_cast<double>(M.cwiseAbs().maxCoeff()));
  return static_cast<double>((M - M.transpose()).cwiseAbs().maxCoeff()) / scale;
}

/// Smallest eigenvalue of the symmetric part of M.
template <class Scalar>
Scalar min_symmetric_eigenvalue(const MatrixX<Scalar>& M) {
  if (M.size() == 0) return Scalar(0);
  const MatrixX<Scalar> S = Scalar(0.5) * (M + M.transpose());
  Eigen::SelfAdjointEigenSolver<MatrixX<Scalar>> es(S, Eigen::EigenvaluesOnly);
  return es.eigenvalues().minCoeff();
}

/// S M S with S = diag(|M_ii|)^-1/2 rounded to powers of two (exact; 1 where M_ii = 0).
template <class Scalar>
MatrixX<Scalar> jacobi_scaled(const MatrixX<Scalar>& M) {
  MatrixX<Scalar> Ms = M;
  for (Eigen::Index i = 0; i < std::min(M.rows(), M.cols()); ++i) {
    const double mii = std::abs(static_cast<double>(M(i, i)));
    if (!(mii > 0.0) || !std::isfinite(mii)) continue;
    const Scalar f = std::ldexp(Scalar(1), -static_cast<int>(std::round(0.5 * std::log2(mii))));
    Ms.row(i) *= f;
    Ms.col(i) *= f;
  }
  return Ms;
}

/// A weight: square, finite, symmetric; positive definite when `definite`, else semidefinite.
template <class Scalar>
std::string check_weight(const char* name, const MatrixX<Scalar>& M, Eigen::Index n,
                         bool definite) {
  std::string e = check_size(
      name, M, n, n, definite ? "a positive definite weight" : "a positive semidefinite weight");
  if (!e.empty()) return e;
  e = check_finite(name, M);
  if (!e.empty()) return e;
  const double tol = 100.0 * static_cast<double>(Eigen::NumTraits<Scalar>::epsilon());
  if (symmetry_defect(M) > tol) {
    return format("%s is not symmetric (relative defect %.3g)", name, symmetry_defect(M));
  }
  if (n == 0) return {};
  // Decide on the Jacobi-scaled matrix S M S (S = diag(M_ii)^-1/2 by powers of two, exact):
  // definiteness does not depend on the units of the weighted quantities, a test relative to
  // the largest entry does (R = diag(1e12, 1e-12) is as definite as the identity).
  const MatrixX<Scalar> Ms = jacobi_scaled(M);
  const double lmin = static_cast<double>(min_symmetric_eigenvalue(M));
  const double lmin_s = static_cast<double>(min_symmetric_eigenvalue(Ms));
  const double scale = std::max(1e-300, static_cast<double>(Ms.cwiseAbs().maxCoeff()));
  if (definite && !(lmin_s > tol * scale)) {
    return format("%s is not positive definite (smallest eigenvalue %.6g)", name, lmin);
  }
  if (!definite && lmin_s < -tol * scale) {
    return format("%s is not positive semidefinite (smallest eigenvalue %.6g)", name, lmin);
  }
  return {};
}

/// Converts any Eigen expression to the dynamic matrix design code works in.
template <class Derived>
MatrixX<typename Derived::Scalar> to_dynamic(const Eigen::MatrixBase<Derived>& M) {
  return MatrixX<typename Derived::Scalar>(M);
}

}  // namespace tiltctl::detail
