#pragma once

/// \file
/// Actuator models (docs/model.md §2.7, thesis ch. VI/VIII): first-order motors with separate
/// up/down time constants, and the tilt servos of the joints: the shared `ServoModel`
/// (servo_model.hpp: none / first order / second order, eq 8.13) with the joint's position and
/// rate limits. Continuous models for simulation and linearisation, and exact zero-order-hold
/// steps for run time.

#include <algorithm>
#include <cmath>

#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/rotor.hpp"
#include "tiltctl/dynamics/servo_model.hpp"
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

/// The joint's angle and rate limits as the servo model takes them.
template <class Scalar>
ServoLimits<Scalar> servo_limits(const TiltJoint<Scalar>& joint) noexcept {
  ServoLimits<Scalar> l;
  l.q_min = joint.q_min;
  l.q_max = joint.q_max;
  l.qdot_max = joint.qdot_max;
  return l;
}

/// The linear model of a joint's servo: `servo_linear_model(joint.servo)` (docs/model.md §2.7;
/// thesis eq 8.13 for SecondOrder, poles −4.07 ± 3.48j for the thesis servo, test T9).
template <class Scalar>
TiltServoLinearModel<Scalar> tilt_servo_linear_model(const TiltJoint<Scalar>& joint) noexcept {
  return servo_linear_model(joint.servo);
}

/// Servo derivatives (q̇, q̈) of a joint: `servo_rate` with the joint's limits (semantics in
/// servo_model.hpp and docs/dynamics.md "Servo model"). Run time: noexcept.
template <class Scalar>
Vector<Scalar, 2> tilt_servo_rate(const TiltJoint<Scalar>& joint,
                                  const TiltServoState<Scalar>& state, Scalar q_cmd) noexcept {
  return servo_rate(joint.servo, servo_limits(joint), state, q_cmd);
}

/// Discretises a joint's servo with its limits (`discretize_servo`) at sample time Ts.
/// \return `InvalidArgument` when Ts <= 0 or not finite. Design time.
template <class Scalar>
Result<DiscreteTiltServo<Scalar>> discretize_tilt_servo(const TiltJoint<Scalar>& joint, Scalar Ts) {
  auto d = discretize_servo(joint.servo, servo_limits(joint), Ts);
  if (!d.ok()) {
    return detail::relabel_failure<DiscreteTiltServo<Scalar>>(d, "discretize_servo",
                                                              "discretize_tilt_servo");
  }
  return d;
}

/// One sample of a joint's discretised servo: `servo_step`. Run time: noexcept, no allocation.
/// \return false when the command was not finite (state held).
template <class Scalar>
bool tilt_servo_step(const DiscreteTiltServo<Scalar>& servo, TiltServoState<Scalar>& state,
                     Scalar q_cmd) noexcept {
  return servo_step(servo, state, q_cmd);
}

}  // namespace tiltctl
