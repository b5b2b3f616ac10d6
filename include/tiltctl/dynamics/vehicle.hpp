#pragma once

/// \file
/// `Vehicle<Scalar, Nr>`: the validated, immutable description of a multicopter with Nr rotors
/// (mass, inertia, gravity, rotors with their tilt joints), and `make_vehicle`, which builds it.

#include <array>
#include <cmath>
#include <cstddef>
#include <initializer_list>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/rotor.hpp"

namespace tiltctl {

/// \name What make_vehicle accepts as a physical vehicle (the vehicle-file reader reports the
/// same checks at the key). Finite values outside these ranges describe no multicopter and make
/// the dynamics overflow or lose all precision (mass 1e-300, tilt limits of 1e6 rad).
/// @{
inline constexpr double kVehicleMassMin = 1e-3;         ///< [kg] a 1 g micro vehicle
inline constexpr double kVehicleMassMax = 1e4;          ///< [kg] a 10 t heavy lifter
inline constexpr double kVehicleGravityMax = 100.0;     ///< [m/s^2] (Earth 9.81, Jupiter 24.8)
inline constexpr double kVehicleInertiaMin = 1e-9;      ///< [kg m^2] smallest principal moment
inline constexpr double kVehicleInertiaMax = 1e5;       ///< [kg m^2] largest principal moment
/// Relative slack of the triangle inequality J1 + J2 >= J3 of the principal moments (of the
/// largest moment): a flat body meets it with equality, and measured or CAD values rounded to
/// 3-4 digits may then miss it by a rounding error.
inline constexpr double kVehicleInertiaTriangleSlack = 1e-3;
inline constexpr double kRotorDistanceMax = 100.0;      ///< [m] from the CG to a rotor
inline constexpr double kRotorSpacingMin = 1e-3;        ///< [m] between two rotors' positions
inline constexpr double kTiltLimitMax = 3.14159265358979323846;  ///< [rad] |q_min|, |q_max|
/// @}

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

/// "" when `mass` [kg] is in [kVehicleMassMin, kVehicleMassMax], else what to fix.
inline std::string check_vehicle_mass(double mass) {
  if (vehicle_finite(mass) && mass >= kVehicleMassMin && mass <= kVehicleMassMax) return {};
  return format("mass = %g kg is outside [%g, %g] kg", mass, kVehicleMassMin, kVehicleMassMax);
}

/// "" when `gravity` [m/s^2] is in [0, kVehicleGravityMax], else what to fix.
inline std::string check_vehicle_gravity(double gravity) {
  if (vehicle_finite(gravity) && gravity >= 0.0 && gravity <= kVehicleGravityMax) return {};
  return format("gravity = %g m/s^2 is outside [0, %g] m/s^2", gravity, kVehicleGravityMax);
}

/// "" when J [kg m^2] is a rigid body's inertia: finite, symmetric, with principal moments
/// J1 <= J2 <= J3 in [kVehicleInertiaMin, kVehicleInertiaMax] (so positive definite) and
/// J1 + J2 >= J3 (each moment is an integral of squared distances to two axes, r_y^2 + r_z^2
/// etc., so any two add up to at least the third), up to kVehicleInertiaTriangleSlack.
template <class Scalar>
std::string check_vehicle_inertia(const Matrix<Scalar, 3, 3>& J) {
  if (!J.allFinite()) return "inertia J must be finite";
  const Matrix<double, 3, 3> Jd = J.template cast<double>();
  const double asym = (Jd - Jd.transpose()).cwiseAbs().maxCoeff();
  const double scale = Jd.cwiseAbs().maxCoeff();
  if (asym > 1e-9 * scale) return format("inertia J is not symmetric (|J - J'| = %.3g)", asym);
  const Vector<double, 3> l =
      Eigen::SelfAdjointEigenSolver<Matrix<double, 3, 3>>(0.5 * (Jd + Jd.transpose()),
                                                          Eigen::EigenvaluesOnly)
          .eigenvalues();  // ascending
  if (!(l(0) > 0.0)) {
    return format("inertia J is not positive definite (principal moments %g, %g, %g kg m^2); "
                  "give the 3x3 inertia about the CG [kg m^2]",
                  l(0), l(1), l(2));
  }
  if (l(0) < kVehicleInertiaMin || l(2) > kVehicleInertiaMax) {
    return format("inertia J has principal moments %g, %g, %g kg m^2; each must be in [%g, %g] "
                  "kg m^2",
                  l(0), l(1), l(2), kVehicleInertiaMin, kVehicleInertiaMax);
  }
  if (l(0) + l(1) < l(2) * (1.0 - kVehicleInertiaTriangleSlack)) {
    return format("inertia J has principal moments %g, %g, %g kg m^2, which violate the "
                  "triangle inequality J1 + J2 >= J3 (%g < %g); no rigid body has them",
                  l(0), l(1), l(2), l(0) + l(1), l(2));
  }
  return {};
}

/// "" when the positions of rotors[0..n) are pairwise at least kRotorSpacingMin apart, else
/// what to fix; `second` is then the 0-based index of the later rotor of the pair.
template <class Scalar>
std::string check_rotor_spacing(const RotorSpec<Scalar>* rotors, std::size_t n,
                                std::size_t& second) {
  for (std::size_t j = 1; j < n; ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      const double d = static_cast<double>((rotors[j].position - rotors[i].position).norm());
      if (!(d >= kRotorSpacingMin)) {
        second = j;
        return format("rotor %zu: position is %g m from rotor %zu's; two rotors must be at least "
                      "%g m apart",
                      j + 1, d, i + 1, kRotorSpacingMin);
      }
    }
  }
  return {};
}

/// Checks one rotor (normalising its joint axes); "" when fine, else what to fix.
template <class Scalar>
std::string check_rotor(RotorSpec<Scalar>& r, int i) {
  const std::string who = format("rotor %d", i);
  if (!r.position.allFinite()) return who + ": position must be finite";
  const double reach = static_cast<double>(r.position.norm());
  if (reach > kRotorDistanceMax) {
    return who + format(": position is %g m from the CG; at most %g m", reach, kRotorDistanceMax);
  }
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
  if (!vehicle_finite(km) || !(km > 0.0)) {
    return who + format(": k_m = %g must be > 0 [N m s^2]", km);
  }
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
    if (!(lo < hi) || lo < -kTiltLimitMax || hi > kTiltLimitMax) {
      return jw + format(": limits [%g, %g] rad must satisfy -pi <= min < max <= pi", lo, hi);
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
/// \param mass [kg] in [kVehicleMassMin, kVehicleMassMax], \param J (3×3) [kg m^2] inertia
/// about the CG in B: symmetric, principal moments in [kVehicleInertiaMin, kVehicleInertiaMax]
/// meeting the triangle inequality, \param rotors the Nr rotors (joint axes are normalised
/// here): at most kRotorDistanceMax from the CG, pairwise kRotorSpacingMin apart, k_f, k_m > 0,
/// tilt limits -pi <= q_min < q_max <= pi, \param gravity [m/s^2] in [0, kVehicleGravityMax].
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
  for (const std::string& e : {detail::check_vehicle_mass(static_cast<double>(mass)),
                               detail::check_vehicle_gravity(static_cast<double>(gravity)),
                               detail::check_vehicle_inertia(J)}) {
    if (!e.empty()) return fail(e);
  }
  const Matrix<Scalar, 3, 3> Js = Scalar(0.5) * (J + J.transpose());
  Eigen::LLT<Matrix<Scalar, 3, 3>> llt(Js);
  if (llt.info() != Eigen::Success) {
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
  std::size_t second = 0;
  const std::string spacing = detail::check_rotor_spacing(v.rotors.data(), N, second);
  if (!spacing.empty()) return fail(spacing);
  return v;
}

}  // namespace tiltctl
