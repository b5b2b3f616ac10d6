#pragma once

/// \file
/// Adapters between tiltctl's frames (body FLU, world ENU) and PX4/ArduPilot's (body FRD,
/// world NED), and PX4's and rotorpy's rotor parameters (docs/model.md §3). The library itself
/// never uses FRD or NED.
///
/// Body vectors (positions, axes, forces, torques): v_FLU = S v_FRD, S = diag(1, −1, −1), a
/// proper rotation, so torques map like forces. World vectors: v_ENU = P v_NED,
/// P = [[0,1,0],[1,0,0],[0,0,−1]]. Attitude: R_ENU_FLU = P R_NED_FRD S.

#include <cmath>

#include <Eigen/Geometry>

#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/rotor.hpp"

namespace tiltctl {

/// S = diag(1, −1, −1): FRD -> FLU (and back; S = S^-1).
template <class Scalar = double>
Matrix<Scalar, 3, 3> flu_from_frd_matrix() noexcept {
  return Vector<Scalar, 3>(Scalar(1), Scalar(-1), Scalar(-1)).asDiagonal();
}

/// P = [[0,1,0],[1,0,0],[0,0,−1]]: NED -> ENU (and back; P = P^-1).
template <class Scalar = double>
Matrix<Scalar, 3, 3> enu_from_ned_matrix() noexcept {
  Matrix<Scalar, 3, 3> P;
  P << Scalar(0), Scalar(1), Scalar(0), Scalar(1), Scalar(0), Scalar(0), Scalar(0), Scalar(0),
      Scalar(-1);
  return P;
}

/// A body vector (position, axis, force, torque) from FRD into FLU; the map is its own inverse.
template <class Scalar>
Vector<Scalar, 3> flu_from_frd(const Vector<Scalar, 3>& v_FRD) noexcept {
  return Vector<Scalar, 3>(v_FRD.x(), -v_FRD.y(), -v_FRD.z());
}
/// A body vector from FLU into FRD.
template <class Scalar>
Vector<Scalar, 3> frd_from_flu(const Vector<Scalar, 3>& v_FLU) noexcept {
  return flu_from_frd(v_FLU);
}
/// A world vector from NED into ENU; the map is its own inverse.
template <class Scalar>
Vector<Scalar, 3> enu_from_ned(const Vector<Scalar, 3>& v_NED) noexcept {
  return Vector<Scalar, 3>(v_NED.y(), v_NED.x(), -v_NED.z());
}
/// A world vector from ENU into NED.
template <class Scalar>
Vector<Scalar, 3> ned_from_enu(const Vector<Scalar, 3>& v_ENU) noexcept {
  return enu_from_ned(v_ENU);
}

/// q_ENU_FLU = q_P ⊗ q_NED_FRD ⊗ q_S^-1 (docs/model.md §3).
template <class Scalar>
Eigen::Quaternion<Scalar> q_enu_flu_from_ned_frd(const Eigen::Quaternion<Scalar>& q_NED_FRD) noexcept {
  const Eigen::Quaternion<Scalar> qP(enu_from_ned_matrix<Scalar>());
  const Eigen::Quaternion<Scalar> qS(flu_from_frd_matrix<Scalar>());
  return (qP * q_NED_FRD * qS.conjugate()).normalized();
}
/// q_NED_FRD = q_P^-1 ⊗ q_ENU_FLU ⊗ q_S, the inverse of `q_enu_flu_from_ned_frd`.
template <class Scalar>
Eigen::Quaternion<Scalar> q_ned_frd_from_enu_flu(const Eigen::Quaternion<Scalar>& q_ENU_FLU) noexcept {
  const Eigen::Quaternion<Scalar> qP(enu_from_ned_matrix<Scalar>());
  const Eigen::Quaternion<Scalar> qS(flu_from_frd_matrix<Scalar>());
  return (qP.conjugate() * q_ENU_FLU * qS).normalized();
}

/// A wrench (or effectiveness) [M; F] with rows in FLU, re-expressed in FRD: diag(S, S) W.
template <class Derived>
Matrix<typename Derived::Scalar, 6, Derived::ColsAtCompileTime> wrench_frd_from_flu(
    const Eigen::MatrixBase<Derived>& W_FLU) {
  using Scalar = typename Derived::Scalar;
  Matrix<Scalar, 6, Derived::ColsAtCompileTime> out = W_FLU;
  out.row(1) *= Scalar(-1);
  out.row(2) *= Scalar(-1);
  out.row(4) *= Scalar(-1);
  out.row(5) *= Scalar(-1);
  return out;
}

/// One rotor as PX4's control allocator describes it (CA_ROTORi_*), in FRD.
template <class Scalar = double>
struct Px4Rotor {
  Vector<Scalar, 3> position_FRD = Vector<Scalar, 3>::Zero();  ///< CA_ROTORi_PX/PY/PZ [m]
  Vector<Scalar, 3> axis_FRD = -Vector<Scalar, 3>::UnitZ();   ///< CA_ROTORi_AX/AY/AZ
  Scalar ct = Scalar(6.5);  ///< CA_ROTORi_CT: thrust = ct u², u the normalised output
  Scalar km = Scalar(0.05);  ///< CA_ROTORi_KM [m]: torque = km thrust; > 0 CCW, < 0 CW
};

/// A rotor from PX4 parameters: position and axis through S, σ = sign(km) (+1 for km = 0),
/// k_f = ct (so the rotor "speed" is PX4's normalised output u), k_m = |km| ct.
/// The remaining coefficients (inertia, limits, time constants) come from `coefficients`.
template <class Scalar>
Result<RotorSpec<Scalar>> rotor_from_px4(const Px4Rotor<Scalar>& px4,
                                         RotorCoefficients<Scalar> coefficients = {}) {
  if (!std::isfinite(static_cast<double>(px4.ct)) || !(px4.ct > Scalar(0)) ||
      !std::isfinite(static_cast<double>(px4.km))) {
    return Result<RotorSpec<Scalar>>::failure(
        Status::InvalidArgument,
        detail::format("rotor_from_px4: CT = %g must be > 0 and KM = %g finite",
                       static_cast<double>(px4.ct), static_cast<double>(px4.km)));
  }
  coefficients.k_f = px4.ct;
  coefficients.k_m = std::abs(px4.km) * px4.ct;
  auto r = rotor_from_axis(flu_from_frd(px4.position_FRD), flu_from_frd(px4.axis_FRD),
                           px4.km < Scalar(0) ? -1 : 1, coefficients);
  if (!r.ok()) return detail::relabel_failure<RotorSpec<Scalar>>(r, "rotor_from_axis",
                                                                  "rotor_from_px4");
  return r;
}

/// The PX4 parameters of a rotor at zero tilt (the inverse of `rotor_from_px4`).
template <class Scalar>
Px4Rotor<Scalar> px4_from_rotor(const RotorSpec<Scalar>& rotor) noexcept {
  Px4Rotor<Scalar> p;
  p.position_FRD = frd_from_flu(rotor.position);
  p.axis_FRD = frd_from_flu(Vector<Scalar, 3>(rotor.axis0()));
  p.ct = rotor.coefficients.k_f;
  p.km = static_cast<Scalar>(rotor.sigma) * rotor.kappa();
  return p;
}

/// One rotor as rotorpy describes it (`rotor_pos`, `rotor_directions`, `k_eta`, `k_m`), body
/// FLU, thrust along body z. rotorpy applies `rotor_dir · k_m ω² e3` to the body, the torque a
/// rotor spinning with σ = −rotor_dir exerts (docs/model.md §3): rotor_dir = −σ.
template <class Scalar = double>
struct RotorpyRotor {
  Vector<Scalar, 3> position = Vector<Scalar, 3>::Zero();  ///< rotor_pos [m], FLU, from the CG
  int rotor_dir = 1;                ///< rotor_directions entry, ±1 (= −σ)
  Scalar k_eta = Scalar(5.57e-6);   ///< [N s^2] thrust = k_eta ω²
  Scalar k_m = Scalar(1.36e-7);     ///< [N m s^2] yaw torque = k_m ω²
};

/// A rotor from rotorpy parameters: σ = −rotor_dir, k_f = k_eta, k_m = k_m, axis body z.
/// The remaining coefficients (inertia, limits, time constants) come from `coefficients`.
template <class Scalar>
Result<RotorSpec<Scalar>> rotor_from_rotorpy(const RotorpyRotor<Scalar>& rp,
                                             RotorCoefficients<Scalar> coefficients = {}) {
  if ((rp.rotor_dir != 1 && rp.rotor_dir != -1) ||
      !std::isfinite(static_cast<double>(rp.k_eta)) || !(rp.k_eta > Scalar(0)) ||
      !std::isfinite(static_cast<double>(rp.k_m)) || rp.k_m < Scalar(0)) {
    return Result<RotorSpec<Scalar>>::failure(
        Status::InvalidArgument,
        detail::format("rotor_from_rotorpy: rotor_dir = %d must be +1 or -1, k_eta = %g > 0 "
                       "and k_m = %g >= 0",
                       rp.rotor_dir, static_cast<double>(rp.k_eta), static_cast<double>(rp.k_m)));
  }
  coefficients.k_f = rp.k_eta;
  coefficients.k_m = rp.k_m;
  auto r = rotor_from_axis(rp.position, Vector<Scalar, 3>::UnitZ().eval(), -rp.rotor_dir,
                           coefficients);
  if (!r.ok()) return detail::relabel_failure<RotorSpec<Scalar>>(r, "rotor_from_axis",
                                                                  "rotor_from_rotorpy");
  return r;
}

/// The rotorpy parameters of a rotor (the inverse of `rotor_from_rotorpy`; rotorpy has no
/// tilted axes, so a rotor whose zero-tilt axis is not body z is exported with its axis lost).
template <class Scalar>
RotorpyRotor<Scalar> rotorpy_from_rotor(const RotorSpec<Scalar>& rotor) noexcept {
  RotorpyRotor<Scalar> rp;
  rp.position = rotor.position;
  rp.rotor_dir = -rotor.sigma;
  rp.k_eta = rotor.coefficients.k_f;
  rp.k_m = rotor.coefficients.k_m;
  return rp;
}

}  // namespace tiltctl
