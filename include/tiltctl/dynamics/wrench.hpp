#pragma once

/// \file
/// The body wrench produced by the rotors: thrust, thrust moment d × F, drag torque, gyroscopic
/// and spin-up torques (docs/model.md §2.2–2.6, the corrected eq 3.12), each switchable; and the
/// effectiveness matrix built from r × F. Run time: noexcept, fixed size, no allocation.
///
/// Wrench order everywhere: w = [Mx, My, Mz, Fx, Fy, Fz] (docs/dynamics.md), body FLU,
/// about the CG, in N m and N.

#include <cmath>

#include "tiltctl/core/status.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/rotor_kinematics.hpp"
#include "tiltctl/dynamics/vehicle.hpp"

namespace tiltctl {

/// Which physical effects `rotor_wrench` includes (all on by default).
struct WrenchTerms {
  bool thrust = true;         ///< F_T = Σ f_i a_i (eq 2.2, thesis 3.5–3.7)
  bool thrust_moment = true;  ///< M_T = Σ d_i × f_i a_i (eq 2.3, thesis 3.8–3.9 corrected)
  bool drag_torque = true;    ///< M_D = Σ −σ_i k_m,i Ω_i|Ω_i| a_i (eq 2.4, thesis 3.13–3.14)
  bool gyroscopic = true;     ///< Σ −(ω + ω_rel,i) × H_i (eq 2.5, corrected thesis 3.12)
  bool spin_up = true;        ///< Σ −σ_i I_M,i Ω̇_i a_i (eq 2.5; dropped by thesis 3.12)

  /// Only the terms linear in the thrusts (thrust, thrust moment, drag torque).
  static constexpr WrenchTerms static_only() noexcept {
    return WrenchTerms{true, true, true, false, false};
  }
};

/// The rotor variables the wrench depends on (run time).
/// \tparam Nr rotors; joint j of rotor i is entry (i, j) of q and q_dot (j = 0, 1).
template <class Scalar, int Nr>
struct RotorState {
  Vector<Scalar, Nr> Omega = Vector<Scalar, Nr>::Zero();      ///< [rad/s] speed magnitudes Ω_i
  Vector<Scalar, Nr> Omega_dot = Vector<Scalar, Nr>::Zero();  ///< [rad/s^2] Ω̇_i
  Matrix<Scalar, Nr, 2> q = Matrix<Scalar, Nr, 2>::Zero();      ///< [rad] tilt angles
  Matrix<Scalar, Nr, 2> q_dot = Matrix<Scalar, Nr, 2>::Zero();  ///< [rad/s] tilt rates
};

/// Thrust of one rotor f = k_f Ω|Ω| [N] (eq 2.2; the signed form covers bidirectional ESCs).
template <class Scalar>
Scalar rotor_thrust(const RotorSpec<Scalar>& rotor, Scalar Omega) noexcept {
  return rotor.coefficients.k_f * Omega * std::abs(Omega);
}

/// Speed that gives thrust f: Ω = sign(f) sqrt(|f| / k_f) [rad/s].
template <class Scalar>
Scalar rotor_speed_for_thrust(const RotorSpec<Scalar>& rotor, Scalar f) noexcept {
  const Scalar s = std::sqrt(std::abs(f) / rotor.coefficients.k_f);
  return f < Scalar(0) ? -s : s;
}

/// Total wrench of the rotors on the body.
///
/// \param state rotor speeds, accelerations, tilt angles and rates, \param omega_B (3) [rad/s]
/// body angular velocity, \param[out] w (6) [Mx, My, Mz, Fx, Fy, Fz] in B about the CG.
/// \return `Ok`; `InvalidArgument` (and w = 0) when an input is not finite.
/// \note M_G = Σ_i [−(ω + ω_rel,i) × H_i − σ_i I_M,i Ω̇_i a_i], H_i = σ_i I_M,i Ω_i a_i:
/// docs/model.md §2.5, corrected from thesis eq 3.12 (per rotor, minus sign, spin-up kept).
/// Run time: noexcept, no allocation, O(Nr).
template <class Scalar, int Nr>
Status rotor_wrench(const Vehicle<Scalar, Nr>& vehicle, const WrenchTerms& terms,
                    const RotorState<Scalar, Nr>& state,
                    const detail::NonDeduced<Vector<Scalar, 3>>& omega_B,
                    Vector<Scalar, 6>& w) noexcept {
  using V3 = Vector<Scalar, 3>;
  w.setZero();
  if (!state.Omega.allFinite() || !state.Omega_dot.allFinite() || !state.q.allFinite() ||
      !state.q_dot.allFinite() || !omega_B.allFinite()) {
    return Status::InvalidArgument;
  }
  V3 M = V3::Zero(), F = V3::Zero();
  RotorKinematics<Scalar> k;
  for (int i = 0; i < Nr; ++i) {
    const RotorSpec<Scalar>& r = vehicle.rotors[static_cast<std::size_t>(i)];
    rotor_kinematics(r, state.q(i, 0), state.q(i, 1), k);
    const Scalar Om = state.Omega(i);
    const Scalar sq = Om * std::abs(Om);
    const Scalar f = r.coefficients.k_f * sq;  // eq 2.2
    const Scalar sigma = static_cast<Scalar>(r.sigma);
    if (terms.thrust) F.noalias() += f * k.a;
    if (terms.thrust_moment) M.noalias() += k.d.cross(f * k.a);              // eq 2.3
    if (terms.drag_torque) M.noalias() -= (sigma * r.coefficients.k_m * sq) * k.a;  // eq 2.4
    const Scalar I = r.coefficients.I_rotor;
    if (terms.gyroscopic) {  // eq 2.5
      V3 omega_tot = omega_B;
      for (int j = 0; j < k.num_joints; ++j) {
        omega_tot.noalias() += state.q_dot(i, j) * k.e_bar[static_cast<std::size_t>(j)];
      }
      const V3 H = (sigma * I * Om) * k.a;
      M.noalias() -= omega_tot.cross(H);
    }
    if (terms.spin_up) M.noalias() -= (sigma * I * state.Omega_dot(i)) * k.a;  // eq 2.5
  }
  w.template head<3>() = M;
  w.template tail<3>() = F;
  return Status::Ok;
}

/// Effectiveness matrix at tilt q: column i is the wrench per newton of thrust of rotor i,
/// B_i = [d_i × a_i − σ_i κ_i a_i ; a_i] (docs/model.md §2.8), built from r × F.
///
/// \param q (Nr×2) [rad] tilt angles, \param terms which of thrust / thrust moment / drag
/// torque to include (the dynamic terms are not linear in f and are ignored),
/// \param[out] B (6×Nr) [m; -] so that w_static = B f.
/// \note Run time: noexcept, no allocation. Equal to PX4's effectiveness with ct = 1 (T1).
template <class Scalar, int Nr>
void effectiveness(const Vehicle<Scalar, Nr>& vehicle,
                   const detail::NonDeduced<Matrix<Scalar, Nr, 2>>& q, Matrix<Scalar, 6, Nr>& B,
                   const WrenchTerms& terms = WrenchTerms{}) noexcept {
  RotorKinematics<Scalar> k;
  for (int i = 0; i < Nr; ++i) {
    const RotorSpec<Scalar>& r = vehicle.rotors[static_cast<std::size_t>(i)];
    rotor_kinematics(r, q(i, 0), q(i, 1), k);
    Vector<Scalar, 3> m = Vector<Scalar, 3>::Zero();
    if (terms.thrust_moment) m.noalias() += k.d.cross(k.a);
    if (terms.drag_torque) m.noalias() -= (static_cast<Scalar>(r.sigma) * r.kappa()) * k.a;
    B.col(i).template head<3>() = m;
    if (terms.thrust) {
      B.col(i).template tail<3>() = k.a;
    } else {
      B.col(i).template tail<3>().setZero();
    }
  }
}

/// Angular momentum of the spinning rotors about their axes, Σ_i H_i = Σ σ_i I_M,i Ω_i a_i
/// [kg m^2/s], in B (eq 2.5). The total angular momentum of the vehicle in W is
/// R_WB (J ω + Σ H_i), which the corrected torques conserve in free flight (test T4).
template <class Scalar, int Nr>
Vector<Scalar, 3> rotor_angular_momentum(const Vehicle<Scalar, Nr>& vehicle,
                                         const RotorState<Scalar, Nr>& state) noexcept {
  Vector<Scalar, 3> H = Vector<Scalar, 3>::Zero();
  RotorKinematics<Scalar> k;
  for (int i = 0; i < Nr; ++i) {
    const RotorSpec<Scalar>& r = vehicle.rotors[static_cast<std::size_t>(i)];
    rotor_kinematics(r, state.q(i, 0), state.q(i, 1), k);
    H.noalias() += (static_cast<Scalar>(r.sigma) * r.coefficients.I_rotor * state.Omega(i)) * k.a;
  }
  return H;
}

}  // namespace tiltctl
