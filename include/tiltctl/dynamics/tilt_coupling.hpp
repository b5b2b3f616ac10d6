#pragma once

/// \file
/// Tilt actuators and the joints they drive (docs/model.md §2.7): one actuator may move several
/// joints, q_ij = g_ij s_k + b_ij (FAST-Hex's single tilt motor, PX4's collective tilt, the
/// thesis four-bar linkage). `make_tilt_actuator_map` resolves the `TiltJoint::actuator` fields
/// into actuator columns once; the run-time maps between actuator positions s and joint angles q
/// are noexcept, fixed size and allocation-free.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/vehicle.hpp"

namespace tiltctl {

/// Which actuator drives each tilt-joint slot of a vehicle, and how.
///
/// Joint slots are numbered 2 i + j (rotor i, joint j), as the columns of the tilt Jacobians
/// (`WrenchJacobians::J_w_q`). Actuators are numbered: first the shared indices the vehicle
/// names (`TiltJoint::actuator` = 0 … K−1), then one per dedicated joint (`actuator` = −1), in
/// rotor and joint order. Build it with `make_tilt_actuator_map`.
template <class Scalar, int Nr>
struct TiltActuatorMap {
  static constexpr int num_slots = 2 * Nr;  ///< joint slots 2 i + j
  int num_actuators = 0;                    ///< actuators that drive at least one joint
  /// Actuator of each slot, or −1 for slots without a joint.
  std::array<int, static_cast<std::size_t>(2 * Nr)> actuator_of_slot{};
  Vector<Scalar, 2 * Nr> gain = Vector<Scalar, 2 * Nr>::Zero();  ///< g of each slot (0: no joint)
  Vector<Scalar, 2 * Nr> bias = Vector<Scalar, 2 * Nr>::Zero();  ///< [rad] b of each slot
  /// [actuator units] limits of each actuator: the positions at which every joint it drives
  /// stays within its own limits (entries >= num_actuators unused).
  Vector<Scalar, 2 * Nr> s_min = Vector<Scalar, 2 * Nr>::Zero();
  Vector<Scalar, 2 * Nr> s_max = Vector<Scalar, 2 * Nr>::Zero();  ///< see s_min
};

/// Resolves the coupling fields of the vehicle's joints into a `TiltActuatorMap`.
/// \return `InvalidArgument` when the shared actuator indices leave a gap (they must be 0 … K−1)
///         or when the joints of one actuator admit no common actuator position (their limits,
///         mapped through q = g s + b, do not intersect). Design time.
template <class Scalar, int Nr>
Result<TiltActuatorMap<Scalar, Nr>> make_tilt_actuator_map(const Vehicle<Scalar, Nr>& vehicle) {
  using Out = TiltActuatorMap<Scalar, Nr>;
  auto fail = [](const std::string& e) {
    return Result<Out>::failure(Status::InvalidArgument, "make_tilt_actuator_map: " + e);
  };
  Out map;
  map.actuator_of_slot.fill(-1);
  int shared = 0;  // K = 1 + the largest shared index
  std::array<bool, static_cast<std::size_t>(2 * Nr)> used{};
  for (const auto& r : vehicle.rotors) {
    for (int j = 0; j < r.num_joints; ++j) {
      const int k = r.joints[static_cast<std::size_t>(j)].actuator;
      if (k >= 2 * Nr) {
        return fail(detail::format("shared actuator index %d; a vehicle with %d rotors has at "
                                   "most %d tilt actuators (0 … %d)",
                                   k, Nr, 2 * Nr, 2 * Nr - 1));
      }
      if (k >= 0) {
        shared = std::max(shared, k + 1);
        used[static_cast<std::size_t>(k)] = true;
      }
    }
  }
  for (int k = 0; k < shared; ++k) {
    if (!used[static_cast<std::size_t>(k)]) {
      return fail(detail::format("shared actuator %d drives no joint while %d does; number the "
                                 "shared actuators 0 … K-1 without gaps",
                                 k, shared - 1));
    }
  }
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  map.s_min.setConstant(-inf);
  map.s_max.setConstant(inf);
  int next_dedicated = shared;
  for (int i = 0; i < Nr; ++i) {
    const RotorSpec<Scalar>& r = vehicle.rotors[static_cast<std::size_t>(i)];
    for (int j = 0; j < r.num_joints; ++j) {
      const TiltJoint<Scalar>& t = r.joints[static_cast<std::size_t>(j)];
      const int slot = 2 * i + j;
      const int k = t.actuator >= 0 ? t.actuator : next_dedicated++;
      map.actuator_of_slot[static_cast<std::size_t>(slot)] = k;
      map.gain(slot) = t.gain;
      map.bias(slot) = t.bias;
      // q_min <= g s + b <= q_max  ⇔  s in [(q_min − b)/g, (q_max − b)/g], swapped when g < 0.
      Scalar lo = (t.q_min - t.bias) / t.gain, hi = (t.q_max - t.bias) / t.gain;
      if (lo > hi) std::swap(lo, hi);
      map.s_min(k) = std::max(map.s_min(k), lo);
      map.s_max(k) = std::min(map.s_max(k), hi);
    }
  }
  map.num_actuators = next_dedicated;
  for (int k = 0; k < map.num_actuators; ++k) {
    if (map.s_min(k) > map.s_max(k)) {
      return fail(detail::format("the joints driven by actuator %d have no common actuator "
                                 "position: their limits map to [%g, %g]; check their limits, "
                                 "gains and biases",
                                 k, static_cast<double>(map.s_min(k)),
                                 static_cast<double>(map.s_max(k))));
    }
  }
  for (int k = map.num_actuators; k < 2 * Nr; ++k) map.s_min(k) = map.s_max(k) = Scalar(0);
  return map;
}

/// Joint angles from actuator positions: q(i, j) = g s_k + b for the actuator k of slot 2 i + j,
/// 0 for slots without a joint.
/// \param s (2 Nr) actuator positions, first `num_actuators` used, \param[out] q (Nr×2) [rad].
/// Run time: noexcept, no allocation. Positions are used as given (clamp with
/// `clamp_tilt_actuators` first to respect the limits).
template <class Scalar, int Nr>
void joint_angles_from_actuators(const TiltActuatorMap<Scalar, Nr>& map,
                                 const detail::NonDeduced<Vector<Scalar, 2 * Nr>>& s,
                                 Matrix<Scalar, Nr, 2>& q) noexcept {
  for (int slot = 0; slot < 2 * Nr; ++slot) {
    const int k = map.actuator_of_slot[static_cast<std::size_t>(slot)];
    q(slot / 2, slot % 2) = k < 0 ? Scalar(0) : map.gain(slot) * s(k) + map.bias(slot);
  }
}

/// Actuator positions that best reproduce joint angles q, in least squares over the joints of
/// each actuator: s_k = Σ g (q − b) / Σ g². Exact when q is reachable (e.g. from
/// `joint_angles_from_actuators`). Run time: noexcept, no allocation.
template <class Scalar, int Nr>
void actuators_from_joint_angles(const TiltActuatorMap<Scalar, Nr>& map,
                                 const detail::NonDeduced<Matrix<Scalar, Nr, 2>>& q,
                                 Vector<Scalar, 2 * Nr>& s) noexcept {
  Vector<Scalar, 2 * Nr> num = Vector<Scalar, 2 * Nr>::Zero(), den = num;
  for (int slot = 0; slot < 2 * Nr; ++slot) {
    const int k = map.actuator_of_slot[static_cast<std::size_t>(slot)];
    if (k < 0) continue;
    const Scalar g = map.gain(slot);
    num(k) += g * (q(slot / 2, slot % 2) - map.bias(slot));
    den(k) += g * g;
  }
  for (int k = 0; k < 2 * Nr; ++k) s(k) = k < map.num_actuators ? num(k) / den(k) : Scalar(0);
}

/// Clamps actuator positions into [s_min, s_max]. \return true when any entry was clamped
/// (or was not finite: it is then set to the middle of its range). Run time: noexcept.
template <class Scalar, int Nr>
bool clamp_tilt_actuators(const TiltActuatorMap<Scalar, Nr>& map,
                          Vector<Scalar, 2 * Nr>& s) noexcept {
  bool clamped = false;
  for (int k = 0; k < map.num_actuators; ++k) {
    const Scalar lo = map.s_min(k), hi = map.s_max(k);
    if (!std::isfinite(static_cast<double>(s(k)))) {
      s(k) = std::isfinite(static_cast<double>(lo + hi)) ? Scalar(0.5) * (lo + hi)
                                                        : std::min(std::max(Scalar(0), lo), hi);
      clamped = true;
    } else if (s(k) < lo || s(k) > hi) {
      s(k) = std::min(std::max(s(k), lo), hi);
      clamped = true;
    }
  }
  return clamped;
}

/// The constant Jacobian ∂q/∂s (2 Nr × 2 Nr; row = slot 2 i + j, column = actuator), so that
/// a tilt Jacobian per joint becomes one per actuator: ∂w/∂s = (∂w/∂q) (∂q/∂s).
template <class Scalar, int Nr>
Matrix<Scalar, 2 * Nr, 2 * Nr> tilt_coupling_jacobian(
    const TiltActuatorMap<Scalar, Nr>& map) noexcept {
  Matrix<Scalar, 2 * Nr, 2 * Nr> D = Matrix<Scalar, 2 * Nr, 2 * Nr>::Zero();
  for (int slot = 0; slot < 2 * Nr; ++slot) {
    const int k = map.actuator_of_slot[static_cast<std::size_t>(slot)];
    if (k >= 0) D(slot, k) = map.gain(slot);
  }
  return D;
}

}  // namespace tiltctl
