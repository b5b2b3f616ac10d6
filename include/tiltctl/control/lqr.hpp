#pragma once

/// \file
/// Discrete linear-quadratic regulator design (thesis §7.2, eq 7.15): u = -K x minimising
/// sum x'Qx + u'Ru subject to x(k+1) = A x(k) + B u(k).

#include <algorithm>
#include <complex>
#include <vector>

#include <Eigen/Eigenvalues>

#include "tiltctl/control/dare.hpp"

namespace tiltctl {

/// LQR design product: the gain, the Riccati solution and where the closed loop ends up.
template <class Scalar = double, int Nx = Eigen::Dynamic, int Nu = Eigen::Dynamic>
struct LqrGains {
  Matrix<Scalar, Nu, Nx> K =
      detail::unset<Matrix<Scalar, Nu, Nx>>();  ///< (Nu×Nx) state feedback, u = -K x
  Matrix<Scalar, Nx, Nx> P =
      detail::unset<Matrix<Scalar, Nx, Nx>>();  ///< (Nx×Nx) stabilizing DARE solution (cost-to-go
                                                ///< x'Px)
  Eigen::Matrix<std::complex<Scalar>, Nx, 1> closed_loop_poles =
      detail::unset<Eigen::Matrix<std::complex<Scalar>, Nx, 1>>();  ///< eig(A - BK), |.| < 1
  Scalar residual{0};    ///< relative DARE residual of P (see DareSolution)
  Scalar correction{0};  ///< relative Newton correction of P (see DareSolution)
};

namespace detail {
/// Eigenvalues of a real square matrix as complex numbers, ordered by decreasing modulus.
template <class Scalar, int N = Eigen::Dynamic>
Eigen::Matrix<std::complex<Scalar>, N, 1> eigenvalues_of(const MatrixX<Scalar>& M) {
  using W = DesignScalar<Scalar>;
  Eigen::Matrix<std::complex<Scalar>, N, 1> out(M.rows());
  if (M.rows() == 0) return out;
  const ComplexVectorX<W> all = balanced_eigenvalues<W>(M.template cast<W>());
  std::vector<std::complex<W>> ev(all.data(), all.data() + all.size());
  std::sort(ev.begin(), ev.end(), [](const std::complex<W>& a, const std::complex<W>& b) {
    if (std::abs(a) != std::abs(b)) return std::abs(a) > std::abs(b);
    if (a.real() != b.real()) return a.real() > b.real();
    return a.imag() > b.imag();
  });
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    out(i) = std::complex<Scalar>(static_cast<Scalar>(ev[static_cast<std::size_t>(i)].real()),
                                  static_cast<Scalar>(ev[static_cast<std::size_t>(i)].imag()));
  }
  return out;
}
}  // namespace detail

namespace detail {
/// The LQR product of a solved DARE.
template <class Out, class Dare, class DA, class DB>
Result<Out> lqr_from_dare(const Dare& dare, const Eigen::MatrixBase<DA>& A,
                          const Eigen::MatrixBase<DB>& B) {
  using Scalar = typename DA::Scalar;
  if (!dare.ok()) return relabel_failure<Out>(dare, "solve_dare", "design_lqr");
  Out g;
  g.K = dare.value().K;
  g.P = dare.value().P;
  g.residual = dare.value().residual;
  g.correction = dare.value().correction;
  const MatrixX<Scalar> Acl = MatrixX<Scalar>(A) - MatrixX<Scalar>(B) * MatrixX<Scalar>(g.K);
  g.closed_loop_poles = eigenvalues_of<Scalar, DA::RowsAtCompileTime>(Acl);
  return g;
}
}  // namespace detail

/// Discrete LQR: K = (R + B'PB)^-1 B'PA with P the stabilizing DARE solution.
///
/// \param A (Nx×Nx), \param B (Nx×Nu), \param Q (Nx×Nx) ⪰ 0, \param R (Nu×Nu) ≻ 0.
/// \return K, P and eig(A − BK); the statuses of `solve_dare`.
/// \note Design time. Same as MATLAB/Octave `dlqr(A, B, Q, R)`.
template <class DerivedA, class DerivedB, class DerivedQ, class DerivedR>
Result<
    LqrGains<typename DerivedA::Scalar, DerivedA::RowsAtCompileTime, DerivedB::ColsAtCompileTime>>
design_lqr(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedB>& B,
           const Eigen::MatrixBase<DerivedQ>& Q, const Eigen::MatrixBase<DerivedR>& R,
           const DareSettings<typename DerivedA::Scalar>& settings = {}) {
  using Out =
      LqrGains<typename DerivedA::Scalar, DerivedA::RowsAtCompileTime, DerivedB::ColsAtCompileTime>;
  return detail::lqr_from_dare<Out>(solve_dare(A, B, Q, R, settings), A, B);
}

/// Discrete LQR with a cross term S (Nx×Nu): minimises sum x'Qx + u'Ru + 2x'Su;
/// K = (R + B'PB)^-1 (B'PA + S'). Same as MATLAB/Octave `dlqr(A, B, Q, R, N)` with N = S.
/// \return as the 4-argument form; `InvalidArgument` also when [Q S; S' R] is not ⪰ 0.
template <class DerivedA, class DerivedB, class DerivedQ, class DerivedR, class DerivedS>
Result<
    LqrGains<typename DerivedA::Scalar, DerivedA::RowsAtCompileTime, DerivedB::ColsAtCompileTime>>
design_lqr(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedB>& B,
           const Eigen::MatrixBase<DerivedQ>& Q, const Eigen::MatrixBase<DerivedR>& R,
           const Eigen::MatrixBase<DerivedS>& S,
           const DareSettings<typename DerivedA::Scalar>& settings = {}) {
  using Out =
      LqrGains<typename DerivedA::Scalar, DerivedA::RowsAtCompileTime, DerivedB::ColsAtCompileTime>;
  return detail::lqr_from_dare<Out>(solve_dare(A, B, Q, R, S, settings), A, B);
}

}  // namespace tiltctl
