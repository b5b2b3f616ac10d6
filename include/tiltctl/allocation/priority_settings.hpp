#pragma once

/// \file
/// Settings of the prioritised (lexicographic) control allocator of priority_allocator.hpp:
/// the priority levels (which wrench axes each level asks for, with weights), the preference
/// that makes the answer unique, the sample time of the rate limits and the bounds of the
/// sequential linearisation (docs/allocation.md).
///
/// Wrench axes are numbered as the wrench: 0 Mx, 1 My, 2 Mz, 3 Fx, 4 Fy, 5 Fz (body FLU, about
/// the CG, N m and N).

#include <array>
#include <limits>
#include <type_traits>

namespace tiltctl {

/// Most priority levels a `PriorityAllocatorSettings` may hold (each holds >= 1 of the 6 axes).
inline constexpr int kMaxPriorityLevels = 6;

/// One priority level: minimise sum_a weight_a^2 ((w_des_a - w_a) / scale_a)^2 over its axes a
/// (weight_a > 0), scale_a the allocator's unit of axis a (PriorityAllocator::wrench_scale).
template <class Scalar = double>
struct PriorityLevel {
  const char* name = "";  ///< reported back (static string, e.g. "roll_pitch")
  /// [-] weight of each axis [Mx My Mz Fx Fy Fz]; 0: not in this level. >= 0, finite.
  std::array<Scalar, 6> weights{};
};

/// Tuning of `make_priority_allocator`. The defaults suit double; float gets looser
/// tolerances (chosen by the Scalar type).
template <class Scalar = double>
struct PriorityAllocatorSettings {
  static constexpr bool is_float = std::is_same<Scalar, float>::value;

  /// The levels, most important first; only the first num_levels count. Each axis may appear
  /// in at most one level; an axis in none is left free (never asked for). Default: roll and
  /// pitch moments, then the yaw moment, then the vertical force Fz, then the lateral forces.
  std::array<PriorityLevel<Scalar>, static_cast<std::size_t>(kMaxPriorityLevels)> levels{{
      {"roll_pitch", {{Scalar(1), Scalar(1), Scalar(0), Scalar(0), Scalar(0), Scalar(0)}}},
      {"yaw", {{Scalar(0), Scalar(0), Scalar(1), Scalar(0), Scalar(0), Scalar(0)}}},
      {"vertical_force", {{Scalar(0), Scalar(0), Scalar(0), Scalar(0), Scalar(0), Scalar(1)}}},
      {"lateral_force", {{Scalar(0), Scalar(0), Scalar(0), Scalar(1), Scalar(1), Scalar(0)}}},
      {"", {}},
      {"", {}},
  }};
  int num_levels = 4;  ///< 1 .. kMaxPriorityLevels

  /// Last level, with every wrench axis of the levels held: minimise
  /// thrust_preference sum_i (f_i / f_max,i)^2 + tilt_preference sum_k ((s_k - s_pref,k) /
  /// range_k)^2, so that among equal wrenches the least thrust and the tilts nearest their
  /// preferred position win, and the answer is unique. Both > 0.
  Scalar thrust_preference = Scalar(1);
  Scalar tilt_preference = Scalar(1);
  /// [actuator units] s_pref of every tilt actuator (clipped into its range); 0 is "untilted"
  /// for actuators without a bias.
  Scalar preferred_actuator_position = Scalar(0);

  /// [s] sample time of the per-sample rate limits; 0: none. Tilt actuator k moves at most
  /// Ts min_j qdot_max,j / |g_j| over its joints j (TiltJoint::qdot_max, coupling gain g).
  /// Motor i reaches in one sample the speeds of the first-order motor model
  /// Omega+ = Omega_c + (Omega - Omega_c) e^{-Ts/tau} (tau_up rising, tau_down falling) over
  /// commands Omega_c in [omega_min, omega_max], from the speed of its current thrust.
  Scalar sample_time = Scalar(0);
  bool motor_rate_limits = true;  ///< with sample_time > 0: apply the motor model limit above

  /// Sequential linearisation (tilting vehicles): at most max_iterations linearisations; stops
  /// earlier when the largest actuator step is below step_tolerance (in units of the
  /// actuator's range). Fixed-rotor vehicles are linear: one iteration.
  int max_iterations = 20;
  Scalar step_tolerance = is_float ? Scalar(1e-5) : Scalar(1e-11);
  /// [actuator units] trust region: the largest tilt-actuator step per linearisation, and its
  /// starting radius. A step the exact model finds lexicographically worse is refused and the
  /// radius divided by 4; two accepted steps in a row at its edge double it (up to this). > 0.
  Scalar trust_region = Scalar(0.25);
  /// [actuator units] the iteration also ends, converged, when a refusal brings the radius
  /// to or below this: no tilt step that long improves any level. > 0.
  Scalar trust_region_tolerance = is_float ? Scalar(1e-4) : Scalar(1e-6);

  /// A level is "achieved" when each of its axes misses by at most achieved_tolerance times
  /// the axis scale.
  Scalar achieved_tolerance = is_float ? Scalar(1e-4) : Scalar(1e-7);
  /// Relative slack of the equalities that hold a level at what it achieved while the later
  /// levels are solved (so round-off cannot make a later level infeasible).
  Scalar hold_slack = is_float ? Scalar(2e-6) : Scalar(1e-9);
  /// Tikhonov weight (relative to the level's curvature) that makes each level's Hessian
  /// positive definite; its bias is removed by proximal_passes re-solves centred at the
  /// previous answer (each shrinks it by about this factor). A level QP that fails on it is
  /// solved again with the weight 1000 times larger, up to 0.1 (docs/allocation.md).
  Scalar proximal_weight = is_float ? Scalar(1e-3) : Scalar(1e-6);
  /// >= 1: at most this many QP solves per level and linearisation; the passes stop early
  /// once one moves the answer by at most step_tolerance.
  int proximal_passes = 4;
};

}  // namespace tiltctl
