#pragma once

/// \file
/// Rigid-body 6-DOF derivatives with a Hamilton attitude quaternion (docs/model.md §2.6, thesis
/// 3.15): ṗ = v, m v̇ = R F_B − m g e3, q̇ = ½ q ⊗ (0, ω), J ω̇ = M_B − ω × J ω.
/// Run time: noexcept, fixed size, no allocation.

#include <Eigen/Geometry>

#include "tiltctl/core/status.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/vehicle.hpp"

namespace tiltctl {

/// State of the rigid body (world ENU, body FLU).
template <class Scalar = double>
struct RigidBodyState {
  Vector<Scalar, 3> p_W = Vector<Scalar, 3>::Zero();      ///< [m] CG position in W
  Vector<Scalar, 3> v_W = Vector<Scalar, 3>::Zero();      ///< [m/s] CG velocity in W
  Eigen::Quaternion<Scalar> q_WB = Eigen::Quaternion<Scalar>::Identity();  ///< attitude (unit)
  Vector<Scalar, 3> omega_B = Vector<Scalar, 3>::Zero();  ///< [rad/s] body rate, in B
};

/// Time derivative of `RigidBodyState`.
template <class Scalar = double>
struct RigidBodyDerivative {
  Vector<Scalar, 3> p_dot = Vector<Scalar, 3>::Zero();      ///< [m/s] = v_W
  Vector<Scalar, 3> v_dot = Vector<Scalar, 3>::Zero();      ///< [m/s^2] in W
  Vector<Scalar, 4> q_dot = Vector<Scalar, 4>::Zero();      ///< [1/s] q̇_WB as (w, x, y, z)
  Vector<Scalar, 3> omega_dot = Vector<Scalar, 3>::Zero();  ///< [rad/s^2] in B
};

/// Evaluates the rigid-body derivatives under the body wrench w_B = [M; F] (6), about the CG,
/// in B (e.g. from `rotor_wrench`, plus any aerodynamic wrench the caller adds). Gravity is
/// added here.
/// \return `Ok`; `InvalidArgument` (derivative zero) on non-finite input.
/// \note The quaternion is used as given (normalise it between integration steps).
/// Run time: noexcept, no allocation.
template <class Scalar, int Nr>
Status rigid_body_derivatives(const Vehicle<Scalar, Nr>& vehicle,
                              const RigidBodyState<Scalar>& x,
                              const detail::NonDeduced<Vector<Scalar, 6>>& w_B,
                              RigidBodyDerivative<Scalar>& xdot) noexcept {
  using V3 = Vector<Scalar, 3>;
  if (!x.p_W.allFinite() || !x.v_W.allFinite() || !x.q_WB.coeffs().allFinite() ||
      !x.omega_B.allFinite() || !w_B.allFinite()) {
    xdot = RigidBodyDerivative<Scalar>{};
    return Status::InvalidArgument;
  }
  const V3 M = w_B.template head<3>();
  const V3 F = w_B.template tail<3>();
  xdot.p_dot = x.v_W;
  xdot.v_dot.noalias() = (x.q_WB * F) / vehicle.mass;  // eq 2.6: m v̇ = R F_B − m g e3
  xdot.v_dot.z() -= vehicle.gravity;
  // q̇ = ½ q ⊗ (0, ω): Hamilton product written out, (w, x, y, z).
  const Scalar qw = x.q_WB.w(), qx = x.q_WB.x(), qy = x.q_WB.y(), qz = x.q_WB.z();
  const Scalar wx = x.omega_B.x(), wy = x.omega_B.y(), wz = x.omega_B.z();
  const Scalar h = Scalar(0.5);
  xdot.q_dot << h * (-qx * wx - qy * wy - qz * wz), h * (qw * wx + qy * wz - qz * wy),
      h * (qw * wy - qx * wz + qz * wx), h * (qw * wz + qx * wy - qy * wx);
  const V3 Jw = vehicle.J * x.omega_B;
  const V3 rhs = M - x.omega_B.cross(Jw);  // eq 2.6: J ω̇ = M_B − ω × J ω
  xdot.omega_dot.noalias() = vehicle.J_inv * rhs;
  return Status::Ok;
}

}  // namespace tiltctl
