#pragma once

/// \file
/// One linearisation of the prioritised allocation: the sequence of level QPs on the linear
/// model w(x + delta) ~ w(x) + J delta (docs/allocation.md "One linearisation"). Level k
/// minimises ||W_k (J_k delta - r_k)||^2 over the step bounds, with the axes of the earlier
/// levels held at what they achieved (on an orthonormal basis of their rows, within a slack on
/// failure); a last level picks the preferred step.

#include <cmath>
#include <limits>

#include "tiltctl/allocation/priority_allocator.hpp"
#include "tiltctl/allocation/priority_workspace.hpp"
#include "tiltctl/core/status.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/qp/active_set_solver.hpp"

namespace tiltctl {

namespace detail {

/// Largest relative Tikhonov weight a failed level QP is retried with (see solve_levels).
template <class Scalar>
inline constexpr Scalar kMaxProximalWeight = Scalar(0.1);

/// Appends the rows of level k (ws.J rows of its axes) to the hold basis ws.hold_rows, made
/// orthonormal by modified Gram-Schmidt (twice), with the value each row has at the level's
/// answer c. A row whose remainder after the basis is below 10 sqrt(eps) of its norm depends
/// on the rows already held (its wrench axis is fixed by them) and is dropped: the held rows
/// stay independent and perfectly conditioned, so a level QP never meets a degenerate or
/// inconsistent set of equalities (the cause of the failed level QPs of a plain row hold).
template <class Scalar, int Nr>
void hold_level(const PriorityAllocator<Scalar, Nr>& al, PriorityWorkspace<Scalar, Nr>& ws,
                int k, const Vector<Scalar, 3 * Nr>& c) noexcept {
  constexpr int Nv = 3 * Nr;
  const Scalar drop = Scalar(10) * std::sqrt(std::numeric_limits<Scalar>::epsilon());
  for (int a = 0; a < 6; ++a) {
    if (al.level_of_axis[static_cast<std::size_t>(a)] != k || ws.num_held >= 6) continue;
    Vector<Scalar, Nv> r = ws.J.row(a).transpose();
    const Scalar n0 = r.norm();
    if (!(n0 > Scalar(0))) continue;
    for (int pass = 0; pass < 2; ++pass) {
      for (int j = 0; j < ws.num_held; ++j) r -= ws.hold_rows.row(j).dot(r) * ws.hold_rows.row(j).transpose();
    }
    const Scalar n1 = r.norm();
    if (!(n1 > drop * n0)) continue;
    ws.hold_rows.row(ws.num_held) = (r / n1).transpose();
    ws.hold_value(ws.num_held) = ws.hold_rows.row(ws.num_held).dot(c);
    ++ws.num_held;
  }
}

/// Solves the level sequence on ws.J, ws.residual, ws.lower/upper and the preference data;
/// ws.step receives the answer. Returns the number of level QPs that failed (their level keeps
/// the previous answer, which satisfies every constraint so far). noexcept, no allocation.
template <class Scalar, int Nr>
int solve_levels(const PriorityAllocator<Scalar, Nr>& al, PriorityWorkspace<Scalar, Nr>& ws) noexcept {
  constexpr int Nv = 3 * Nr;
  using MatH = Matrix<Scalar, Nv, Nv>;
  using VecN = Vector<Scalar, Nv>;
  using Vec6 = Vector<Scalar, 6>;
  const auto& set = al.settings;
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  // Held levels: as equalities on the orthonormal hold basis (hold_level), and, should a
  // solve fail on them, as a slab of +-hold_slack (lbS, ubS).
  ws.num_held = 0;
  ws.hold_rows.setZero();
  ws.hold_value.setZero();
  Vec6 lbA = Vec6::Constant(-inf), ubA = Vec6::Constant(inf);
  Vec6 lbS = lbA, ubS = ubA;
  VecN c = VecN::Zero().cwiseMax(ws.lower).cwiseMin(ws.upper);  // stay put unless asked
  int failures = 0;
  ws.last_qp_failure = Status::Ok;
  MatH H;
  VecN g;
  for (int k = 0; k <= set.num_levels; ++k) {
    const std::size_t ks = static_cast<std::size_t>(k);
    const bool pref = k == set.num_levels;
    if (pref) {
      H = ws.pref_weight.asDiagonal();
      g = -ws.pref_weight.cwiseProduct(ws.pref_target);
    } else {
      H.setZero();
      g.setZero();
      for (int a = 0; a < 6; ++a) {
        if (al.level_of_axis[static_cast<std::size_t>(a)] != k) continue;
        const Scalar w = set.levels[ks].weights[static_cast<std::size_t>(a)];
        const Scalar w2 = w * w;
        H.noalias() += w2 * ws.J.row(a).transpose() * ws.J.row(a);
        g.noalias() -= (w2 * ws.residual(a)) * ws.J.row(a).transpose();
      }
    }
    // Tikhonov term centred at the previous answer: H + mu I > 0, and the re-solves remove its
    // bias (proximal-point iterations on the level's own objective). The level's H has rank
    // <= its axes, so mu sets the condition of the QP (about 1 / weight); a solve that fails
    // on it is tried again with the weight 1000 times larger (a better-conditioned QP, a
    // larger bias that the next linearisation removes), up to kMaxProximalWeight: at most
    // three tries with the default weight.
    // Relative to the largest curvature among the variables free to move (a thrust-only
    // correction fixes the tilts, whose curvature would otherwise set mu for the thrusts).
    Scalar curvature = Scalar(1e-3);
    for (int i = 0; i < Nv; ++i) {
      if (ws.upper(i) > ws.lower(i)) curvature = std::max(curvature, H(i, i));
    }
    const VecN c_level = c;
    bool ok = false, slab = false;
    for (Scalar weight = set.proximal_weight;;
         weight = std::min(Scalar(1000) * weight, kMaxProximalWeight<Scalar>)) {
      const Scalar mu = pref ? Scalar(0) : weight * curvature;
      MatH Hmu = H;
      Hmu.diagonal().array() += mu;
      c = c_level;
      slab = false;
      ok = ws.qp.refactor(Hmu, ws.hold_rows) == Status::Ok;
      if (!ok) ws.last_qp_failure = Status::NonConvex;
      const int passes = pref ? 1 : set.proximal_passes;
      for (int p = 0; ok && p < passes; ++p) {
        const VecN f = g - mu * c;
        Status st = ws.qp.solve(f, ws.lower, ws.upper, slab ? lbS : lbA, slab ? ubS : ubA);
        if (st != Status::Ok && !slab) {
          slab = true;
          ws.qp.reset_working_set();
          st = ws.qp.solve(f, ws.lower, ws.upper, lbS, ubS);
        }
        ok = st == Status::Ok;
        if (!ok) ws.last_qp_failure = st;
        if (!ok) break;
        const VecN next = ws.qp.x().cwiseMax(ws.lower).cwiseMin(ws.upper);
        const Scalar change = (next - c).cwiseAbs().maxCoeff();
        c = next;
        if (p > 0 && change <= set.step_tolerance) break;  // the bias is gone
      }
      if (ok || pref || weight >= kMaxProximalWeight<Scalar>) break;
      ++ws.regularised_retries;
    }
    if (!ok) c = c_level;
    if (!ok) ++failures;
    ws.level_x[ks] = c;
    ws.level_z[ks] = ok ? ws.qp.multipliers_bounds() : VecN::Zero();
    ws.level_y[ks] = ok ? ws.qp.multipliers_constraints() : Vec6::Zero();
    ws.level_lbA[ks] = slab ? lbS : lbA;
    ws.level_ubA[ks] = slab ? ubS : ubA;
    ws.level_held[ks] = ws.num_held;
    if (pref) break;
    // Hold this level's axes at what it achieved.
    const int before = ws.num_held;
    hold_level(al, ws, k, c);
    for (int j = before; j < ws.num_held; ++j) {
      const Scalar held = ws.hold_value(j);
      const Scalar slack = set.hold_slack * std::max(Scalar(1), std::abs(held));
      lbA(j) = ubA(j) = held;
      lbS(j) = held - slack;
      ubS(j) = held + slack;
    }
  }
  ws.step = c;
  return failures;
}

}  // namespace detail
}  // namespace tiltctl
