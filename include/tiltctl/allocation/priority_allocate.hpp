#pragma once

/// \file
/// `allocate(allocator, workspace, w_des, f_now, q_now, out)`: prioritised allocation of a
/// wrench demand to thrusts and tilt actuators by a sequence of linearisations, each solved as
/// a lexicographic sequence of QPs (docs/allocation.md). Run time: noexcept, fixed size, no
/// allocation, bounded by (2 max_iterations + 1) level sequences of (levels + 1) levels, each
/// at most 6 proximal_passes QP solves (slab re-solves and the retries of lexicographic.hpp).

#include <algorithm>
#include <cmath>
#include <limits>

#include "tiltctl/allocation/allocation_report.hpp"
#include "tiltctl/allocation/detail/lexicographic.hpp"
#include "tiltctl/allocation/priority_allocator.hpp"
#include "tiltctl/core/status.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/tilt_coupling.hpp"
#include "tiltctl/dynamics/wrench.hpp"
#include "tiltctl/dynamics/wrench_jacobians.hpp"

namespace tiltctl {
namespace detail {

/// Absolute bounds of the allocation from the position limits and, with a sample time, the
/// per-sample rate limits around the current (clipped) state f0, s0. `rate_*` says which
/// bound is the rate limit.
template <class Scalar, int Nr>
struct AllocationBounds {
  Vector<Scalar, Nr> f_lo, f_hi;
  Vector<Scalar, 2 * Nr> s_lo, s_hi;
  std::array<bool, static_cast<std::size_t>(3 * Nr)> rate_lo{}, rate_hi{};
};

template <class Scalar, int Nr>
void allocation_bounds(const PriorityAllocator<Scalar, Nr>& al, const Vector<Scalar, Nr>& f0,
                       const Vector<Scalar, 2 * Nr>& s0, AllocationBounds<Scalar, Nr>& b) noexcept {
  const auto& set = al.settings;
  const Scalar Ts = set.sample_time;
  b.f_lo = al.f_min;
  b.f_hi = al.f_max;
  b.rate_lo.fill(false);
  b.rate_hi.fill(false);
  if (Ts > Scalar(0) && set.motor_rate_limits) {
    for (int i = 0; i < Nr; ++i) {
      const auto& c = al.vehicle.rotors[static_cast<std::size_t>(i)].coefficients;
      // Omega+ = Omega_c + (Omega - Omega_c) e^{-Ts/tau}, monotone in Omega_c: the extremes
      // are the commands omega_min (falling, tau_down) and omega_max (rising, tau_up).
      const Scalar Om = std::sqrt(f0(i) / c.k_f);
      const Scalar lo = c.omega_min + (Om - c.omega_min) * std::exp(-Ts / c.tau_down);
      const Scalar hi = c.omega_max + (Om - c.omega_max) * std::exp(-Ts / c.tau_up);
      const Scalar flo = std::min(c.k_f * lo * lo, f0(i)), fhi = std::max(c.k_f * hi * hi, f0(i));
      if (flo > b.f_lo(i)) {
        b.f_lo(i) = flo;
        b.rate_lo[static_cast<std::size_t>(i)] = true;
      }
      if (fhi < b.f_hi(i)) {
        b.f_hi(i) = fhi;
        b.rate_hi[static_cast<std::size_t>(i)] = true;
      }
    }
  }
  for (int k = 0; k < 2 * Nr; ++k) {
    const std::size_t v = static_cast<std::size_t>(Nr + k);
    if (k >= al.map.num_actuators) {
      b.s_lo(k) = b.s_hi(k) = Scalar(0);
      continue;
    }
    b.s_lo(k) = al.map.s_min(k);
    b.s_hi(k) = al.map.s_max(k);
    if (s0(k) - al.s_rate(k) > b.s_lo(k)) {
      b.s_lo(k) = s0(k) - al.s_rate(k);
      b.rate_lo[v] = true;
    }
    if (s0(k) + al.s_rate(k) < b.s_hi(k)) {
      b.s_hi(k) = s0(k) + al.s_rate(k);
      b.rate_hi[v] = true;
    }
  }
}

/// The wrench and its Jacobian in the allocator's units at (f, s): ws.J, and w = B(q) f.
template <class Scalar, int Nr>
void allocation_linearise(const PriorityAllocator<Scalar, Nr>& al, const Vector<Scalar, Nr>& f,
                          const Vector<Scalar, 2 * Nr>& s, PriorityWorkspace<Scalar, Nr>& ws,
                          Vector<Scalar, 6>& w) noexcept {
  RotorState<Scalar, Nr> state;
  joint_angles_from_actuators(al.map, s, state.q);
  for (int i = 0; i < Nr; ++i) {
    state.Omega(i) = std::sqrt(f(i) / al.vehicle.rotors[static_cast<std::size_t>(i)].coefficients.k_f);
  }
  WrenchJacobians<Scalar, Nr> jac;
  wrench_jacobians(al.vehicle, WrenchTerms::static_only(), state, Vector<Scalar, 3>::Zero(), jac);
  w.noalias() = jac.J_w_f * f;
  const Vector<Scalar, 6> inv_scale = al.wrench_scale.cwiseInverse();
  ws.J.setZero();
  for (int i = 0; i < Nr; ++i) ws.J.col(i) = inv_scale.cwiseProduct(jac.J_w_f.col(i)) * al.f_max(i);
  for (int slot = 0; slot < 2 * Nr; ++slot) {
    const int k = al.map.actuator_of_slot[static_cast<std::size_t>(slot)];
    if (k < 0) continue;
    ws.J.col(Nr + k).noalias() +=
        (al.map.gain(slot) * al.s_unit(k)) * inv_scale.cwiseProduct(jac.J_w_q.col(slot));
  }
}

/// Merit vector of (f, s) by the exact static model: entry k < num_levels is level k's
/// weighted error (as LevelReport::error), entry num_levels the preference objective
/// thrust_preference sum (f_i / f_max,i)^2 + tilt_preference sum ((s_k - s_pref,k) / unit_k)^2.
template <class Scalar, int Nr>
void allocation_merit(const PriorityAllocator<Scalar, Nr>& al, const Vector<Scalar, 6>& w_des,
                      const Vector<Scalar, Nr>& f, const Vector<Scalar, 2 * Nr>& s,
                      std::array<Scalar, kMaxPriorityLevels + 1>& m) noexcept {
  const auto& set = al.settings;
  Matrix<Scalar, Nr, 2> q;
  joint_angles_from_actuators(al.map, s, q);
  Matrix<Scalar, 6, Nr> B;
  effectiveness(al.vehicle, q, B, WrenchTerms::static_only());
  const Vector<Scalar, 6> u = (w_des - B * f).cwiseQuotient(al.wrench_scale);
  for (int k = 0; k < set.num_levels; ++k) {
    Scalar e2 = Scalar(0);
    for (int a = 0; a < 6; ++a) {
      if (al.level_of_axis[static_cast<std::size_t>(a)] != k) continue;
      const Scalar w = set.levels[static_cast<std::size_t>(k)].weights[static_cast<std::size_t>(a)];
      e2 += w * w * u(a) * u(a);
    }
    m[static_cast<std::size_t>(k)] = std::sqrt(e2);
  }
  Scalar p = set.thrust_preference * f.cwiseQuotient(al.f_max).squaredNorm();
  for (int k = 0; k < al.map.num_actuators; ++k) {
    const Scalar d = (s(k) - al.s_pref(k)) / al.s_unit(k);
    p += set.tilt_preference * d * d;
  }
  m[static_cast<std::size_t>(set.num_levels)] = p;
}

/// The acceptance rule of the globalised iteration: is the candidate's merit vector `cand`
/// lexicographically no worse than `best` (levels within achieved_tolerance, the preference
/// within hold_slack relative)? Level by level: worse by more than its tolerance rejects;
/// better by more than it decides (the later entries may then be anything); equal within it
/// passes to the next. On acceptance `best` becomes the entry-wise best of the entries up to
/// the deciding one and the candidate's after it, so accepted steps cannot drift a level down
/// by repeated sub-tolerance losses: every level stays within its tolerance of the best it
/// had since a higher level last improved.
template <class Scalar, int Nr>
bool lexicographic_accept(const PriorityAllocator<Scalar, Nr>& al,
                          const std::array<Scalar, kMaxPriorityLevels + 1>& cand,
                          std::array<Scalar, kMaxPriorityLevels + 1>& best) noexcept {
  const auto& set = al.settings;
  const int n = set.num_levels;
  int decisive = n + 1;
  for (int k = 0; k <= n; ++k) {
    const std::size_t ks = static_cast<std::size_t>(k);
    const Scalar tol = k < n ? set.achieved_tolerance
                             : set.hold_slack * std::max(Scalar(1), std::abs(best[ks]));
    if (!(cand[ks] <= best[ks] + tol)) return false;  // also rejects NaN
    if (cand[ks] < best[ks] - tol) {
      decisive = k;
      break;
    }
  }
  for (int k = 0; k <= n; ++k) {
    const std::size_t ks = static_cast<std::size_t>(k);
    best[ks] = k < decisive ? std::min(best[ks], cand[ks]) : cand[ks];
  }
  return true;
}

/// Fills the exact wrench, the level reports and the active limits of `out` from out.f, out.s.
template <class Scalar, int Nr>
void allocation_report(const PriorityAllocator<Scalar, Nr>& al,
                       const AllocationBounds<Scalar, Nr>& b,
                       const Vector<Scalar, 6>& w_des, PriorityAllocation<Scalar, Nr>& out) noexcept {
  const auto& set = al.settings;
  joint_angles_from_actuators(al.map, out.s, out.q);
  for (int i = 0; i < Nr; ++i) {
    out.Omega(i) = rotor_speed_for_thrust(al.vehicle.rotors[static_cast<std::size_t>(i)], out.f(i));
  }
  Matrix<Scalar, 6, Nr> B;
  effectiveness(al.vehicle, out.q, B, WrenchTerms::static_only());
  out.achieved.noalias() = B * out.f;
  out.unallocated = w_des - out.achieved;
  out.num_levels = set.num_levels;
  bool all = true;
  for (int k = 0; k < set.num_levels; ++k) {
    const std::size_t ks = static_cast<std::size_t>(k);
    LevelReport<Scalar>& lr = out.levels[ks];
    lr.name = set.levels[ks].name;
    lr.achieved = true;
    Scalar e2 = Scalar(0);
    for (int a = 0; a < 6; ++a) {
      if (al.level_of_axis[static_cast<std::size_t>(a)] != k) continue;
      const Scalar u = out.unallocated(a) / al.wrench_scale(a);
      const Scalar w = set.levels[ks].weights[static_cast<std::size_t>(a)];
      e2 += w * w * u * u;
      if (!(std::abs(u) <= set.achieved_tolerance)) lr.achieved = false;
    }
    lr.error = std::sqrt(e2);
    all = all && lr.achieved;
  }
  for (int k = set.num_levels; k < kMaxPriorityLevels; ++k) {
    out.levels[static_cast<std::size_t>(k)] = LevelReport<Scalar>{};
  }
  out.num_active_limits = 0;
  const Scalar tol = Scalar(1000) * std::numeric_limits<Scalar>::epsilon();
  auto note = [&](LimitVariable var, int index, bool upper, bool rate) {
    ActiveLimit& l = out.active_limits[static_cast<std::size_t>(out.num_active_limits++)];
    l.variable = var;
    l.index = index;
    l.upper = upper;
    l.rate = rate;
  };
  for (int i = 0; i < Nr; ++i) {
    const std::size_t is = static_cast<std::size_t>(i);
    const Scalar t = tol * al.f_max(i);
    if (out.f(i) <= b.f_lo(i) + t) {
      note(LimitVariable::Thrust, i, false, b.rate_lo[is]);
    } else if (out.f(i) >= b.f_hi(i) - t) {
      note(LimitVariable::Thrust, i, true, b.rate_hi[is]);
    }
  }
  for (int k = 0; k < al.map.num_actuators; ++k) {
    const std::size_t v = static_cast<std::size_t>(Nr + k);
    const Scalar t = tol * al.s_unit(k);
    if (out.s(k) <= b.s_lo(k) + t) {
      note(LimitVariable::TiltActuator, k, false, b.rate_lo[v]);
    } else if (out.s(k) >= b.s_hi(k) - t) {
      note(LimitVariable::TiltActuator, k, true, b.rate_hi[v]);
    }
  }
  out.status = all ? Status::Ok : Status::Infeasible;
}

}  // namespace detail

/// Allocates the wrench demand w_des to thrusts and tilt actuators by priority.
///
/// Level by level (PriorityAllocatorSettings::levels), each level comes as close to its part
/// of the demand as the limits allow without giving up anything a higher level achieved; the
/// preference level then picks the least thrust and the preferred tilts among the remaining
/// choices. The tilt enters by sequential linearisation of the exact static model about
/// (f, s), from the current state, with a trust region on the tilt step.
///
/// \param allocator from make_priority_allocator, \param workspace from
/// make_priority_workspace (scratch; holds the last linearisation for diagnostics),
/// \param w_des (6) [Mx My Mz Fx Fy Fz] demand [N m; N], body FLU, about the CG,
/// \param f_now (Nr) [N] thrusts now (the rate limits' reference and the first linearisation
/// point), \param q_now (Nr×2) [rad] tilt-joint angles now (mapped to actuator positions in
/// least squares), \param[out] out the allocation and its report.
/// \return Ok when every level is achieved; Infeasible when some is not (out is still a valid
///         allocation, within every limit); NotConverged when a level QP failed (its level kept
///         the previous answer, still within every limit); InvalidArgument when an input is not
///         finite (out then holds the current state, clipped into the limits; a non-finite
///         thrust becomes f_min, a non-finite actuator position the middle of its range).
/// \note Run time: noexcept, no allocation, at most settings.max_iterations linearisations.
template <class Scalar, int Nr>
Status allocate(const PriorityAllocator<Scalar, Nr>& allocator,
                PriorityWorkspace<Scalar, Nr>& workspace,
                const detail::NonDeduced<Vector<Scalar, 6>>& w_des,
                const detail::NonDeduced<Vector<Scalar, Nr>>& f_now,
                const detail::NonDeduced<Matrix<Scalar, Nr, 2>>& q_now,
                PriorityAllocation<Scalar, Nr>& out) noexcept {
  const auto& al = allocator;
  const auto& set = al.settings;
  auto& ws = workspace;
  // The current state, clipped: the safe answer and the first linearisation point.
  Vector<Scalar, Nr> f0;
  for (int i = 0; i < Nr; ++i) {
    const Scalar fi = f_now(i);
    f0(i) = std::isfinite(static_cast<double>(fi)) ? std::min(std::max(fi, al.f_min(i)), al.f_max(i))
                                                   : al.f_min(i);
  }
  Vector<Scalar, 2 * Nr> s0;
  actuators_from_joint_angles(al.map, q_now, s0);
  clamp_tilt_actuators(al.map, s0);
  detail::AllocationBounds<Scalar, Nr> b;
  detail::allocation_bounds(al, f0, s0, b);
  out.f = f0;
  out.s = s0;
  out.iterations = 0;
  out.converged = false;
  ws.qp_failures = 0;
  ws.regularised_retries = 0;
  if (!w_des.allFinite() || !f_now.allFinite() || !q_now.allFinite()) {
    detail::allocation_report(al, b, w_des, out);
    for (auto& l : out.levels) l.achieved = false;
    out.status = Status::InvalidArgument;
    return out.status;
  }
  constexpr int Nv = 3 * Nr;
  constexpr std::size_t Nm = static_cast<std::size_t>(kMaxPriorityLevels + 1);
  std::array<Scalar, Nm> best{}, cand{};
  detail::allocation_merit(al, w_des, out.f, out.s, best);
  Vector<Scalar, Nr> f_try;
  Vector<Scalar, 2 * Nr> s_try = out.s;
  Vector<Scalar, 6> w;
  Scalar radius = set.trust_region;
  bool linearised = false;
  int accepted_in_row = 0;
  ws.accepted_steps = ws.rejected_steps = ws.correction_failures = 0;
  // The level data of the linearisation at (f, s) (the trust region is set by `bounds`).
  auto linearise = [&](const Vector<Scalar, Nr>& f, const Vector<Scalar, 2 * Nr>& s) {
    detail::allocation_linearise(al, f, s, ws, w);
    ws.residual = (w_des - w).cwiseQuotient(al.wrench_scale);
    for (int i = 0; i < Nr; ++i) {
      ws.lower(i) = (b.f_lo(i) - f(i)) / al.f_max(i);
      ws.upper(i) = (b.f_hi(i) - f(i)) / al.f_max(i);
      ws.pref_target(i) = -f(i) / al.f_max(i);  // least thrust
      ws.pref_weight(i) = set.thrust_preference;
    }
    for (int k = 0; k < 2 * Nr; ++k) {
      ws.pref_target(Nr + k) = (al.s_pref(k) - s(k)) / al.s_unit(k);
      ws.pref_weight(Nr + k) = set.tilt_preference;
    }
  };
  auto bounds = [&](const Vector<Scalar, 2 * Nr>& s, Scalar r) {
    for (int k = 0; k < 2 * Nr; ++k) {
      const int v = Nr + k;
      const Scalar u = al.s_unit(k);
      ws.lower(v) = std::max(b.s_lo(k) - s(k), -r) / u;
      ws.upper(v) = std::min(b.s_hi(k) - s(k), r) / u;
    }
    ws.lower = ws.lower.cwiseMin(Vector<Scalar, Nv>::Zero());  // round-off: 0 stays feasible
    ws.upper = ws.upper.cwiseMax(Vector<Scalar, Nv>::Zero());
  };
  // At the current tilts the wrench is linear in the thrusts: start from the best thrusts
  // there (one level sequence with the tilts fixed), so that even a call whose every tilt
  // step is refused returns thrusts that are lexicographically optimal for its tilts.
  // The best thrusts for fixed tilts s, from f (one level sequence with the tilt steps fixed
  // at zero: exact, the wrench being linear in the thrusts there), into f_try.
  auto best_thrusts = [&](const Vector<Scalar, Nr>& f, const Vector<Scalar, 2 * Nr>& s) {
    linearise(f, s);
    bounds(s, Scalar(0));
    const int fails = detail::solve_levels(al, ws);
    ws.correction_failures += fails;
    ws.qp_failures += fails;
    for (int i = 0; i < Nr; ++i) {
      f_try(i) = std::min(std::max(f(i) + ws.step(i) * al.f_max(i), b.f_lo(i)), b.f_hi(i));
    }
  };
  if (al.map.num_actuators > 0) {
    best_thrusts(out.f, out.s);
    detail::allocation_merit(al, w_des, f_try, out.s, cand);
    if (detail::lexicographic_accept(al, cand, best)) out.f = f_try;
  }
  // Globalised SQP: each iteration solves the levels on the linearisation at the current point
  // within the trust region, evaluates the step by the exact model, and takes it only when the
  // merit vector does not get lexicographically worse; otherwise the radius halves and the
  // same linearisation is solved again. Accepted steps double the radius (up to trust_region).
  for (int it = 0; it < set.max_iterations; ++it) {
    out.iterations = it + 1;
    if (!linearised) {
      linearise(out.f, out.s);
      linearised = true;
    }
    bounds(out.s, radius);
    ws.qp_failures += detail::solve_levels(al, ws);
    Scalar step = Scalar(0), tilt_step = Scalar(0);
    for (int i = 0; i < Nr; ++i) {
      step = std::max(step, std::abs(ws.step(i)));
      f_try(i) = std::min(std::max(out.f(i) + ws.step(i) * al.f_max(i), b.f_lo(i)), b.f_hi(i));
    }
    for (int k = 0; k < al.map.num_actuators; ++k) {
      step = std::max(step, std::abs(ws.step(Nr + k)));
      tilt_step = std::max(tilt_step, std::abs(ws.step(Nr + k)) * al.s_unit(k));
      s_try(k) = std::min(std::max(out.s(k) + ws.step(Nr + k) * al.s_unit(k), b.s_lo(k)), b.s_hi(k));
    }
    if (step <= set.step_tolerance) {  // a fixed point of the iteration
      out.converged = true;
      break;
    }
    if (al.map.num_actuators > 0 && tilt_step > Scalar(0)) {
      // Second-order correction: at the candidate's tilts the wrench is linear in the thrusts,
      // so one more level sequence with the tilts fixed gives the candidate its best thrusts
      // exactly. Without it the step along a held level's tangent loses that level at second
      // order and the rule below refuses most steps (the Maratos effect).
      const Vector<Scalar, Nr> f_step = f_try;
      best_thrusts(f_step, s_try);
      linearised = false;
    }
    detail::allocation_merit(al, w_des, f_try, s_try, cand);
    if (detail::lexicographic_accept(al, cand, best)) {
      ++ws.accepted_steps;
      out.f = f_try;
      out.s = s_try;
      linearised = false;
      // Grow only after two accepted steps in a row at the radius's edge: growing straight
      // after a refusal brings back the refused radius and cycles.
      if (tilt_step >= Scalar(0.5) * radius && ++accepted_in_row >= 2) {
        radius = std::min(Scalar(2) * radius, set.trust_region);
      }
      if (al.map.num_actuators == 0) {  // fixed rotors: the model is exact, one step is the answer
        out.converged = true;
        break;
      }
    } else {
      ++ws.rejected_steps;
      accepted_in_row = 0;
      radius = Scalar(0.25) * std::min(radius, tilt_step);
      if (al.map.num_actuators == 0 || tilt_step <= Scalar(0)) break;  // refused an exact step
      // No tilt step longer than trust_region_tolerance improves the merit vector: a
      // lexicographic local optimum to that resolution (typically an infeasible level at its
      // best tilt, which the later levels would like to move).
      if (radius <= set.trust_region_tolerance) {
        out.converged = true;
        break;
      }
    }
  }
  ws.trust_radius = radius;
  detail::allocation_report(al, b, w_des, out);
  if (ws.qp_failures > 0) out.status = Status::NotConverged;
  return out.status;
}

}  // namespace tiltctl
