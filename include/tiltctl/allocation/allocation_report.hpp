#pragma once

/// \file
/// `PriorityAllocation<Scalar, Nr>`: what the prioritised allocator returns: the thrusts and
/// tilts, the wrench they produce by the exact model, what is missing, how each priority level
/// fared and which limits are active (docs/allocation.md "What is reported").

#include <array>
#include <cstdint>

#include "tiltctl/allocation/priority_settings.hpp"
#include "tiltctl/core/status.hpp"
#include "tiltctl/core/types.hpp"

namespace tiltctl {

/// How one priority level fared.
template <class Scalar>
struct LevelReport {
  const char* name = "";  ///< PriorityLevel::name
  bool achieved = false;  ///< every axis within achieved_tolerance * wrench_scale
  /// [-] weighted error sqrt(sum_a weight_a^2 (unallocated_a / wrench_scale_a)^2) over its axes,
  /// from the exact wrench.
  Scalar error = Scalar(0);
};

/// Which kind of variable a limit bounds.
enum class LimitVariable : std::uint8_t {
  Thrust,         ///< thrust f_i of rotor `index`
  TiltActuator,   ///< position s_k of tilt actuator `index` (TiltActuatorMap numbering)
};

/// A variable at one of its limits at the returned allocation.
struct ActiveLimit {
  LimitVariable variable = LimitVariable::Thrust;  ///< thrust or tilt actuator
  int index = 0;        ///< rotor or actuator index (0-based)
  bool upper = false;   ///< at its upper (true) or lower (false) bound
  bool rate = false;    ///< the bound is the per-sample rate limit (else the position limit)
};

/// Output of `allocate` (priority_allocate.hpp).
template <class Scalar, int Nr>
struct PriorityAllocation {
  Vector<Scalar, Nr> f = Vector<Scalar, Nr>::Zero();          ///< [N] thrusts
  Vector<Scalar, Nr> Omega = Vector<Scalar, Nr>::Zero();      ///< [rad/s] speeds for f
  Vector<Scalar, 2 * Nr> s = Vector<Scalar, 2 * Nr>::Zero();  ///< tilt-actuator positions
  Matrix<Scalar, Nr, 2> q = Matrix<Scalar, Nr, 2>::Zero();    ///< [rad] joint angles g s + b
  /// [N m; N] wrench of (f, q) by the exact static model (thrust, thrust moment with pivot
  /// offsets, drag torque; rotor_wrench with WrenchTerms::static_only()).
  Vector<Scalar, 6> achieved = Vector<Scalar, 6>::Zero();
  Vector<Scalar, 6> unallocated = Vector<Scalar, 6>::Zero();  ///< w_des - achieved
  std::array<LevelReport<Scalar>, static_cast<std::size_t>(kMaxPriorityLevels)> levels{};
  int num_levels = 0;  ///< entries of `levels` used
  std::array<ActiveLimit, static_cast<std::size_t>(3 * Nr)> active_limits{};
  int num_active_limits = 0;  ///< entries of `active_limits` used
  int iterations = 0;         ///< linearisations done
  bool converged = false;     ///< the last actuator step was below step_tolerance
  Status status = Status::InvalidArgument;  ///< as returned by allocate
};

}  // namespace tiltctl
