#pragma once

/// \file
/// Tilt kinematics of one rotor at given joint angles: the rotor frame R_i, the thrust axis a_i,
/// the moment arm d_i(q), the joint axes in the body frame and their derivatives
/// (docs/model.md §2.1, 2.3, 2.5, 2.8). Run time: noexcept, fixed size, no allocation.

#include <array>

#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/detail/rotation.hpp"
#include "tiltctl/dynamics/rotor.hpp"

namespace tiltctl {

/// Geometry of rotor i at joint angles q (all in the body frame B, FLU).
template <class Scalar = double>
struct RotorKinematics {
  using V3 = Vector<Scalar, 3>;
  Matrix<Scalar, 3, 3> R = Matrix<Scalar, 3, 3>::Identity();  ///< R_i = R0 Π Rot(e_ij, q_ij)
  V3 a = V3::UnitZ();   ///< thrust axis a_i = R_i e3 (unit)
  V3 d = V3::Zero();    ///< [m] CG -> point on the thrust line (eq 2.3, with pivot offsets)
  /// ē_ij: joint j's axis in B at the current angles, so ω_rel,i = Σ_j ē_ij q̇_ij (eq 2.5) and
  /// ∂a_i/∂q_ij = ē_ij × a_i (eq 2.8). Zero for absent joints.
  std::array<V3, 2> e_bar{{V3::Zero(), V3::Zero()}};
  /// [m/rad] ∂d_i/∂q_ij = ē_ij × (d_i − c_ij), c_ij a point on joint j's axis. Zero when the
  /// axes meet the thrust line (no pivot offsets) and for absent joints.
  std::array<V3, 2> dd_dq{{V3::Zero(), V3::Zero()}};
  int num_joints = 0;  ///< joints of the rotor (0..2)
};

/// Evaluates the tilt kinematics of `rotor` at joint angles q = (q_i1, q_i2) [rad] (entries
/// beyond rotor.num_joints are ignored).
/// \note docs/model.md §2.1: R_i = R0_i Rot(e_i1, q_i1) Rot(e_i2, q_i2); ∂R_i/∂q_ij =
/// [ē_ij]× R_i with ē_ij = R0_i Π_{k<j} Rot(e_ik, q_ik) e_ij (eq 2.8, written in B).
/// Run time: noexcept, no allocation.
template <class Scalar>
void rotor_kinematics(const RotorSpec<Scalar>& rotor, Scalar q1, Scalar q2,
                      RotorKinematics<Scalar>& out) noexcept {
  using V3 = Vector<Scalar, 3>;
  const Scalar q[2] = {q1, q2};
  Matrix<Scalar, 3, 3> A = rotor.R_mount;  // frame before joint j
  V3 d = rotor.position;
  std::array<V3, 2> pivot{{V3::Zero(), V3::Zero()}};
  out.num_joints = rotor.num_joints;
  for (int j = 0; j < 2; ++j) {
    const std::size_t js = static_cast<std::size_t>(j);
    if (j >= rotor.num_joints) {
      out.e_bar[js].setZero();
      continue;
    }
    const TiltJoint<Scalar>& joint = rotor.joints[js];
    out.e_bar[js].noalias() = A * joint.axis;
    pivot[js] = d;
    const Matrix<Scalar, 3, 3> A_next = A * detail::axis_rotation(joint.axis, q[j]);
    A = A_next;
    d.noalias() += A * joint.origin_offset;
  }
  out.R = A;
  out.a = A.col(2);
  out.d = d;
  for (int j = 0; j < 2; ++j) {
    const std::size_t js = static_cast<std::size_t>(j);
    if (j < rotor.num_joints) {
      out.dd_dq[js] = out.e_bar[js].cross(d - pivot[js]);
    } else {
      out.dd_dq[js].setZero();
    }
  }
}

}  // namespace tiltctl
