#pragma once

/// \file
/// Trim at a commanded attitude and acceleration (docs/dynamics.md "Trim"): the thrusts and
/// tilt-actuator positions, within every limit, at which the rotor wrench holds the attitude
/// R_WB = Rz(yaw) Ry(pitch) Rx(roll) while the vehicle accelerates at a_W under gravity and a
/// constant external force F_ext (e.g. wind), and the body rate ω stays constant:
///
///   F_B(u) = R_WBᵀ (m (a_W + g e3) − F_ext),      M_B(u, ω) = ω × J ω        (docs/model.md §2.6)
///
/// with the rotor wrench of `rotor_wrench` (thrust, thrust moment, drag torque and, when ω ≠ 0,
/// the gyroscopic torque; Ω̇ = q̇ = 0). Among the solutions it returns the one that minimises
/// ½ Σ (f_i / f_ref)² + ½ w Σ (s_k − c_k)² (f_ref = m g / Nr, s_k the actuator positions, c_k
/// the centres of their ranges, w = `TrimSettings::tilt_weight`, 0 by default: minimum Σ f²).
/// Vehicles whose wrench map has rank < 6 (quad X, hexa, tri, bi-copter) cannot hold a
/// commanded roll and pitch: their trim frees roll and pitch (yaw stays commanded) and says so.
/// Design time; computed in double for any Scalar.

#include <cmath>
#include <string>

#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/detail/trim_solve.hpp"
#include "tiltctl/dynamics/tilt_coupling.hpp"
#include "tiltctl/dynamics/vehicle.hpp"
#include "tiltctl/dynamics/wrench.hpp"

namespace tiltctl {

/// What the trim must achieve. Frames: world ENU, body FLU.
struct TrimTarget {
  double roll = 0.0;   ///< [rad] φ of R_WB = Rz(ψ) Ry(θ) Rx(φ)
  double pitch = 0.0;  ///< [rad] θ
  double yaw = 0.0;    ///< [rad] ψ
  /// [m/s^2] commanded linear acceleration of the CG, in W.
  Vector<double, 3> accel_W = Vector<double, 3>::Zero();
  /// [N] constant external force on the body (wind, a tether), in W.
  Vector<double, 3> force_ext_W = Vector<double, 3>::Zero();
  /// [rad/s] body rate, held constant (ω̇ = 0: M_B = ω × J ω, with the rotors' gyroscopic
  /// torque). With ω ≠ 0 the attitude moves: the trim is the balance at this instant.
  Vector<double, 3> omega_B = Vector<double, 3>::Zero();
  /// [m/s] velocity of the CG in W. The library has no aerodynamic drag model, so it does not
  /// enter the balance; it is carried into the trim (and its linearisation) as the operating
  /// point.
  Vector<double, 3> velocity_W = Vector<double, 3>::Zero();

  /// Hover in place at (roll, pitch, yaw) [rad]: a = 0, no external force, ω = 0, v = 0.
  static TrimTarget attitude(double roll_, double pitch_, double yaw_ = 0.0) {
    TrimTarget t;
    t.roll = roll_;
    t.pitch = pitch_;
    t.yaw = yaw_;
    return t;
  }
};

/// Options of `trim`.
struct TrimSettings {
  /// w >= 0: weight of ½ Σ (s_k − c_k)² [rad^-2] against ½ Σ (f_i/f_ref)². 0: minimum Σ f²
  /// (tilts only as far as they lower it); large (e.g. 1e3): closest to centred tilts.
  double tilt_weight = 0.0;
  /// Wrench terms of the balance; spin_up is irrelevant (Ω̇ = 0), gyroscopic only acts when
  /// ω ≠ 0.
  WrenchTerms terms = WrenchTerms{};
  int max_iterations = 100;  ///< SQP iterations per solve
  double tolerance = 1e-11;  ///< on ||residual|| / (m g)
  /// Return a trim that violates a limit (feasible = false, `note` names the limit) instead of
  /// `Status::Infeasible`: the thrusts that would be needed with the tilts inside their limits.
  bool allow_limit_violation = false;
};

/// A trim (see the file comment). R_WB = Rz(yaw) Ry(pitch) Rx(roll).
template <class Scalar, int Nr>
struct Trim {
  Vector<Scalar, Nr> f = Vector<Scalar, Nr>::Zero();        ///< [N] thrusts
  Vector<Scalar, Nr> Omega = Vector<Scalar, Nr>::Zero();    ///< [rad/s] rotor speeds
  Matrix<Scalar, Nr, 2> q = Matrix<Scalar, Nr, 2>::Zero();  ///< [rad] joint angles (i, j)
  /// Tilt-actuator positions (`TiltActuatorMap` numbering; first `num_actuators` used);
  /// q = g s + b holds exactly (coupled joints move together).
  Vector<Scalar, 2 * Nr> s = Vector<Scalar, 2 * Nr>::Zero();
  int num_actuators = 0;     ///< tilt actuators of the vehicle
  Scalar roll = Scalar(0);   ///< [rad] φ (commanded, or the one the thrust needs)
  Scalar pitch = Scalar(0);  ///< [rad] θ
  Scalar yaw = Scalar(0);    ///< [rad] ψ (always the commanded one)
  Vector<Scalar, 3> accel_W = Vector<Scalar, 3>::Zero();      ///< [m/s^2] of the target
  Vector<Scalar, 3> force_ext_W = Vector<Scalar, 3>::Zero();  ///< [N] of the target
  Vector<Scalar, 3> omega_B = Vector<Scalar, 3>::Zero();      ///< [rad/s] of the target
  Vector<Scalar, 3> velocity_W = Vector<Scalar, 3>::Zero();   ///< [m/s] of the target
  /// The wrench map [∂w/∂f, ∂w/∂s] has rank 6: any attitude can be commanded.
  bool fully_actuated = true;
  /// The commanded roll and pitch are held (false: underactuated, see `note`).
  bool attitude_held = true;
  /// Within every limit: kf ω_min² <= f <= kf ω_max², s_min <= s <= s_max (always true unless
  /// TrimSettings::allow_limit_violation).
  bool feasible = true;
  /// "" or what the caller should know: the attitude an underactuated vehicle needs, or the
  /// limit an infeasible trim violates and by how much.
  std::string note;
  double residual = 0.0;  ///< [N, N m] ||w(f, q, ω) − w_required|| of the nonlinear balance
  int iterations = 0;     ///< SQP iterations

  /// R_WB = Rz(yaw) Ry(pitch) Rx(roll).
  Matrix<Scalar, 3, 3> R_WB() const {
    return detail::trim_rotation(static_cast<double>(roll), static_cast<double>(pitch),
                                 static_cast<double>(yaw))
        .template cast<Scalar>();
  }
};

/// Trims `vehicle` for `target` (see the file comment and docs/dynamics.md "Trim").
///
/// Seed: least-squares thrusts at centred tilts; then SQP steps (the bundled active-set QP on
/// the linearised balance, with the bounds) until ||residual|| <= tolerance · m g and the step
/// vanishes; a Gauss–Newton step within the bounds replaces a QP whose linearisation is
/// infeasible.
/// \return the trim; `Infeasible` when no trim within the limits exists, with a message naming
///   the binding limit and by how much ("thrust of rotor 2 would be -0.26 N, below its minimum
///   0 N ...; with the thrusts in range, rotor 1, tilt joint 1 would need 0.541 rad, beyond its
///   limit 0.524 rad"); `InvalidArgument` for a non-finite target or bad settings.
/// \note Design time (allocates).
template <class Scalar, int Nr>
Result<Trim<Scalar, Nr>> trim(const Vehicle<Scalar, Nr>& vehicle, const TrimTarget& target,
                              const TrimSettings& settings = {}) {
  using Out = Trim<Scalar, Nr>;
  auto fail = [](Status st, const std::string& e) { return Result<Out>::failure(st, "trim: " + e); };
  if (!std::isfinite(target.roll) || !std::isfinite(target.pitch) || !std::isfinite(target.yaw) ||
      !target.accel_W.allFinite() || !target.force_ext_W.allFinite() ||
      !target.omega_B.allFinite() || !target.velocity_W.allFinite()) {
    return fail(Status::InvalidArgument,
                "the target has non-finite entries (roll, pitch, yaw, accel_W, force_ext_W, "
                "omega_B, velocity_W)");
  }
  if (!(settings.tilt_weight >= 0.0) || !std::isfinite(settings.tilt_weight) ||
      settings.max_iterations < 1 || !(settings.tolerance > 0.0)) {
    return fail(Status::InvalidArgument,
                detail::format("settings: tilt_weight = %g must be finite and >= 0, "
                               "max_iterations = %d >= 1, tolerance = %g > 0",
                               settings.tilt_weight, settings.max_iterations, settings.tolerance));
  }
  const Vehicle<double, Nr> v = vehicle.template cast<double>();
  auto map = make_tilt_actuator_map(v);
  if (!map.ok()) return detail::relabel_failure<Out>(map, "make_tilt_actuator_map", "trim");
  detail::TrimProblem<Nr> P;
  P.v = &v;
  P.map = map.value();
  P.roll = target.roll;
  P.pitch = target.pitch;
  P.yaw = target.yaw;
  P.c_W = v.mass * (target.accel_W + v.gravity * Vector<double, 3>::UnitZ()) - target.force_ext_W;
  P.omega = target.omega_B;
  P.terms = settings.terms;
  P.tilt_weight = settings.tilt_weight;
  P.tol = settings.tolerance;
  P.max_iterations = settings.max_iterations;
  detail::init_trim_problem(P);
  if (!(P.c_W.norm() > 0.0) && !P.fully_actuated) {
    return fail(Status::Infeasible,
                "the rotors must produce no force (m (a + g e3) = F_ext): an underactuated "
                "vehicle has no thrust direction to follow");
  }
  detail::TrimOutcome<Nr> o = detail::solve_trim(P, settings.allow_limit_violation);
  if (o.status != Status::Ok) return fail(o.status, o.message);
  Out out;
  for (int i = 0; i < Nr; ++i) {
    out.f(i) = static_cast<Scalar>(o.f(i));
    out.Omega(i) = static_cast<Scalar>(o.Omega(i));
  }
  out.q = o.q.template cast<Scalar>();
  out.s = o.s.template cast<Scalar>();
  out.num_actuators = P.K;
  out.roll = static_cast<Scalar>(o.roll);
  out.pitch = static_cast<Scalar>(o.pitch);
  out.yaw = static_cast<Scalar>(target.yaw);
  out.accel_W = target.accel_W.template cast<Scalar>();
  out.force_ext_W = target.force_ext_W.template cast<Scalar>();
  out.omega_B = target.omega_B.template cast<Scalar>();
  out.velocity_W = target.velocity_W.template cast<Scalar>();
  out.fully_actuated = P.fully_actuated;
  out.attitude_held = P.fully_actuated;
  out.feasible = o.feasible;
  out.note = o.message;
  out.residual = o.residual;
  out.iterations = o.iterations;
  return out;
}

}  // namespace tiltctl
