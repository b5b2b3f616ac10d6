#pragma once

/// \file
/// `Vehicle<Scalar, Nr>`: the validated, immutable description of a multicopter with Nr rotors
/// (mass, inertia, gravity, rotors with their tilt joints), and `make_vehicle`, which builds it.

#include <array>
#include <cmath>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/rotor.hpp"

namespace tiltctl {

/// A multicopter with Nr rotors: the design product the run-time dynamics read.
///
/// Build it with `make_vehicle` (or one of `example_vehicles.hpp`), which validates every field;
/// run-time functions take it by const reference and never check it again.
/// \tparam Nr number of rotors (compile time).
template <class Scalar, int Nr>
struct Vehicle {
  static_assert(Nr > 0, "a vehicle has at least one rotor");
  static constexpr int num_rotors = Nr;  ///< Nr
  static constexpr int num_joint_slots = 2 * Nr;  ///< columns of tilt Jacobians: 2 i + j

  Scalar mass = Scalar(1);                                      ///< [kg], > 0
  Matrix<Scalar, 3, 3> J = Matrix<Scalar, 3, 3>::Identity();    ///< [kg m^2] about the CG, in B
  Matrix<Scalar, 3, 3> J_inv = Matrix<Scalar, 3, 3>::Identity();  ///< J^-1, cached
  Scalar gravity = Scalar(9.81);                                ///< [m/s^2] along -z_W, >= 0
  std::array<RotorSpec<Scalar>, static_cast<std::size_t>(Nr)> rotors{};  ///< the rotors, in order

  /// Total number of tilt joints over all rotors.
  int num_tilt_joints() const noexcept {
    int n = 0;
    for (const auto& r : rotors) n += r.num_joints;
    return n;
  }

  /// Same vehicle in another scalar type (e.g. float for a Cortex-A8 target).
  template <class NewScalar>
  Vehicle<NewScalar, Nr> cast() const {
    Vehicle<NewScalar, Nr> v;
    v.mass = static_cast<NewScalar>(mass);
    v.J = J.template cast<NewScalar>();
    v.J_inv = J_inv.template cast<NewScalar>();
    v.gravity = static_cast<NewScalar>(gravity);
    for (std::size_t i = 0; i < rotors.size(); ++i) v.rotors[i] = rotors[i].template cast<NewScalar>();
    return v;
  }
};

namespace detail {

inline bool vehicle_finite(double x) { return std::isfinite(x); }

/// Checks one rotor (normalising its joint axes); "" when fine, else what to fix.
template <class Scalar>
std::string check_rotor(RotorSpec<Scalar>& r, int i) {
  const std::string who = format("rotor %d", i);
  if (!r.position.allFinite()) return who + ": position must be finite";
  const Matrix<Scalar, 3, 3>& R0 = r.R_mount;
  if (!R0.allFinite()) return who + ": R_mount must be finite";
  const double orth = static_cast<double>(
      (R0.transpose() * R0 - Matrix<Scalar, 3, 3>::Identity()).cwiseAbs().maxCoeff());
  const double det = static_cast<double>(R0.determinant());
  const double tol = 1e3 * static_cast<double>(Eigen::NumTraits<Scalar>::epsilon());
  if (orth > tol || det < 0.0) {
    return who + format(": R_mount is not a rotation (|R'R - I| = %.3g, det = %.6g); build it "
                        "with rotor_from_arm or rotor_from_axis",
                        orth, det);
  }
  if (r.sigma != 1 && r.sigma != -1) {
    return who + format(": sigma = %d; it must be +1 (spin vector along the thrust axis) or -1",
                        r.sigma);
  }
  const auto& c = r.coefficients;
  const double kf = static_cast<double>(c.k_f), km = static_cast<double>(c.k_m);
  const double I = static_cast<double>(c.I_rotor);
  const double wmin = static_cast<double>(c.omega_min), wmax = static_cast<double>(c.omega_max);
  const double tu = static_cast<double>(c.tau_up), td = static_cast<double>(c.tau_down);
  if (!vehicle_finite(kf) || !(kf > 0.0)) return who + format(": k_f = %g must be > 0 [N s^2]", kf);
  if (!vehicle_finite(km) || km < 0.0) return who + format(": k_m = %g must be >= 0 [N m s^2]", km);
  if (!vehicle_finite(I) || I < 0.0) {
    return who + format(": I_rotor = %g must be >= 0 [kg m^2]", I);
  }
  if (!vehicle_finite(wmin) || wmin < 0.0 || !(wmax > wmin)) {
    return who + format(": speed limits [%g, %g] rad/s must satisfy 0 <= omega_min < omega_max",
                        wmin, wmax);
  }
  if (!vehicle_finite(tu) || !(tu > 0.0) || !vehicle_finite(td) || !(td > 0.0)) {
    return who + format(": motor time constants tau_up = %g, tau_down = %g must be > 0 [s]", tu, td);
  }
  if (r.num_joints < 0 || r.num_joints > 2) {
    return who + format(": num_joints = %d; a rotor has 0, 1 or 2 tilt joints", r.num_joints);
  }
  for (int j = 0; j < r.num_joints; ++j) {
    TiltJoint<Scalar>& t = r.joints[static_cast<std::size_t>(j)];
    const std::string jw = who + format(", tilt joint %d", j + 1);
    const double n = static_cast<double>(t.axis.norm());
    if (!t.axis.allFinite() || !(n > 1e-9)) {
      return jw + format(": axis (%g, %g, %g) has zero length; give the joint axis in the frame "
                         "before the joint",
                         static_cast<double>(t.axis.x()), static_cast<double>(t.axis.y()),
                         static_cast<double>(t.axis.z()));
    }
    t.axis /= t.axis.norm();
    const double lo = static_cast<double>(t.q_min), hi = static_cast<double>(t.q_max);
    if (!vehicle_finite(lo) || !vehicle_finite(hi) || lo > hi) {
      return jw + format(": limits min = %g > max = %g rad (or not finite); swap them", lo, hi);
    }
    if (!(static_cast<double>(t.qdot_max) > 0.0)) {
      return jw + format(": rate limit %g must be > 0 rad/s (infinity for none)",
                         static_cast<double>(t.qdot_max));
    }
    const auto& s = t.servo;
    if (s.kind == ServoKind::FirstOrder && !(static_cast<double>(s.tau) > 0.0 &&
                                             vehicle_finite(static_cast<double>(s.tau)))) {
      return jw + format(": first-order servo tau = %g must be > 0 [s]",
                         static_cast<double>(s.tau));
    }
    if (s.kind == ServoKind::SecondOrder &&
        !(static_cast<double>(s.omega_n) > 0.0 && static_cast<double>(s.zeta) > 0.0 &&
          vehicle_finite(static_cast<double>(s.omega_n)) &&
          vehicle_finite(static_cast<double>(s.zeta)))) {
      return jw + format(": second-order servo omega_n = %g rad/s and zeta = %g must be > 0",
                         static_cast<double>(s.omega_n), static_cast<double>(s.zeta));
    }
    if (!t.origin_offset.allFinite()) return jw + ": origin_offset must be finite";
    if (t.actuator < -1) {
      return jw + format(": actuator = %d; use -1 (own actuator) or a shared index >= 0",
                         t.actuator);
    }
    if (!vehicle_finite(static_cast<double>(t.gain)) || t.gain == Scalar(0) ||
        !vehicle_finite(static_cast<double>(t.bias))) {
      return jw + format(": coupling gain = %g must be finite and non-zero, bias = %g finite",
                         static_cast<double>(t.gain), static_cast<double>(t.bias));
    }
  }
  return {};
}

}  // namespace detail

/// Builds and validates a vehicle.
///
/// \param mass [kg] > 0, \param J (3×3) [kg m^2] inertia about the CG in B, symmetric positive
/// definite, \param rotors the Nr rotors (joint axes are normalised here), \param gravity
/// [m/s^2] >= 0.
/// \return the vehicle, or `InvalidArgument` with a message naming the rotor, joint and field
///         to fix ("make_vehicle: rotor 2, tilt joint 1: limits min = 0.6 > max = -0.6 ...").
/// \note Design time.
template <class Scalar, std::size_t N>
Result<Vehicle<Scalar, static_cast<int>(N)>> make_vehicle(
    Scalar mass, const Matrix<Scalar, 3, 3>& J, const std::array<RotorSpec<Scalar>, N>& rotors,
    Scalar gravity = Scalar(9.81)) {
  using Out = Vehicle<Scalar, static_cast<int>(N)>;
  auto fail = [](const std::string& e) {
    return Result<Out>::failure(Status::InvalidArgument, "make_vehicle: " + e);
  };
  if (!std::isfinite(static_cast<double>(mass)) || !(mass > Scalar(0))) {
    return fail(detail::format("mass = %g must be > 0 [kg]", static_cast<double>(mass)));
  }
  if (!std::isfinite(static_cast<double>(gravity)) || gravity < Scalar(0)) {
    return fail(detail::format("gravity = %g must be finite and >= 0 [m/s^2]",
                               static_cast<double>(gravity)));
  }
  if (!J.allFinite()) return fail("inertia J must be finite");
  const double asym = static_cast<double>((J - J.transpose()).cwiseAbs().maxCoeff());
  const double scale = static_cast<double>(J.cwiseAbs().maxCoeff());
  if (asym > 1e-9 * scale) {
    return fail(detail::format("inertia J is not symmetric (|J - J'| = %.3g)", asym));
  }
  const Matrix<Scalar, 3, 3> Js = Scalar(0.5) * (J + J.transpose());
  Eigen::LLT<Matrix<Scalar, 3, 3>> llt(Js);
  if (llt.info() != Eigen::Success || !(scale > 0.0)) {
    return fail("inertia J is not positive definite; give the 3x3 inertia about the CG [kg m^2]");
  }
  Out v;
  v.mass = mass;
  v.J = Js;
  v.J_inv = llt.solve(Matrix<Scalar, 3, 3>::Identity());
  v.gravity = gravity;
  v.rotors = rotors;
  for (std::size_t i = 0; i < N; ++i) {
    const std::string e = detail::check_rotor(v.rotors[i], static_cast<int>(i) + 1);
    if (!e.empty()) return fail(e);
  }
  return v;
}

}  // namespace tiltctl
