#pragma once

/// \file
/// Steady-state Kalman gain (LQE) by duality with the DARE (thesis §8.2, eq 8.18).
///
/// Model: x(k+1) = A x(k) + B u(k) + w(k),  y(k) = C x(k) + v(k),  cov(w) = Qn, cov(v) = Rn.
/// P, the steady a-priori error covariance, solves P = A P A' - A P C'(C P C' + Rn)^-1 C P A' + Qn
/// (the DARE of the dual pair (A', C')). Then
///   filter gain     L_filter = P C'(C P C' + Rn)^-1   xhat(k|k) = xhat(k|k-1) + L_filter e(k)
///   predictor gain  L = A L_filter                   xhat(k+1) = A xhat + B u + L e(k)
/// with e(k) = y(k) - C xhat(k|k-1). Only detectability of (A, C) is needed.

#include "tiltctl/control/lqr.hpp"

namespace tiltctl {

/// Observer design product (steady-state Kalman gains).
template <class Scalar = double, int Nx = Eigen::Dynamic, int Ny = Eigen::Dynamic>
struct ObserverGains {
  Matrix<Scalar, Nx, Ny> L =
      detail::unset<Matrix<Scalar, Nx, Ny>>();  ///< (Nx×Ny) predictor gain (thesis eq 8.18)
  Matrix<Scalar, Nx, Ny> L_filter =
      detail::unset<Matrix<Scalar, Nx, Ny>>();  ///< (Nx×Ny) filter (measurement-update) gain
  Matrix<Scalar, Nx, Nx> P =
      detail::unset<Matrix<Scalar, Nx, Nx>>();  ///< (Nx×Nx) steady a-priori error covariance
  Eigen::Matrix<std::complex<Scalar>, Nx, 1> observer_poles =
      detail::unset<Eigen::Matrix<std::complex<Scalar>, Nx, 1>>();  ///< eig(A - L C), |.| < 1
  Scalar residual{0};                                               ///< relative DARE residual
};

/// Steady-state Kalman gains for x+ = A x + B u + w, y = C x + v.
///
/// \param A (Nx×Nx), \param C (Ny×Nx), \param Qn (Nx×Nx) process-noise covariance ⪰ 0,
/// \param Rn (Ny×Ny) measurement-noise covariance ≻ 0.
/// \return L (predictor), L_filter, P and eig(A − LC).
///   `NotDetectable` when a mode with |λ| ≥ 1 is invisible in y; `NotStabilizable` when Qn does
///   not excite a mode on the unit circle (the error would not converge there);
///   `InvalidArgument` for sizes, non-finite entries, Qn not ⪰ 0, Rn not ≻ 0.
/// \note Design time. Same as Octave `dlqe`/`kalman` steady state.
template <class DerivedA, class DerivedC, class DerivedQ, class DerivedR>
Result<ObserverGains<typename DerivedA::Scalar, DerivedA::RowsAtCompileTime,
                     DerivedC::RowsAtCompileTime>>
design_lqe(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedC>& C,
           const Eigen::MatrixBase<DerivedQ>& Qn, const Eigen::MatrixBase<DerivedR>& Rn,
           const DareSettings<typename DerivedA::Scalar>& settings = {}) {
  using Scalar = typename DerivedA::Scalar;
  constexpr int Nx = DerivedA::RowsAtCompileTime, Ny = DerivedC::RowsAtCompileTime;
  using Out = ObserverGains<Scalar, Nx, Ny>;
  using W = detail::DesignScalar<Scalar>;
  const MatrixX<Scalar> At = A.transpose(), Ct = C.transpose(), Q = Qn, R = Rn;
  if (A.rows() != A.cols()) {
    return Result<Out>::failure(
        Status::InvalidArgument,
        detail::format("design_lqe: A is %ldx%ld but must be square", static_cast<long>(A.rows()),
                       static_cast<long>(A.cols())));
  }
  if (C.cols() != A.rows()) {
    return Result<Out>::failure(
        Status::InvalidArgument,
        detail::format("design_lqe: C is %ldx%ld but must have %ld columns (one per state)",
                       static_cast<long>(C.rows()), static_cast<long>(C.cols()),
                       static_cast<long>(A.rows())));
  }
  if (C.rows() == 0) {
    return Result<Out>::failure(
        Status::InvalidArgument,
        "design_lqe: C has no rows: the observer needs at least one output");
  }
  // Finiteness before transposing, so that messages quote the user's own indices.
  std::string e = detail::check_finite("A", A);
  if (e.empty()) e = detail::check_finite("C", C);
  if (!e.empty()) return Result<Out>::failure(Status::InvalidArgument, "design_lqe: " + e);
  e = detail::check_dare_arguments(MatrixX<Scalar>(At), MatrixX<Scalar>(Ct), Q, R,
                                   MatrixX<Scalar>(), detail::DareNames{"A", "C'", "Qn", "Rn"});
  if (!e.empty()) return Result<Out>::failure(Status::InvalidArgument, "design_lqe: " + e);
  const auto c = detail::solve_and_certify<Scalar>(
      detail::dare_data<Scalar, W>(At, Ct, Q, R, MatrixX<Scalar>()), settings);
  const std::complex<double> mode(static_cast<double>(c.outcome.mode.real()),
                                  static_cast<double>(c.outcome.mode.imag()));
  switch (c.outcome.failure) {
    case detail::DareFailure::Stabilizability:
      return Result<Out>::failure(Status::NotDetectable,
                                  "design_lqe: (A,C) not detectable: eigenvalue " +
                                      detail::describe_mode(mode) +
                                      " of A (|lambda| >= 1) is unobservable from y = C x");
    case detail::DareFailure::Detectability:
      return Result<Out>::failure(
          Status::NotStabilizable,
          "design_lqe: eigenvalue " + detail::describe_mode(mode) +
              " of A lies on the unit circle and the process noise Qn does not excite it: the "
              "estimation error of that mode would not converge; give it process noise");
    case detail::DareFailure::Numerical:
      return Result<Out>::failure(Status::NotConverged, "design_lqe: " + c.outcome.detail);
    case detail::DareFailure::None:
      break;
  }
  if (!c.message.empty()) {
    return Result<Out>::failure(Status::NotConverged, "design_lqe: " + c.message);
  }
  const detail::DareWork<W>& w = c.work;
  // w.K = (Rn + C P C')^-1 C P A'  =>  L = w.K'.  L_filter = P C'(C P C' + Rn)^-1.
  const MatrixX<W> Cw = C.template cast<W>();
  const MatrixX<W> S = R.template cast<W>() + Cw * w.P * Cw.transpose();
  const MatrixX<W> Lf = S.ldlt().solve(Cw * w.P).transpose();
  Out g;
  g.P = w.P.template cast<Scalar>();
  g.L = w.K.transpose().template cast<Scalar>();
  g.L_filter = Lf.template cast<Scalar>();
  g.residual = static_cast<Scalar>(c.returned.residual);
  const MatrixX<Scalar> Aobs = MatrixX<Scalar>(A) - MatrixX<Scalar>(g.L) * MatrixX<Scalar>(C);
  g.observer_poles = detail::eigenvalues_of<Scalar, Nx>(Aobs);
  return g;
}

}  // namespace tiltctl
