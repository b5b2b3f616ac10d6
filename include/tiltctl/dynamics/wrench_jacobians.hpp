#pragma once

/// \file
/// Analytic Jacobians of the rotor wrench (docs/model.md §2.8) with respect to the thrusts, the
/// rotor speeds and accelerations, the tilt angles, the tilt rates and the body rate.
/// Run time: noexcept, fixed size, no allocation.

#include <cmath>

#include "tiltctl/core/status.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/rotor_kinematics.hpp"
#include "tiltctl/dynamics/vehicle.hpp"
#include "tiltctl/dynamics/wrench.hpp"

namespace tiltctl {

/// Jacobians of w = [M; F] (6) of `rotor_wrench`. Tilt columns are numbered 2 i + j (rotor i,
/// joint j); columns of absent joints are zero.
template <class Scalar, int Nr>
struct WrenchJacobians {
  static constexpr int Nq = 2 * Nr;  ///< tilt-joint slots
  /// (6×Nr) [m; -] ∂w/∂f at fixed tilt: the effectiveness matrix B(q) of the thrust, thrust
  /// moment and drag-torque terms (the dynamic terms are held at fixed Ω).
  Matrix<Scalar, 6, Nr> J_w_f = Matrix<Scalar, 6, Nr>::Zero();
  Matrix<Scalar, 6, Nr> J_w_Omega = Matrix<Scalar, 6, Nr>::Zero();      ///< (6×Nr) ∂w/∂Ω_i
  Matrix<Scalar, 6, Nr> J_w_Omega_dot = Matrix<Scalar, 6, Nr>::Zero();  ///< (6×Nr) ∂w/∂Ω̇_i
  Matrix<Scalar, 6, Nq> J_w_q = Matrix<Scalar, 6, Nq>::Zero();     ///< (6×2Nr) ∂w/∂q at fixed Ω
  Matrix<Scalar, 6, Nq> J_w_qdot = Matrix<Scalar, 6, Nq>::Zero();  ///< (6×2Nr) ∂w/∂q̇
  Matrix<Scalar, 6, 3> J_w_omega = Matrix<Scalar, 6, 3>::Zero();   ///< (6×3) ∂w/∂ω_B
};

/// Evaluates all wrench Jacobians at (state, omega_B), for the same `terms` as `rotor_wrench`.
///
/// \note docs/model.md §2.8: ∂a/∂q_ij = ē_ij × a_i; ∂w/∂q_ij = f_i [d × ∂a − σκ ∂a ; ∂a] +
/// f_i [∂d/∂q × a ; 0]; ∂M_G/∂ω = Σ [H_i]×; ∂M_G/∂q̇_ij = [H_i]× ē_ij; the tilt derivative of
/// M_G includes the motion of the later joint axes, ∂ē_ik/∂q_ij = ē_ij × ē_ik (k > j).
/// \return `Ok`; `InvalidArgument` (all zero) on non-finite input. Run time: noexcept.
template <class Scalar, int Nr>
Status wrench_jacobians(const Vehicle<Scalar, Nr>& vehicle, const WrenchTerms& terms,
                        const RotorState<Scalar, Nr>& state,
                        const detail::NonDeduced<Vector<Scalar, 3>>& omega_B,
                        WrenchJacobians<Scalar, Nr>& J) noexcept {
  using V3 = Vector<Scalar, 3>;
  J.J_w_f.setZero();
  J.J_w_Omega.setZero();
  J.J_w_Omega_dot.setZero();
  J.J_w_q.setZero();
  J.J_w_qdot.setZero();
  J.J_w_omega.setZero();
  if (!state.Omega.allFinite() || !state.Omega_dot.allFinite() || !state.q.allFinite() ||
      !state.q_dot.allFinite() || !omega_B.allFinite()) {
    return Status::InvalidArgument;
  }
  RotorKinematics<Scalar> k;
  for (int i = 0; i < Nr; ++i) {
    const RotorSpec<Scalar>& r = vehicle.rotors[static_cast<std::size_t>(i)];
    rotor_kinematics(r, state.q(i, 0), state.q(i, 1), k);
    const Scalar Om = state.Omega(i);
    const Scalar sq = Om * std::abs(Om), dsq = Scalar(2) * std::abs(Om);
    const Scalar kf = r.coefficients.k_f, km = r.coefficients.k_m, I = r.coefficients.I_rotor;
    const Scalar sigma = static_cast<Scalar>(r.sigma);
    const Scalar f = kf * sq;

    // Static column per newton: B_i = [d × a − σ κ a ; a].
    V3 m_per_f = V3::Zero();
    if (terms.thrust_moment) m_per_f.noalias() += k.d.cross(k.a);
    if (terms.drag_torque) m_per_f.noalias() -= (sigma * r.kappa()) * k.a;
    J.J_w_f.col(i).template head<3>() = m_per_f;
    if (terms.thrust) J.J_w_f.col(i).template tail<3>() = k.a;

    V3 omega_tot = omega_B;
    for (int j = 0; j < k.num_joints; ++j) {
      omega_tot.noalias() += state.q_dot(i, j) * k.e_bar[static_cast<std::size_t>(j)];
    }
    const V3 H = (sigma * I * Om) * k.a;

    // ∂w/∂Ω_i and ∂w/∂Ω̇_i.
    V3 dM = V3::Zero();
    if (terms.thrust_moment) dM.noalias() += (kf * dsq) * k.d.cross(k.a);
    if (terms.drag_torque) dM.noalias() -= (sigma * km * dsq) * k.a;
    if (terms.gyroscopic) dM.noalias() -= omega_tot.cross((sigma * I) * k.a);
    J.J_w_Omega.col(i).template head<3>() = dM;
    if (terms.thrust) J.J_w_Omega.col(i).template tail<3>() = (kf * dsq) * k.a;
    if (terms.spin_up) J.J_w_Omega_dot.col(i).template head<3>() = -(sigma * I) * k.a;

    // ∂w/∂ω_B.
    if (terms.gyroscopic) J.J_w_omega.template topRows<3>() += detail::skew(H);

    // Tilt angles and rates.
    for (int j = 0; j < k.num_joints; ++j) {
      const std::size_t js = static_cast<std::size_t>(j);
      const int c = 2 * i + j;
      const V3& e = k.e_bar[js];
      const V3 da = e.cross(k.a);
      V3 dMq = V3::Zero();
      if (terms.thrust_moment) {
        dMq.noalias() += k.dd_dq[js].cross(f * k.a);
        dMq.noalias() += k.d.cross(f * da);
      }
      if (terms.drag_torque) dMq.noalias() -= (sigma * km * sq) * da;
      if (terms.gyroscopic) {
        const V3 dH = (sigma * I * Om) * da;
        V3 domega = V3::Zero();
        for (int l = j + 1; l < k.num_joints; ++l) {
          domega.noalias() += state.q_dot(i, l) * e.cross(k.e_bar[static_cast<std::size_t>(l)]);
        }
        dMq.noalias() -= omega_tot.cross(dH);
        dMq.noalias() -= domega.cross(H);
        J.J_w_qdot.col(c).template head<3>() = H.cross(e);
      }
      if (terms.spin_up) dMq.noalias() -= (sigma * I * state.Omega_dot(i)) * da;
      J.J_w_q.col(c).template head<3>() = dMq;
      if (terms.thrust) J.J_w_q.col(c).template tail<3>() = f * da;
    }
  }
  return Status::Ok;
}

}  // namespace tiltctl
