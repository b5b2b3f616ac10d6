#pragma once

/// \file
/// Run-time LQT servomechanism law (thesis §7.3) with its integrator state:
///   e(k) = Cc x(k) - r(k)
///   ξ(k) = ξ(k-1) + Ts e(k-1) + M (x(k) - x(k-1))     (optionally clamped)
///   u(k) = u_trim - K_i ξ(k) - K_x (x(k) - x_trim)
/// With M = Cc Λ Ψ^-1 (Ψ = ∫0^Ts e^{Ac s} ds, Λ = ∫0^Ts ∫0^s e^{Ac τ} dτ ds; ≈ Ts/2 Cc, the
/// trapezoidal rule) ξ is exactly the integrator row of the ZOH model design_servo_lqt
/// regulates, so the loop that runs has the designed closed-loop poles (docs/control.md);
/// M = 0 is the forward-Euler integrator of laws built from bare gains.
/// Fixed size, noexcept, no allocation.

#include <algorithm>
#include <limits>

#include "tiltctl/core/detail/checks.hpp"
#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"

namespace tiltctl {

/// How the integrator avoids wind-up.
enum class AntiWindup : std::uint8_t {
  None,   ///< integrate freely
  Clamp,  ///< clamp ξ into [xi_min, xi_max] and stop integrating a channel whose error would
          ///< push an already saturated input further into saturation
};

/// The fixed-size servo law, built once from `ServoGains`.
template <class Scalar, int Nx, int Nu, int Ny>
struct ServoLaw {
  static_assert(Nx > 0 && Nu > 0 && Ny > 0, "run-time laws have compile-time sizes");
  Matrix<Scalar, Nu, Ny> K_i = Matrix<Scalar, Nu, Ny>::Zero();  ///< (Nu×Ny) integral gain
  Matrix<Scalar, Nu, Nx> K_x = Matrix<Scalar, Nu, Nx>::Zero();  ///< (Nu×Nx) state gain
  Matrix<Scalar, Ny, Nx> Cc = Matrix<Scalar, Ny, Nx>::Zero();   ///< (Ny×Nx) tracked outputs
  /// (Ny×Nx) weight of the state increment x(k) - x(k-1) in the integrator: Cc Λ Ψ^-1 from
  /// make_servo_law(gains); zero (forward Euler) from make_servo_law(K_i, K_x, Cc, Ts)
  Matrix<Scalar, Ny, Nx> M = Matrix<Scalar, Ny, Nx>::Zero();
  Scalar Ts{0};                                            ///< sample time [s]
  Vector<Scalar, Nu> u_trim = Vector<Scalar, Nu>::Zero();  ///< (Nu) trim input
  Vector<Scalar, Nx> x_trim = Vector<Scalar, Nx>::Zero();  ///< (Nx) trim state
  AntiWindup anti_windup = AntiWindup::None;
  Vector<Scalar, Ny> xi_min =
      Vector<Scalar, Ny>::Constant(-std::numeric_limits<Scalar>::infinity());
  Vector<Scalar, Ny> xi_max = Vector<Scalar, Ny>::Constant(std::numeric_limits<Scalar>::infinity());
  Vector<Scalar, Nu> u_min = Vector<Scalar, Nu>::Constant(-std::numeric_limits<Scalar>::infinity());
  Vector<Scalar, Nu> u_max = Vector<Scalar, Nu>::Constant(std::numeric_limits<Scalar>::infinity());
};

/// The servo law's run-time state: the integrals of the tracking errors and what the next
/// step needs of this one to close the sample interval (all Ny-sized).
template <class Scalar, int Ny>
struct ServoState {
  Vector<Scalar, Ny> xi = Vector<Scalar, Ny>::Zero();  ///< (Ny) ∫(Cc x - r) dt up to now
  bool saturated = false;                              ///< the last u was clipped
  bool has_previous = false;  ///< the fields below hold a finite previous sample
  /// (Ny) ξ(k-1) + Ts e(k-1) - M x(k-1): ξ(k) = xi_open + M x(k)
  Vector<Scalar, Ny> xi_open = Vector<Scalar, Ny>::Zero();
  /// (Ny) -K_i' (unclipped - applied u(k-1)): growing ξ_j pushes the clipped inputs further
  /// out when windup(j) dξ_j > 0
  Vector<Scalar, Ny> windup = Vector<Scalar, Ny>::Zero();
};

/// Builds the run-time law from K_i (Nu×Ny), K_x (Nu×Nx), Cc (Ny×Nx) and Ts, refusing wrong
/// dimensions and non-finite entries. Set anti-windup and limits on the returned value.
template <int Nx, int Nu, int Ny, class DKi, class DKx, class DCc>
Result<ServoLaw<typename DKi::Scalar, Nx, Nu, Ny>> make_servo_law(const Eigen::MatrixBase<DKi>& K_i,
                                                                  const Eigen::MatrixBase<DKx>& K_x,
                                                                  const Eigen::MatrixBase<DCc>& Cc,
                                                                  typename DKi::Scalar Ts) {
  using Out = ServoLaw<typename DKi::Scalar, Nx, Nu, Ny>;
  std::string e = detail::check_size("K_i", K_i, Nu, Ny, "Nu x Ny of the law");
  if (e.empty()) e = detail::check_size("K_x", K_x, Nu, Nx, "Nu x Nx of the law");
  if (e.empty()) e = detail::check_size("Cc", Cc, Ny, Nx, "Ny x Nx of the law");
  if (e.empty()) e = detail::check_finite("K_i", K_i);
  if (e.empty()) e = detail::check_finite("K_x", K_x);
  if (e.empty()) e = detail::check_finite("Cc", Cc);
  if (e.empty() && !(Ts > 0 && std::isfinite(static_cast<double>(Ts)))) {
    e = detail::format("Ts = %g s must be finite and > 0", static_cast<double>(Ts));
  }
  if (!e.empty()) return Result<Out>::failure(Status::InvalidArgument, "make_servo_law: " + e);
  Out law;
  law.K_i = K_i;
  law.K_x = K_x;
  law.Cc = Cc;
  law.Ts = Ts;
  return law;
}

/// One servo step: closes the last sample interval of the integrator with the new x, then
/// computes u from it.
///
/// \param x (Nx) state, \param r (Ny) reference of the tracked outputs, held until the next
/// step (the ZOH reference of the design), \param[out] u (Nu), clipped to [u_min, u_max].
/// \return `Ok`; `InvalidArgument` when x or r has a non-finite entry: u is then computed from
///         the integrator and the trim alone (x taken at trim), and the integrator is frozen
///         over the intervals that sample bounds.
/// \note Run time: noexcept, no allocation.
template <class Scalar, int Nx, int Nu, int Ny>
Status servo_step(const ServoLaw<Scalar, Nx, Nu, Ny>& law, ServoState<Scalar, Ny>& state,
                  const detail::NonDeduced<Vector<Scalar, Nx>>& x,
                  const detail::NonDeduced<Vector<Scalar, Ny>>& r, Vector<Scalar, Nu>& u) noexcept {
  const bool finite = x.allFinite() && r.allFinite();
  if (finite && state.has_previous) {
    // ξ(k) = ξ(k-1) + Ts e(k-1) + M (x(k) - x(k-1)): the exact integral of e over the interval
    // for the ZOH model (docs/control.md, "Servo integrator").
    Vector<Scalar, Ny> xi_next = state.xi_open;
    xi_next.noalias() += law.M * x;
    if (law.anti_windup == AntiWindup::Clamp) {
      if (state.saturated) {
        // Conditional integration: keep a channel's integral where it is when growing it would
        // push the inputs clipped over that interval further out.
        for (int j = 0; j < Ny; ++j) {
          if (state.windup(j) * (xi_next(j) - state.xi(j)) > Scalar(0)) xi_next(j) = state.xi(j);
        }
      }
      xi_next = xi_next.cwiseMax(law.xi_min).cwiseMin(law.xi_max);
    }
    state.xi = xi_next;
  }
  u = law.u_trim;
  u.noalias() -= law.K_i * state.xi;
  if (finite) u.noalias() -= law.K_x * (x - law.x_trim);
  const Vector<Scalar, Nu> unclipped = u;
  u = u.cwiseMax(law.u_min).cwiseMin(law.u_max);
  state.saturated = (u.array() != unclipped.array()).any();
  if (!finite) {
    state.has_previous = false;
    return Status::InvalidArgument;
  }
  Vector<Scalar, Ny> e;
  e.noalias() = law.Cc * x;
  e -= r;
  state.xi_open = state.xi + law.Ts * e;
  state.xi_open.noalias() -= law.M * x;
  state.windup.noalias() = -law.K_i.transpose() * (unclipped - u);
  state.has_previous = true;
  return Status::Ok;
}

}  // namespace tiltctl
