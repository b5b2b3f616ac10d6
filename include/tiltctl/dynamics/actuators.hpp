#pragma once

/// \file
/// Actuator models (docs/model.md §2.7, thesis ch. VI/VIII): first-order motors with separate
/// up/down time constants, and tilt servos (none / first order / second order, eq 8.13) with
/// position and rate limits. Continuous models for simulation and linearisation, and exact
/// zero-order-hold steps for run time.

#include <algorithm>
#include <cmath>

#include "tiltctl/core/c2d.hpp"
#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/rotor.hpp"
#include "tiltctl/dynamics/tilt_joint.hpp"

namespace tiltctl {

/// Ω_cmd clamped to the rotor's speed limits [rad/s].
template <class Scalar>
Scalar clamp_motor_command(const RotorSpec<Scalar>& rotor, Scalar Omega_cmd) noexcept {
  return std::min(std::max(Omega_cmd, rotor.coefficients.omega_min), rotor.coefficients.omega_max);
}

/// Motor model Ω̇ = (Ω_c − Ω)/τ with Ω_c the clamped command and τ = τ_up when Ω_c > Ω, else
/// τ_down (RotorS form; thesis pole −1/τ = −9.07 rad/s). \return Ω̇ [rad/s^2]. Run time.
template <class Scalar>
Scalar motor_speed_rate(const RotorSpec<Scalar>& rotor, Scalar Omega, Scalar Omega_cmd) noexcept {
  const Scalar c = clamp_motor_command(rotor, Omega_cmd);
  const Scalar tau = c > Omega ? rotor.coefficients.tau_up : rotor.coefficients.tau_down;
  return (c - Omega) / tau;
}

/// Exact step of the motor model over dt [s] with the command held (Flightmare form):
/// Ω⁺ = Ω_c + (Ω − Ω_c) e^{−dt/τ}. \return Ω⁺ [rad/s]. Run time: noexcept.
template <class Scalar>
Scalar motor_step(const RotorSpec<Scalar>& rotor, Scalar Omega, Scalar Omega_cmd,
                  Scalar dt) noexcept {
  const Scalar c = clamp_motor_command(rotor, Omega_cmd);
  const Scalar tau = c > Omega ? rotor.coefficients.tau_up : rotor.coefficients.tau_down;
  return c + (Omega - c) * std::exp(-dt / tau);
}

/// State of one tilt servo.
template <class Scalar = double>
struct TiltServoState {
  Scalar q = Scalar(0);      ///< [rad] joint angle
  Scalar q_dot = Scalar(0);  ///< [rad/s] joint rate
};

/// The servo's linear model: x = [q, q̇] (SecondOrder) or x = [q] (FirstOrder, n = 1; the
/// second row and column are zero), input the commanded angle. None has n = 0.
template <class Scalar = double>
struct TiltServoLinearModel {
  int n = 0;                                                   ///< states used (0, 1, 2)
  Matrix<Scalar, 2, 2> A = Matrix<Scalar, 2, 2>::Zero();  ///< [[0,1],[−ωn²,−2ζωn]] or [[−1/τ]]
  Matrix<Scalar, 2, 1> B = Matrix<Scalar, 2, 1>::Zero();  ///< [0; ωn²] or [1/τ]
};

/// The linear model of a joint's servo (docs/model.md §2.7; thesis eq 8.13 for SecondOrder,
/// whose poles −ζωn ± jωn√(1−ζ²) are −4.07 ± 3.48j for the thesis servo, test T9).
template <class Scalar>
TiltServoLinearModel<Scalar> tilt_servo_linear_model(const TiltJoint<Scalar>& joint) noexcept {
  TiltServoLinearModel<Scalar> m;
  const ServoModel<Scalar>& s = joint.servo;
  if (s.kind == ServoKind::SecondOrder) {
    m.n = 2;
    m.A << Scalar(0), Scalar(1), -s.omega_n * s.omega_n, Scalar(-2) * s.zeta * s.omega_n;
    m.B << Scalar(0), s.omega_n * s.omega_n;
  } else if (s.kind == ServoKind::FirstOrder) {
    m.n = 1;
    m.A(0, 0) = Scalar(-1) / s.tau;
    m.B(0, 0) = Scalar(1) / s.tau;
  }
  return m;
}

/// Servo derivatives (q̇, q̈) at `state` for a command clamped to the joint limits.
///
/// Limit semantics, shared with `tilt_servo_step` (docs/dynamics.md "Servo limits"): the joint
/// moves at most at qdot_max and stays within [q_min, q_max].
/// * FirstOrder: q̇ = sat((u − q)/τ, ±qdot_max).
/// * SecondOrder: the position moves at the saturated rate q̇_e = sat(q̇, ±qdot_max) (0 at a
///   position limit when moving outward); q̈ = ωn²(u − q) − 2ζωn q̇_e, except that the rate
///   state does not grow past ±qdot_max (q̈ = 0 there while it pushes outward).
/// * None returns (0, 0): q follows the command.
/// Run time: noexcept.
template <class Scalar>
Vector<Scalar, 2> tilt_servo_rate(const TiltJoint<Scalar>& joint, const TiltServoState<Scalar>& state,
                             Scalar q_cmd) noexcept {
  const Scalar u = std::min(std::max(q_cmd, joint.q_min), joint.q_max);
  const ServoModel<Scalar>& s = joint.servo;
  const Scalar lim = joint.qdot_max;
  Vector<Scalar, 2> r = Vector<Scalar, 2>::Zero();
  if (s.kind == ServoKind::SecondOrder) {
    Scalar qd = std::min(std::max(state.q_dot, -lim), lim);
    const Scalar qdd = s.omega_n * s.omega_n * (u - state.q) - Scalar(2) * s.zeta * s.omega_n * qd;
    if ((state.q >= joint.q_max && qd > Scalar(0)) || (state.q <= joint.q_min && qd < Scalar(0))) {
      qd = Scalar(0);
    }
    r(0) = qd;
    const bool at_top = state.q_dot >= lim && qdd > Scalar(0);
    const bool at_bottom = state.q_dot <= -lim && qdd < Scalar(0);
    r(1) = (at_top || at_bottom) ? Scalar(0) : qdd;
  } else if (s.kind == ServoKind::FirstOrder) {
    r(0) = std::min(std::max((u - state.q) / s.tau, -lim), lim);
  }
  return r;
}

/// A servo discretised once for a fixed sample time (design product of `discretize_tilt_servo`).
template <class Scalar = double>
struct DiscreteTiltServo {
  ServoKind kind = ServoKind::None;                         ///< the joint's servo model
  Matrix<Scalar, 2, 2> Ad = Matrix<Scalar, 2, 2>::Identity();  ///< ZOH state transition
  Matrix<Scalar, 2, 1> Bd = Matrix<Scalar, 2, 1>::Zero();      ///< ZOH input matrix
  Scalar Ts = Scalar(0);                                     ///< [s] sample time
  Scalar q_min = Scalar(0), q_max = Scalar(0), qdot_max = Scalar(0);  ///< joint limits
};

/// Discretises a joint's servo with the zero-order hold of core (`c2d_zoh`) at sample time Ts.
/// \return `InvalidArgument` when Ts <= 0 or not finite. Design time.
template <class Scalar>
Result<DiscreteTiltServo<Scalar>> discretize_tilt_servo(const TiltJoint<Scalar>& joint, Scalar Ts) {
  using Out = DiscreteTiltServo<Scalar>;
  if (!std::isfinite(static_cast<double>(Ts)) || !(Ts > Scalar(0))) {
    return Result<Out>::failure(
        Status::InvalidArgument,
        detail::format("discretize_tilt_servo: Ts = %g s must be finite and > 0", static_cast<double>(Ts)));
  }
  Out d;
  d.kind = joint.servo.kind;
  d.Ts = Ts;
  d.q_min = joint.q_min;
  d.q_max = joint.q_max;
  d.qdot_max = joint.qdot_max;
  const TiltServoLinearModel<Scalar> m = tilt_servo_linear_model(joint);
  if (m.n > 0) {
    auto z = c2d_zoh(m.A.topLeftCorner(m.n, m.n).eval(), m.B.topRows(m.n).eval(), Ts);
    if (!z.ok()) return detail::relabel_failure<Out>(z, "c2d_zoh", "discretize_tilt_servo");
    d.Ad.setZero();
    d.Bd.setZero();
    d.Ad.topLeftCorner(m.n, m.n) = z.value().A;
    d.Bd.topRows(m.n) = z.value().B;
  }
  return d;
}

/// One sample of the servo: exact ZOH response to the (clamped) command, then the rate limit
/// |Δq| <= qdot_max·Ts and the position limits (the rate is zeroed at a limit).
/// Run time: noexcept, no allocation. \return false when the command was not finite (state held).
template <class Scalar>
bool tilt_servo_step(const DiscreteTiltServo<Scalar>& servo, TiltServoState<Scalar>& state,
                Scalar q_cmd) noexcept {
  if (!std::isfinite(static_cast<double>(q_cmd))) return false;
  const Scalar u = std::min(std::max(q_cmd, servo.q_min), servo.q_max);
  const Scalar q0 = state.q;
  Scalar q1 = u, qd1 = (u - q0) / servo.Ts;
  if (servo.kind == ServoKind::SecondOrder) {
    q1 = servo.Ad(0, 0) * q0 + servo.Ad(0, 1) * state.q_dot + servo.Bd(0) * u;
    qd1 = servo.Ad(1, 0) * q0 + servo.Ad(1, 1) * state.q_dot + servo.Bd(1) * u;
  } else if (servo.kind == ServoKind::FirstOrder) {
    q1 = servo.Ad(0, 0) * q0 + servo.Bd(0) * u;
    qd1 = (q1 - q0) / servo.Ts;
  }
  const Scalar dq_max = servo.qdot_max * servo.Ts;
  if (q1 - q0 > dq_max) {
    q1 = q0 + dq_max;
    qd1 = std::min(qd1, servo.qdot_max);
  } else if (q0 - q1 > dq_max) {
    q1 = q0 - dq_max;
    qd1 = std::max(qd1, -servo.qdot_max);
  }
  qd1 = std::min(std::max(qd1, -servo.qdot_max), servo.qdot_max);
  if (q1 > servo.q_max) {
    q1 = servo.q_max;
    qd1 = std::min(qd1, Scalar(0));
  } else if (q1 < servo.q_min) {
    q1 = servo.q_min;
    qd1 = std::max(qd1, Scalar(0));
  }
  state.q = q1;
  state.q_dot = qd1;
  return true;
}

}  // namespace tiltctl
