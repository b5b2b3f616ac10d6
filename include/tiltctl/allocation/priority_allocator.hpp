#pragma once

/// \file
/// `PriorityAllocator<Scalar, Nr>`: the design product of the prioritised (lexicographic)
/// control allocator, and `make_priority_allocator`, which builds it (docs/allocation.md).
///
/// Usage (design time, then one call per control sample):
/// \code
///   auto vehicle = tiltctl::make_fixed_hexa<double>().value();
///   tiltctl::PriorityAllocatorSettings<double> settings;   // roll/pitch > yaw > Fz > Fx, Fy
///   settings.sample_time = 0.0025;                          // rate limits per 400 Hz sample
///   auto allocator = tiltctl::make_priority_allocator(vehicle, settings).value();
///   auto workspace = tiltctl::make_priority_workspace(allocator).value();
///   tiltctl::PriorityAllocation<double, 6> out;
///   Eigen::Matrix<double, 6, 1> w_des;  // [Mx My Mz Fx Fy Fz], body FLU, about the CG
///   w_des << 0.3, 0.0, 0.0, 0.0, 0.0, 14.7;
///   Eigen::Matrix<double, 6, 1> f_now = out.f;            // thrusts [N] applied last sample
///   Eigen::Matrix<double, 6, 2> q_now = out.q;            // tilt angles [rad] now
///   tiltctl::Status st = tiltctl::allocate(allocator, workspace, w_des, f_now, q_now, out);
///   // st: Ok (every level achieved) or Infeasible (out is still valid and within every
///   // limit; out.levels[k].achieved / .error and out.unallocated say what is missing).
/// \endcode

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "tiltctl/allocation/priority_settings.hpp"
#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/tilt_coupling.hpp"
#include "tiltctl/dynamics/vehicle.hpp"
#include "tiltctl/dynamics/wrench.hpp"

namespace tiltctl {

/// Immutable design product of `make_priority_allocator`.
///
/// The allocator's variables are the thrusts f (Nr) [N] and the tilt-actuator positions s
/// (the first num_actuators of 2 Nr slots, numbered as `TiltActuatorMap`): coupled joints
/// q = g s + b follow their actuator exactly. Internally each variable is measured in its own
/// unit (f_max,i for thrusts, the range for actuators) and each wrench axis in wrench_scale.
template <class Scalar, int Nr>
struct PriorityAllocator {
  static constexpr int Nv = 3 * Nr;  ///< QP variables: Nr thrusts, then 2 Nr actuator slots
  Vehicle<Scalar, Nr> vehicle{};     ///< the vehicle allocated for
  TiltActuatorMap<Scalar, Nr> map{};  ///< tilt actuators and the joints they drive
  PriorityAllocatorSettings<Scalar> settings{};  ///< as given (checked)
  Vector<Scalar, Nr> f_min = Vector<Scalar, Nr>::Zero();  ///< [N] k_f omega_min^2
  Vector<Scalar, Nr> f_max = Vector<Scalar, Nr>::Zero();  ///< [N] k_f omega_max^2
  /// [actuator units] unit of each actuator slot: s_max - s_min when finite, else 1.
  Vector<Scalar, 2 * Nr> s_unit = Vector<Scalar, 2 * Nr>::Ones();
  /// [actuator units] largest step per sample (Ts min qdot_max / |g|; +inf: none).
  Vector<Scalar, 2 * Nr> s_rate = Vector<Scalar, 2 * Nr>::Zero();
  /// [actuator units] preferred position (settings.preferred_actuator_position, clipped).
  Vector<Scalar, 2 * Nr> s_pref = Vector<Scalar, 2 * Nr>::Zero();
  /// [N m; N] unit of each wrench axis: moments sum_i f_max,i max(|p_i| + offsets, kappa_i),
  /// forces sum_i f_max,i.
  Vector<Scalar, 6> wrench_scale = Vector<Scalar, 6>::Ones();
  /// Level of each wrench axis (index into settings.levels), -1 when in none.
  std::array<int, 6> level_of_axis{{-1, -1, -1, -1, -1, -1}};
};

/// Builds the allocator for `vehicle`.
/// \return InvalidArgument naming what to fix: num_levels outside 1..kMaxPriorityLevels, a
///         negative or non-finite weight, a level without axes, an axis in two levels,
///         non-positive preferences, trust region or tolerances, sample_time < 0, iteration
///         counts < 1; or the vehicle's coupling fields (make_tilt_actuator_map's message).
/// \note Design time.
template <class Scalar, int Nr>
Result<PriorityAllocator<Scalar, Nr>> make_priority_allocator(
    const Vehicle<Scalar, Nr>& vehicle, const PriorityAllocatorSettings<Scalar>& settings = {}) {
  using Out = PriorityAllocator<Scalar, Nr>;
  auto fail = [](const std::string& e) {
    return Result<Out>::failure(Status::InvalidArgument, "make_priority_allocator: " + e);
  };
  const auto& s = settings;
  if (s.num_levels < 1 || s.num_levels > kMaxPriorityLevels) {
    return fail(detail::format("num_levels = %d; give 1 .. %d priority levels", s.num_levels,
                               kMaxPriorityLevels));
  }
  Out al;
  for (int k = 0; k < s.num_levels; ++k) {
    const auto& lv = s.levels[static_cast<std::size_t>(k)];
    int axes = 0;
    for (int a = 0; a < 6; ++a) {
      const Scalar w = lv.weights[static_cast<std::size_t>(a)];
      if (!std::isfinite(static_cast<double>(w)) || w < Scalar(0)) {
        return fail(detail::format("level %d: weight of axis %d is %g; weights must be finite "
                                   "and >= 0",
                                   k + 1, a, static_cast<double>(w)));
      }
      if (w == Scalar(0)) continue;
      ++axes;
      int& owner = al.level_of_axis[static_cast<std::size_t>(a)];
      if (owner >= 0) {
        return fail(detail::format("wrench axis %d is in levels %d and %d; put each axis "
                                   "[Mx My Mz Fx Fy Fz] in at most one level",
                                   a, owner + 1, k + 1));
      }
      owner = k;
    }
    if (axes == 0) return fail(detail::format("level %d has no axis with a weight > 0", k + 1));
    if (lv.name == nullptr) return fail(detail::format("level %d: name is null", k + 1));
  }
  auto positive = [](Scalar x) { return std::isfinite(static_cast<double>(x)) && x > Scalar(0); };
  if (!positive(s.thrust_preference) || !positive(s.tilt_preference)) {
    return fail("thrust_preference and tilt_preference must be finite and > 0");
  }
  if (!std::isfinite(static_cast<double>(s.preferred_actuator_position))) {
    return fail("preferred_actuator_position must be finite");
  }
  if (!std::isfinite(static_cast<double>(s.sample_time)) || s.sample_time < Scalar(0)) {
    return fail(detail::format("sample_time = %g s; give >= 0 (0: no rate limits)",
                               static_cast<double>(s.sample_time)));
  }
  if (s.max_iterations < 1 || s.proximal_passes < 1) {
    return fail("max_iterations and proximal_passes must be >= 1");
  }
  if (!positive(s.step_tolerance) || !positive(s.trust_region) ||
      !positive(s.trust_region_tolerance) ||
      !positive(s.achieved_tolerance) || !positive(s.hold_slack) || !positive(s.proximal_weight) ||
      !(s.proximal_weight < Scalar(1))) {
    return fail("step_tolerance, trust_region, trust_region_tolerance, achieved_tolerance, hold_slack must be finite and "
                "> 0, proximal_weight in (0, 1)");
  }
  auto map = make_tilt_actuator_map(vehicle);
  if (!map.ok()) return detail::relabel_failure<Out>(map, "make_tilt_actuator_map",
                                             "make_priority_allocator");
  al.vehicle = vehicle;
  al.map = map.value();
  al.settings = settings;
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  Scalar f_sum = Scalar(0), m_sum = Scalar(0);
  for (int i = 0; i < Nr; ++i) {
    const RotorSpec<Scalar>& r = vehicle.rotors[static_cast<std::size_t>(i)];
    const auto& c = r.coefficients;
    al.f_min(i) = c.k_f * c.omega_min * c.omega_min;
    al.f_max(i) = c.k_f * c.omega_max * c.omega_max;
    Scalar reach = r.position.norm();
    for (int j = 0; j < r.num_joints; ++j) {
      reach += r.joints[static_cast<std::size_t>(j)].origin_offset.norm();
    }
    f_sum += al.f_max(i);
    m_sum += al.f_max(i) * std::max(reach, r.kappa());
  }
  al.wrench_scale << m_sum, m_sum, m_sum, f_sum, f_sum, f_sum;
  al.s_rate.setConstant(inf);
  for (int k = 0; k < 2 * Nr; ++k) {
    if (k >= al.map.num_actuators) {
      al.s_unit(k) = Scalar(1);
      al.s_rate(k) = Scalar(0);
      al.s_pref(k) = Scalar(0);
      continue;
    }
    const Scalar range = al.map.s_max(k) - al.map.s_min(k);
    al.s_unit(k) = std::isfinite(static_cast<double>(range)) && range > Scalar(0) ? range
                                                                                   : Scalar(1);
    al.s_pref(k) = std::min(std::max(s.preferred_actuator_position, al.map.s_min(k)),
                            al.map.s_max(k));
  }
  if (s.sample_time > Scalar(0)) {
    for (int slot = 0; slot < 2 * Nr; ++slot) {
      const int k = al.map.actuator_of_slot[static_cast<std::size_t>(slot)];
      if (k < 0) continue;
      const TiltJoint<Scalar>& t = vehicle.rotors[static_cast<std::size_t>(slot / 2)]
                                       .joints[static_cast<std::size_t>(slot % 2)];
      al.s_rate(k) = std::min(al.s_rate(k), s.sample_time * t.qdot_max / std::abs(t.gain));
    }
  }
  return al;
}

}  // namespace tiltctl
