#pragma once

/// \file
/// Hover trim (docs/model.md §2.9): thrusts, tilt angles and, where no level trim exists, roll
/// and pitch such that the static rotor wrench balances gravity with v = ω = 0. Design time.

#include <cmath>
#include <string>

#include <Eigen/QR>

#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/vehicle.hpp"
#include "tiltctl/dynamics/wrench.hpp"
#include "tiltctl/dynamics/wrench_jacobians.hpp"

namespace tiltctl {

/// Options of `hover_trim`.
struct HoverTrimSettings {
  /// Try a level attitude first and free roll/pitch only when no level trim exists (true), or
  /// always keep the attitude level (false: fail instead).
  bool free_attitude_if_needed = true;
  int max_iterations = 50;     ///< Gauss–Newton iterations per attempt
  double tolerance = 1e-12;    ///< on ||residual|| / (m g)
};

/// A hover equilibrium. R_WB = Rz(ψ) Ry(pitch) Rx(roll) for any yaw ψ.
template <class Scalar, int Nr>
struct HoverTrim {
  Vector<Scalar, Nr> f = Vector<Scalar, Nr>::Zero();          ///< [N] thrusts
  Vector<Scalar, Nr> Omega = Vector<Scalar, Nr>::Zero();      ///< [rad/s] rotor speeds
  Matrix<Scalar, Nr, 2> q = Matrix<Scalar, Nr, 2>::Zero();    ///< [rad] tilt angles
  Scalar roll = Scalar(0);   ///< [rad] φ
  Scalar pitch = Scalar(0);  ///< [rad] θ
  bool level = true;         ///< the trim is level (roll = pitch = 0 imposed)
  /// Within every limit: f >= 0, omega_min <= Ω <= omega_max, q_min <= q <= q_max.
  bool feasible = true;
  std::string limits_note;   ///< which limit is violated when !feasible ("" otherwise)
  double residual = 0.0;     ///< [N, N m] ||B(q) f − [0; m g Rᵀ e3]||
  int iterations = 0;        ///< Gauss–Newton iterations used
};

namespace detail {

/// Gauss–Newton with minimum-norm steps from z0 = (m g / Nr, 0, 0, 0): unknowns are the
/// thrusts, the present joints and (when `free`) roll and pitch.
template <int Nr>
bool hover_gauss_newton(const Vehicle<double, Nr>& v, bool free, const HoverTrimSettings& s,
                        HoverTrim<double, Nr>& t) {
  const Eigen::Index n = Nr + v.num_tilt_joints() + (free ? 2 : 0);
  const double mg = v.mass * v.gravity;
  t.f.setConstant(mg / Nr);
  t.q.setZero();
  t.roll = t.pitch = 0.0;
  t.level = !free;
  RotorState<double, Nr> st;
  WrenchJacobians<double, Nr> J;
  Matrix<double, 6, Nr> B;
  MatrixX<double> Jz(6, n);
  for (int it = 0; it <= s.max_iterations; ++it) {
    for (int i = 0; i < Nr; ++i) {
      st.Omega(i) = rotor_speed_for_thrust(v.rotors[static_cast<std::size_t>(i)], t.f(i));
    }
    st.q = t.q;
    effectiveness(v, st.q, B);
    const double cf = std::cos(t.roll), sf = std::sin(t.roll), ct = std::cos(t.pitch),
                 sp = std::sin(t.pitch);
    Vector<double, 6> r = B * t.f;
    r.tail<3>() -= mg * Vector<double, 3>(-sp, sf * ct, cf * ct);  // m g Rᵀ e3
    t.residual = r.norm();
    t.iterations = it;
    if (t.residual <= s.tolerance * mg) return true;
    if (it == s.max_iterations) break;
    wrench_jacobians(v, WrenchTerms::static_only(), st, Vector<double, 3>::Zero().eval(), J);
    Jz.leftCols(Nr) = J.J_w_f;
    Eigen::Index c = Nr;
    for (int i = 0; i < Nr; ++i) {
      for (int j = 0; j < v.rotors[static_cast<std::size_t>(i)].num_joints; ++j) {
        Jz.col(c++) = J.J_w_q.col(2 * i + j);
      }
    }
    if (free) {
      Jz.col(c).setZero();
      Jz.col(c).tail<3>() = -mg * Vector<double, 3>(0.0, cf * ct, -sf * ct);
      Jz.col(c + 1).setZero();
      Jz.col(c + 1).tail<3>() = -mg * Vector<double, 3>(-ct, -sf * sp, -cf * sp);
    }
    const VectorX<double> dz = Jz.completeOrthogonalDecomposition().solve(-r);
    t.f += dz.head(Nr);
    c = Nr;
    for (int i = 0; i < Nr; ++i) {
      for (int j = 0; j < v.rotors[static_cast<std::size_t>(i)].num_joints; ++j) t.q(i, j) += dz(c++);
    }
    if (free) {
      t.roll += dz(c);
      t.pitch += dz(c + 1);
    }
  }
  return false;
}

}  // namespace detail

/// Hover trim of a vehicle: solves B(q) f = [0; m g Rᵀ e3] (docs/model.md §2.9) by Gauss–Newton
/// with minimum-norm steps from the preferred point f = m g / Nr, q = 0, level. When no level
/// trim exists (e.g. a tri-copter with a tilted tail) roll and pitch become unknowns.
/// Computed in double for any Scalar.
/// \return the trim (check `feasible` for the actuator limits); `Infeasible` when no
///         equilibrium was found. \note Design time.
template <class Scalar, int Nr>
Result<HoverTrim<Scalar, Nr>> hover_trim(const Vehicle<Scalar, Nr>& vehicle,
                                         const HoverTrimSettings& settings = {}) {
  using Out = HoverTrim<Scalar, Nr>;
  const Vehicle<double, Nr> v = vehicle.template cast<double>();
  HoverTrim<double, Nr> t;
  bool found = detail::hover_gauss_newton(v, false, settings, t);
  if (!found && settings.free_attitude_if_needed) {
    found = detail::hover_gauss_newton(v, true, settings, t);
  }
  if (!found) {
    return Result<Out>::failure(
        Status::Infeasible,
        detail::format("hover_trim: no hover equilibrium found (residual %.3g after %d "
                       "iterations%s); the rotors cannot balance gravity without a net moment",
                       t.residual, t.iterations,
                       settings.free_attitude_if_needed ? ", roll and pitch free" : ", level only"));
  }
  Out out;
  for (int i = 0; i < Nr; ++i) {
    const RotorSpec<double>& r = v.rotors[static_cast<std::size_t>(i)];
    const double Om = rotor_speed_for_thrust(r, t.f(i));
    out.f(i) = static_cast<Scalar>(t.f(i));
    out.Omega(i) = static_cast<Scalar>(Om);
    if (out.feasible && (t.f(i) < 0.0 || Om < r.coefficients.omega_min || Om > r.coefficients.omega_max)) {
      out.feasible = false;
      out.limits_note = detail::format("rotor %d: thrust %.6g N (speed %.6g rad/s) outside "
                                       "[%g, %g] rad/s",
                                       i + 1, t.f(i), Om, r.coefficients.omega_min,
                                       r.coefficients.omega_max);
    }
    for (int j = 0; j < r.num_joints; ++j) {
      const TiltJoint<double>& jt = r.joints[static_cast<std::size_t>(j)];
      out.q(i, j) = static_cast<Scalar>(t.q(i, j));
      const double slack = 1e-12;
      if (out.feasible && (t.q(i, j) < jt.q_min - slack || t.q(i, j) > jt.q_max + slack)) {
        out.feasible = false;
        out.limits_note = detail::format("rotor %d, tilt joint %d: angle %.6g rad outside [%g, %g]",
                                         i + 1, j + 1, t.q(i, j), jt.q_min, jt.q_max);
      }
    }
  }
  out.roll = static_cast<Scalar>(t.roll);
  out.pitch = static_cast<Scalar>(t.pitch);
  out.level = t.level;
  out.residual = t.residual;
  out.iterations = t.iterations;
  return out;
}

}  // namespace tiltctl
