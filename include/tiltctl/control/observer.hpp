#pragma once

/// \file
/// Run-time state observer (Luenberger or steady-state Kalman), in two forms:
///   predictor (thesis eq 8.18):  xhat(k+1) = A xhat(k) + B u(k) + L (y(k) - C xhat(k))
///   filter:                      xhat(k|k) = xhat(k|k-1) + L_filter (y(k) - C xhat(k|k-1))
///                                xhat(k+1|k) = A xhat(k|k) + B u(k)
/// Fixed size, noexcept, no allocation. A measurement with a non-finite entry is not used: the
/// estimate is propagated through the model alone and the step reports it.

#include "tiltctl/core/detail/checks.hpp"
#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"

namespace tiltctl {

/// The fixed-size observer: model and gains, built once.
template <class Scalar, int Nx, int Nu, int Ny>
struct Observer {
  static_assert(Nx > 0 && Nu > 0 && Ny > 0, "run-time observers have compile-time sizes");
  Matrix<Scalar, Nx, Nx> A = Matrix<Scalar, Nx, Nx>::Zero();         ///< (Nx×Nx)
  Matrix<Scalar, Nx, Nu> B = Matrix<Scalar, Nx, Nu>::Zero();         ///< (Nx×Nu)
  Matrix<Scalar, Ny, Nx> C = Matrix<Scalar, Ny, Nx>::Zero();         ///< (Ny×Nx)
  Matrix<Scalar, Nx, Ny> L = Matrix<Scalar, Nx, Ny>::Zero();         ///< predictor gain
  Matrix<Scalar, Nx, Ny> L_filter = Matrix<Scalar, Nx, Ny>::Zero();  ///< filter gain
};

/// The observer's run-time state.
template <class Scalar, int Nx>
struct ObserverState {
  Vector<Scalar, Nx> x_pred = Vector<Scalar, Nx>::Zero();  ///< xhat(k|k-1), the prediction
  Vector<Scalar, Nx> x_filt = Vector<Scalar, Nx>::Zero();  ///< xhat(k|k), after `observer_correct`
};

/// Builds the run-time observer from (A, B, C) and the gains (`ObserverGains::L`, `L_filter`,
/// or a Luenberger L from `place` with L_filter = A⁻¹ L when A is invertible), refusing wrong
/// dimensions and non-finite entries.
template <int Nx, int Nu, int Ny, class DA, class DB, class DC, class DL, class DLf>
Result<Observer<typename DA::Scalar, Nx, Nu, Ny>> make_observer(
    const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B, const Eigen::MatrixBase<DC>& C,
    const Eigen::MatrixBase<DL>& L, const Eigen::MatrixBase<DLf>& L_filter) {
  using Out = Observer<typename DA::Scalar, Nx, Nu, Ny>;
  std::string e = detail::check_size("A", A, Nx, Nx, "Nx x Nx of the observer");
  if (e.empty()) e = detail::check_size("B", B, Nx, Nu, "Nx x Nu of the observer");
  if (e.empty()) e = detail::check_size("C", C, Ny, Nx, "Ny x Nx of the observer");
  if (e.empty()) e = detail::check_size("L", L, Nx, Ny, "Nx x Ny of the observer");
  if (e.empty()) e = detail::check_size("L_filter", L_filter, Nx, Ny, "Nx x Ny of the observer");
  if (e.empty()) e = detail::check_finite("A", A);
  if (e.empty()) e = detail::check_finite("B", B);
  if (e.empty()) e = detail::check_finite("C", C);
  if (e.empty()) e = detail::check_finite("L", L);
  if (e.empty()) e = detail::check_finite("L_filter", L_filter);
  if (!e.empty()) return Result<Out>::failure(Status::InvalidArgument, "make_observer: " + e);
  Out obs;
  obs.A = A;
  obs.B = B;
  obs.C = C;
  obs.L = L;
  obs.L_filter = L_filter;
  return obs;
}

/// Predictor form (eq 8.18): x_pred <- A x_pred + B u + L (y - C x_pred).
/// \param u (Nu) input applied at k, \param y (Ny) measurement at k.
/// \return `Ok`; `InvalidArgument` when y is not finite (then x_pred <- A x_pred + B u) or u is
///         not finite (then the state is left unchanged).
template <class Scalar, int Nx, int Nu, int Ny>
Status observer_step(const Observer<Scalar, Nx, Nu, Ny>& obs, ObserverState<Scalar, Nx>& state,
                     const detail::NonDeduced<Vector<Scalar, Nu>>& u,
                     const detail::NonDeduced<Vector<Scalar, Ny>>& y) noexcept {
  if (!u.allFinite()) return Status::InvalidArgument;
  Vector<Scalar, Nx> next;
  next.noalias() = obs.A * state.x_pred;
  next.noalias() += obs.B * u;
  const bool use_y = y.allFinite();
  if (use_y) {
    Vector<Scalar, Ny> innovation = y;
    innovation.noalias() -= obs.C * state.x_pred;
    next.noalias() += obs.L * innovation;
  }
  state.x_pred = next;
  return use_y ? Status::Ok : Status::InvalidArgument;
}

/// Filter form, measurement update: x_filt <- x_pred + L_filter (y - C x_pred).
/// \return `Ok`; `InvalidArgument` when y is not finite (then x_filt <- x_pred).
template <class Scalar, int Nx, int Nu, int Ny>
Status observer_correct(const Observer<Scalar, Nx, Nu, Ny>& obs, ObserverState<Scalar, Nx>& state,
                        const detail::NonDeduced<Vector<Scalar, Ny>>& y) noexcept {
  state.x_filt = state.x_pred;
  if (!y.allFinite()) return Status::InvalidArgument;
  Vector<Scalar, Ny> innovation = y;
  innovation.noalias() -= obs.C * state.x_pred;
  state.x_filt.noalias() += obs.L_filter * innovation;
  return Status::Ok;
}

/// Filter form, time update: x_pred <- A x_filt + B u.
/// \return `Ok`; `InvalidArgument` when u is not finite (then x_pred <- x_filt, unchanged).
template <class Scalar, int Nx, int Nu, int Ny>
Status observer_predict(const Observer<Scalar, Nx, Nu, Ny>& obs, ObserverState<Scalar, Nx>& state,
                        const detail::NonDeduced<Vector<Scalar, Nu>>& u) noexcept {
  if (!u.allFinite()) {
    state.x_pred = state.x_filt;
    return Status::InvalidArgument;
  }
  state.x_pred.noalias() = obs.A * state.x_filt;
  state.x_pred.noalias() += obs.B * u;
  return Status::Ok;
}

}  // namespace tiltctl
