#pragma once

/// \file
/// The one servo model of the library (docs/model.md §2.7, docs/dynamics.md "Servo model"):
/// none, first order (τ q̇ + q = u) or second order (q̈ = ωn²(u − q) − 2ζωn q̇, thesis eq 8.13),
/// with one angle/rate-limit semantics in three forms that agree with each other:
///   - `servo_linear_model`: A (2×2), B (2×1) in x = [q, q̇] (first order: n = 1, x = [q]);
///   - `servo_rate`: the continuous derivative (q̇, q̈) with the limits, for integration;
///   - `discretize_servo` + `servo_step`: the exact zero-order-hold step with the limits.
/// The tilt joints of dynamics (actuators.hpp wraps these for a `TiltJoint`), the bench servos
/// of eq 8.13 (bench/parameters.hpp, plant.hpp, linear_models.hpp) and the first-order lags of
/// sim/actuators.hpp all take this type.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "tiltctl/core/c2d.hpp"
#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"

namespace tiltctl {

/// Which model a servo follows (docs/model.md §2.7).
enum class ServoKind : std::uint8_t {
  None,         ///< ideal: q follows its command instantly
  FirstOrder,   ///< qdot = (q_cmd - q) / tau
  SecondOrder,  ///< qddot = omega_n^2 (q_cmd - q) - 2 zeta omega_n qdot (thesis eq 8.13)
};

/// Parameters of a servo with unit DC gain. Only the fields of its `kind` are used.
template <class Scalar = double>
struct ServoModel {
  ServoKind kind = ServoKind::None;  ///< which model
  Scalar tau = Scalar(0);            ///< [s] time constant (FirstOrder), > 0
  Scalar omega_n = Scalar(0);        ///< [rad/s] natural frequency (SecondOrder), > 0
  Scalar zeta = Scalar(0);           ///< [-] damping ratio (SecondOrder), > 0

  /// First-order servo with time constant `tau` [s].
  static ServoModel first_order(Scalar tau_s) noexcept {
    ServoModel m;
    m.kind = ServoKind::FirstOrder;
    m.tau = tau_s;
    return m;
  }
  /// Second-order servo s² + 2ζωn s + ωn² (thesis eq 8.13).
  static ServoModel second_order(Scalar omega_n_rad_s, Scalar zeta_) noexcept {
    ServoModel m;
    m.kind = ServoKind::SecondOrder;
    m.omega_n = omega_n_rad_s;
    m.zeta = zeta_;
    return m;
  }
  /// Second-order servo from its characteristic polynomial s² + a1 s + a0 as the thesis prints
  /// it (eq 8.13: a0 = ωn² [1/s²], a1 = 2ζωn [1/s]): ωn = √a0, ζ = a1 / (2√a0). `wn2()` and
  /// `two_zeta_wn()` give the printed numbers back to within an ulp or two.
  static ServoModel from_polynomial(Scalar wn2_, Scalar two_zeta_wn_) noexcept {
    using std::sqrt;
    const Scalar wn = sqrt(wn2_);
    return second_order(wn, two_zeta_wn_ / (Scalar(2) * wn));
  }

  /// ωn² [1/s²] (SecondOrder): the stiffness term of eq 8.13.
  Scalar wn2() const noexcept { return omega_n * omega_n; }
  /// 2ζωn [1/s] (SecondOrder): the damping term of eq 8.13.
  Scalar two_zeta_wn() const noexcept { return Scalar(2) * zeta * omega_n; }

  /// Same model in another scalar type.
  template <class NewScalar>
  ServoModel<NewScalar> cast() const noexcept {
    ServoModel<NewScalar> m;
    m.kind = kind;
    m.tau = static_cast<NewScalar>(tau);
    m.omega_n = static_cast<NewScalar>(omega_n);
    m.zeta = static_cast<NewScalar>(zeta);
    return m;
  }
};

/// The angle and rate limits a servo obeys. The default has none (every bound infinite).
template <class Scalar = double>
struct ServoLimits {
  Scalar q_min = -std::numeric_limits<Scalar>::infinity();    ///< [rad] lower angle, <= q_max
  Scalar q_max = std::numeric_limits<Scalar>::infinity();     ///< [rad] upper angle
  Scalar qdot_max = std::numeric_limits<Scalar>::infinity();  ///< [rad/s] rate limit, > 0
};

/// State of one servo.
template <class Scalar = double>
struct TiltServoState {
  Scalar q = Scalar(0);      ///< [rad] angle
  Scalar q_dot = Scalar(0);  ///< [rad/s] rate (SecondOrder; FirstOrder: the last rate)
};

/// A servo's linear model: x = [q, q̇] (SecondOrder) or x = [q] (FirstOrder, n = 1; the
/// second row and column are zero), input the commanded angle. None has n = 0.
template <class Scalar = double>
struct TiltServoLinearModel {
  int n = 0;                                              ///< states used (0, 1, 2)
  Matrix<Scalar, 2, 2> A = Matrix<Scalar, 2, 2>::Zero();  ///< [[0,1],[−ωn²,−2ζωn]] or [[−1/τ]]
  Matrix<Scalar, 2, 1> B = Matrix<Scalar, 2, 1>::Zero();  ///< [0; ωn²] or [1/τ]
};

/// The linear model of a servo, without its limits (thesis eq 8.13 for SecondOrder, whose
/// poles −ζωn ± jωn√(1−ζ²) are −4.07 ± 3.48j for the thesis servo). Run time: noexcept.
template <class Scalar>
TiltServoLinearModel<Scalar> servo_linear_model(const ServoModel<Scalar>& s) noexcept {
  TiltServoLinearModel<Scalar> m;
  if (s.kind == ServoKind::SecondOrder) {
    m.n = 2;
    m.A << Scalar(0), Scalar(1), -s.wn2(), -s.two_zeta_wn();
    m.B << Scalar(0), s.wn2();
  } else if (s.kind == ServoKind::FirstOrder) {
    m.n = 1;
    m.A(0, 0) = Scalar(-1) / s.tau;
    m.B(0, 0) = Scalar(1) / s.tau;
  }
  return m;
}

/// Servo derivatives (q̇, q̈) at `state` for a command clamped to [q_min, q_max].
///
/// Limit semantics, shared with `servo_step` (docs/dynamics.md "Servo model"): the servo
/// moves at most at qdot_max and stays within [q_min, q_max].
/// * FirstOrder: q̇ = sat((u − q)/τ, ±qdot_max); q̈ = 0.
/// * SecondOrder: the angle moves at the saturated rate q̇_e = sat(q̇, ±qdot_max) (0 at an angle
///   limit when moving outward); q̈ = ωn²(u − q) − 2ζωn q̇_e, except that the rate state does
///   not grow past ±qdot_max (q̈ = 0 there while it pushes outward).
/// * None returns (0, 0): q follows the command.
/// With `ServoLimits{}` (no limits) this is the linear model's A x + B u exactly.
/// Run time: noexcept.
template <class Scalar>
Vector<Scalar, 2> servo_rate(const ServoModel<Scalar>& s, const ServoLimits<Scalar>& limits,
                             const TiltServoState<Scalar>& state, Scalar q_cmd) noexcept {
  const Scalar u = std::min(std::max(q_cmd, limits.q_min), limits.q_max);
  const Scalar lim = limits.qdot_max;
  Vector<Scalar, 2> r = Vector<Scalar, 2>::Zero();
  if (s.kind == ServoKind::SecondOrder) {
    Scalar qd = std::min(std::max(state.q_dot, -lim), lim);
    const Scalar qdd = s.wn2() * (u - state.q) - s.two_zeta_wn() * qd;
    if ((state.q >= limits.q_max && qd > Scalar(0)) ||
        (state.q <= limits.q_min && qd < Scalar(0))) {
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

/// A servo discretised once for a fixed sample time (design product of `discretize_servo`).
template <class Scalar = double>
struct DiscreteTiltServo {
  ServoKind kind = ServoKind::None;                            ///< the servo's model
  Matrix<Scalar, 2, 2> Ad = Matrix<Scalar, 2, 2>::Identity();  ///< ZOH state transition
  Matrix<Scalar, 2, 1> Bd = Matrix<Scalar, 2, 1>::Zero();      ///< ZOH input matrix
  Scalar Ts = Scalar(0);                                       ///< [s] sample time
  Scalar q_min = Scalar(0), q_max = Scalar(0), qdot_max = Scalar(0);  ///< the limits
};

/// Discretises a servo with the zero-order hold of core (`c2d_zoh`) at sample time Ts.
/// \return `InvalidArgument` when Ts <= 0 or not finite. Design time.
template <class Scalar>
Result<DiscreteTiltServo<Scalar>> discretize_servo(const ServoModel<Scalar>& servo,
                                                   const ServoLimits<Scalar>& limits, Scalar Ts) {
  using Out = DiscreteTiltServo<Scalar>;
  if (!std::isfinite(static_cast<double>(Ts)) || !(Ts > Scalar(0))) {
    return Result<Out>::failure(
        Status::InvalidArgument,
        detail::format("discretize_servo: Ts = %g s must be finite and > 0", static_cast<double>(Ts)));
  }
  Out d;
  d.kind = servo.kind;
  d.Ts = Ts;
  d.q_min = limits.q_min;
  d.q_max = limits.q_max;
  d.qdot_max = limits.qdot_max;
  const TiltServoLinearModel<Scalar> m = servo_linear_model(servo);
  if (m.n > 0) {
    auto z = c2d_zoh(m.A.topLeftCorner(m.n, m.n).eval(), m.B.topRows(m.n).eval(), Ts);
    if (!z.ok()) return detail::relabel_failure<Out>(z, "c2d_zoh", "discretize_servo");
    d.Ad.setZero();
    d.Bd.setZero();
    d.Ad.topLeftCorner(m.n, m.n) = z.value().A;
    d.Bd.topRows(m.n) = z.value().B;
  }
  return d;
}

/// One sample of the servo: exact ZOH response to the (clamped) command, then the rate limit
/// |Δq| <= qdot_max·Ts and the angle limits (the rate is zeroed at a limit). None: q = u and
/// q̇ = Δq/Ts. Run time: noexcept, no allocation.
/// \return false when the command was not finite (state held).
template <class Scalar>
bool servo_step(const DiscreteTiltServo<Scalar>& servo, TiltServoState<Scalar>& state,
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
