#pragma once

/// \file
/// Zero-order-hold discretisation of a continuous LTI model.

#include <cmath>
#include <type_traits>

#include <Eigen/Core>
#include <unsupported/Eigen/MatrixFunctions>

#include "tiltctl/core/detail/balance.hpp"
#include "tiltctl/core/detail/checks.hpp"
#include "tiltctl/core/result.hpp"
#include "tiltctl/core/state_space.hpp"

namespace tiltctl {

namespace detail {
/// Scalar in which design-time numerics run: at least double, so that a float design (for a
/// float run-time target) is as accurate as the stored float can hold.
template <class Scalar>
using DesignScalar = std::conditional_t<(sizeof(Scalar) < sizeof(double)), double, Scalar>;

template <class Scalar>
Result<DiscreteModel<Scalar>> c2d_zoh_dynamic(const MatrixX<Scalar>& A, const MatrixX<Scalar>& B,
                                              Scalar Ts) {
  using W = DesignScalar<Scalar>;
  using R = Result<DiscreteModel<Scalar>>;
  std::string e;
  if (A.rows() != A.cols()) {
    return R::failure(Status::InvalidArgument,
                      format("c2d_zoh: A is %ldx%ld but must be square",
                             static_cast<long>(A.rows()), static_cast<long>(A.cols())));
  }
  const Eigen::Index n = A.rows(), m = B.cols();
  if (!(e = check_size("B", B, n, m, "one row per state of A")).empty() ||
      !(e = check_finite("A", A)).empty() || !(e = check_finite("B", B)).empty()) {
    return R::failure(Status::InvalidArgument, "c2d_zoh: " + e);
  }
  if (!(std::isfinite(static_cast<double>(Ts)) && Ts > Scalar(0))) {
    return R::failure(Status::InvalidArgument,
                      format("c2d_zoh: Ts = %g s, but the sample time must be finite and > 0",
                             static_cast<double>(Ts)));
  }
  // [Ad Bd; 0 I] = exp([A B; 0 0] Ts)   (Van Loan's block exponential; Eigen's Padé with
  // scaling and squaring, Higham 2005)
  MatrixX<W> M = MatrixX<W>::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = A.template cast<W>() * W(Ts);
  M.topRightCorner(n, m) = B.template cast<W>() * W(Ts);
  // Balanced first (powers of two, exact: exp(D^-1 M D) = D^-1 exp(M) D): the scaling and
  // squaring chooses its steps by the norm, which a change of units of x or u would inflate.
  const Balance<W> bal = balance_pair<W>(M, MatrixX<W>(n + m, 0));
  const MatrixX<W> Mb = bal.d.cwiseInverse().asDiagonal() * M * bal.d.asDiagonal();
  const MatrixX<W> E =
      bal.d.asDiagonal() * MatrixX<W>(Mb.exp()) * bal.d.cwiseInverse().asDiagonal();
  if (!E.allFinite()) {
    return R::failure(Status::NotConverged,
                      "c2d_zoh: the matrix exponential overflowed; reduce Ts or rescale A");
  }
  DiscreteModel<Scalar> d;
  d.A = E.topLeftCorner(n, n).template cast<Scalar>();
  d.B = E.topRightCorner(n, m).template cast<Scalar>();
  d.Ts = Ts;
  return d;
}
}  // namespace detail

/// Zero-order-hold discretisation:  [Ad Bd; 0 I] = exp([A B; 0 0]·Ts).
///
/// \param A  (Nx×Nx) continuous state matrix
/// \param B  (Nx×Nu) continuous input matrix
/// \param Ts sample time [s], > 0
/// \return the discrete model {Ad, Bd, Ts}; `InvalidArgument` for wrong sizes, non-finite
///         entries or Ts ≤ 0.
/// \note Design time. Fixed-size and dynamic inputs alike; float inputs are computed in double.
template <class DerivedA, class DerivedB>
Result<DiscreteModel<typename DerivedA::Scalar,
                     detail::common_size(DerivedA::RowsAtCompileTime, DerivedB::RowsAtCompileTime),
                     DerivedB::ColsAtCompileTime>>
c2d_zoh(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedB>& B,
        typename DerivedA::Scalar Ts) {
  using Scalar = typename DerivedA::Scalar;
  constexpr int Nx = detail::common_size(DerivedA::RowsAtCompileTime, DerivedB::RowsAtCompileTime);
  constexpr int Nu = DerivedB::ColsAtCompileTime;
  using Out = DiscreteModel<Scalar, Nx, Nu>;
  auto r = detail::c2d_zoh_dynamic<Scalar>(detail::to_dynamic(A), detail::to_dynamic(B), Ts);
  if (!r.ok()) return detail::forward_failure<Out>(r);
  Out d;
  d.A = r.value().A;
  d.B = r.value().B;
  d.Ts = Ts;
  return d;
}

}  // namespace tiltctl
