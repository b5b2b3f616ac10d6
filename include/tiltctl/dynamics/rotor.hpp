#pragma once

/// \file
/// One rotor of a multicopter: where it sits, how it is mounted, how it spins, its propeller
/// constants, and its 0–2 tilt joints (docs/model.md §2.1–2.5, §3). Design time.

#include <array>
#include <cmath>
#include <string>

#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/detail/rotation.hpp"
#include "tiltctl/dynamics/tilt_joint.hpp"

namespace tiltctl {

/// Propeller and motor constants of one rotor (SI). Defaults: docs/dynamics.md "Vehicle files".
template <class Scalar = double>
struct RotorCoefficients {
  Scalar k_f = Scalar(1.0e-5);      ///< [N s^2] thrust f = k_f Ω|Ω| (docs/model.md §2.2), > 0
  Scalar k_m = Scalar(1.6e-7);      ///< [N m s^2] drag torque k_m Ω|Ω| (eq 2.4), >= 0
  Scalar I_rotor = Scalar(3.0e-5);  ///< [kg m^2] spin-axis inertia, propeller + bell, >= 0
  Scalar omega_min = Scalar(0);     ///< [rad/s] lowest speed, >= 0
  Scalar omega_max = Scalar(1500);  ///< [rad/s] highest speed, > omega_min
  Scalar tau_up = Scalar(0.05);     ///< [s] motor time constant when speeding up, > 0
  Scalar tau_down = Scalar(0.05);   ///< [s] motor time constant when slowing down, > 0
};

/// A rotor: geometry, spin direction, constants and tilt chain (docs/model.md §3 `RotorSpec`).
///
/// The thrust axis in the body frame is a_i = R_i e3 with R_i = R_mount · Π_j Rot(e_ij, q_ij)
/// (eq 2.1); its spin vector is σ_i Ω_i a_i with Ω_i >= 0 (eq 2.5).
template <class Scalar = double>
struct RotorSpec {
  /// [m] p_i: from the CG to the rotor (to the first tilt joint's pivot), body FLU.
  Vector<Scalar, 3> position = Vector<Scalar, 3>::Zero();
  /// R0_i = R_BM at zero tilt: its z column is the thrust axis, its x column the arm direction.
  Matrix<Scalar, 3, 3> R_mount = Matrix<Scalar, 3, 3>::Identity();
  int sigma = 1;  ///< +1: spin vector along the thrust axis (CCW seen from above); -1: against
  RotorCoefficients<Scalar> coefficients{};  ///< k_f, k_m, I_rotor, speed limits, motor τ
  std::array<TiltJoint<Scalar>, 2> joints{};  ///< the tilt chain; only the first num_joints count
  int num_joints = 0;                         ///< 0, 1 or 2

  /// κ_i = k_m / k_f [m]: drag torque per newton of thrust (eq 2.4).
  Scalar kappa() const noexcept { return coefficients.k_m / coefficients.k_f; }
  /// Thrust axis at zero tilt, body FLU (unit).
  Vector<Scalar, 3> axis0() const noexcept { return R_mount.col(2); }

  /// Same rotor in another scalar type.
  template <class NewScalar>
  RotorSpec<NewScalar> cast() const {
    RotorSpec<NewScalar> r;
    r.position = position.template cast<NewScalar>();
    r.R_mount = R_mount.template cast<NewScalar>();
    r.sigma = sigma;
    r.coefficients.k_f = static_cast<NewScalar>(coefficients.k_f);
    r.coefficients.k_m = static_cast<NewScalar>(coefficients.k_m);
    r.coefficients.I_rotor = static_cast<NewScalar>(coefficients.I_rotor);
    r.coefficients.omega_min = static_cast<NewScalar>(coefficients.omega_min);
    r.coefficients.omega_max = static_cast<NewScalar>(coefficients.omega_max);
    r.coefficients.tau_up = static_cast<NewScalar>(coefficients.tau_up);
    r.coefficients.tau_down = static_cast<NewScalar>(coefficients.tau_down);
    for (std::size_t j = 0; j < 2; ++j) r.joints[j] = joints[j].template cast<NewScalar>();
    r.num_joints = num_joints;
    return r;
  }
};

/// The thesis form (eqs 3.1–3.8): rotor at d = (L cos γ, L sin γ, z), R_mount = Rz(γ), so the
/// mount x axis is the arm and the thrust is body-up at zero tilt.
/// \param gamma [rad] arm azimuth from body x, \param L [m] arm length (>= 0), \param z [m]
/// height of the rotor above the CG, \param sigma ±1.
template <class Scalar>
Result<RotorSpec<Scalar>> rotor_from_arm(Scalar gamma, Scalar L, Scalar z, int sigma,
                                         const RotorCoefficients<Scalar>& coefficients = {}) {
  if (!std::isfinite(static_cast<double>(gamma)) || !std::isfinite(static_cast<double>(L)) ||
      !std::isfinite(static_cast<double>(z)) || !(L >= Scalar(0))) {
    return Result<RotorSpec<Scalar>>::failure(
        Status::InvalidArgument,
        detail::format("rotor_from_arm: gamma = %g, L = %g, z = %g; all must be finite and L >= 0",
                       static_cast<double>(gamma), static_cast<double>(L),
                       static_cast<double>(z)));
  }
  RotorSpec<Scalar> r;
  r.position << L * std::cos(gamma), L * std::sin(gamma), z;
  r.R_mount = detail::rotation_z(gamma);
  r.sigma = sigma;
  r.coefficients = coefficients;
  return r;
}

/// The PX4-like form: rotor at `position` with thrust axis `axis` (body FLU, any length > 0).
/// The mount x axis is the direction from the CG to the rotor projected onto the rotor plane
/// (docs/dynamics.md), or body x (then y) when that projection vanishes.
template <class Scalar>
Result<RotorSpec<Scalar>> rotor_from_axis(const Vector<Scalar, 3>& position,
                                          const Vector<Scalar, 3>& axis, int sigma,
                                          const RotorCoefficients<Scalar>& coefficients = {}) {
  using V3 = Vector<Scalar, 3>;
  const double n = static_cast<double>(axis.norm());
  if (!position.allFinite() || !axis.allFinite() || !(n > 1e-9)) {
    return Result<RotorSpec<Scalar>>::failure(
        Status::InvalidArgument,
        detail::format("rotor_from_axis: axis (%g, %g, %g) at position (%g, %g, %g) must be finite "
                       "and of non-zero length (it is the thrust direction)",
                       static_cast<double>(axis.x()), static_cast<double>(axis.y()),
                       static_cast<double>(axis.z()), static_cast<double>(position.x()),
                       static_cast<double>(position.y()), static_cast<double>(position.z())));
  }
  const V3 z = axis / axis.norm();
  V3 x = position - z * z.dot(position);
  if (static_cast<double>(x.norm()) < 1e-9) x = V3::UnitX() - z * z.x();
  if (static_cast<double>(x.norm()) < 1e-6) x = V3::UnitY() - z * z.y();
  x.normalize();
  RotorSpec<Scalar> r;
  r.position = position;
  r.R_mount.col(0) = x;
  r.R_mount.col(1) = z.cross(x);
  r.R_mount.col(2) = z;
  r.sigma = sigma;
  r.coefficients = coefficients;
  return r;
}

/// Appends a tilt joint to the rotor's chain (at most two); validation is left to make_vehicle.
/// \return false (rotor unchanged) when the rotor already has two joints.
template <class Scalar>
bool add_tilt_joint(RotorSpec<Scalar>& rotor, const TiltJoint<Scalar>& joint) noexcept {
  if (rotor.num_joints < 0 || rotor.num_joints >= 2) return false;
  rotor.joints[static_cast<std::size_t>(rotor.num_joints)] = joint;
  ++rotor.num_joints;
  return true;
}

}  // namespace tiltctl
