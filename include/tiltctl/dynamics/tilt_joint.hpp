#pragma once

/// \file
/// A revolute tilt joint between a rotor's mount frame and its thrust axis, with its limits, its
/// servo model and its coupling to an actuator (docs/model.md §2.1, §2.7, §3).

#include <limits>

#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/servo_model.hpp"

namespace tiltctl {

/// One revolute joint of a rotor's tilt chain: R_i = R0_i · Rot(e_i1, q_i1) · Rot(e_i2, q_i2)
/// (docs/model.md §2.1). Build rotors with `rotor_from_arm` / `rotor_from_axis`, add joints with
/// `add_tilt_joint`; `make_vehicle` validates every field and normalises `axis`.
template <class Scalar = double>
struct TiltJoint {
  /// Joint axis e_ij, expressed in the frame before this joint (the mount frame M_i for the
  /// first joint, whose z is the thrust axis at zero tilt and whose x is the arm). Non-zero.
  Vector<Scalar, 3> axis = Vector<Scalar, 3>::UnitX();
  Scalar q_min = Scalar(-0.5);  ///< [rad] lower position limit, <= q_max
  Scalar q_max = Scalar(0.5);   ///< [rad] upper position limit
  /// [rad/s] rate limit, > 0 (infinity: none).
  Scalar qdot_max = std::numeric_limits<Scalar>::infinity();
  ServoModel<Scalar> servo{};  ///< servo dynamics (docs/model.md §2.7)
  /// [m] pivot offset o_ij, in the frame after this joint: from this joint's axis to the next
  /// joint's axis, or to the rotor for the last joint. Zero when the axes meet the thrust line;
  /// otherwise d_i(q) = p_i + Σ_j R_{<=j} o_ij (docs/model.md §2.3).
  Vector<Scalar, 3> origin_offset = Vector<Scalar, 3>::Zero();
  /// Coupling q = gain · s_actuator + bias: index of the actuator driving this joint, or -1 for
  /// a dedicated actuator (several joints may share one index, e.g. FAST-Hex).
  int actuator = -1;
  Scalar gain = Scalar(1);  ///< [-] coupling gain, non-zero
  Scalar bias = Scalar(0);  ///< [rad] coupling offset

  /// A joint about `axis_` with limits [q_min_, q_max_] and an optional rate limit and servo.
  static TiltJoint about(const Vector<Scalar, 3>& axis_, Scalar q_min_, Scalar q_max_,
                         Scalar qdot_max_ = std::numeric_limits<Scalar>::infinity(),
                         const ServoModel<Scalar>& servo_ = {}) {
    TiltJoint j;
    j.axis = axis_;
    j.q_min = q_min_;
    j.q_max = q_max_;
    j.qdot_max = qdot_max_;
    j.servo = servo_;
    return j;
  }

  /// Same joint in another scalar type.
  template <class NewScalar>
  TiltJoint<NewScalar> cast() const {
    TiltJoint<NewScalar> j;
    j.axis = axis.template cast<NewScalar>();
    j.q_min = static_cast<NewScalar>(q_min);
    j.q_max = static_cast<NewScalar>(q_max);
    j.qdot_max = static_cast<NewScalar>(qdot_max);
    j.servo = servo.template cast<NewScalar>();
    j.origin_offset = origin_offset.template cast<NewScalar>();
    j.actuator = actuator;
    j.gain = static_cast<NewScalar>(gain);
    j.bias = static_cast<NewScalar>(bias);
    return j;
  }
};

}  // namespace tiltctl
