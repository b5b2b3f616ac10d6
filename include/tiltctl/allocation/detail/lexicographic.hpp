#pragma once

/// \file
/// One linearisation of the prioritised allocation: the sequence of level QPs on the linear
/// model w(x + delta) ~ w(x) + J delta (docs/allocation.md "One linearisation"). Level k
/// minimises ||W_k (J_k delta - r_k)||^2 over the step bounds, with the axes of the earlier
/// levels held at what they achieved (within a slack); a last level picks the preferred step.

#include <cmath>
#include <limits>

#include "tiltctl/allocation/priority_allocator.hpp"
#include "tiltctl/allocation/priority_workspace.hpp"
#include "tiltctl/core/status.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/qp/active_set_solver.hpp"

namespace tiltctl {

namespace detail {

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
  // Held axes: as equalities (lbA = ubA; the dual method keeps them in its working set, which
  // is robust), and, should a solve fail on them, as a slab of +-hold_slack (lbS, ubS).
  Vec6 lbA = Vec6::Constant(-inf), ubA = Vec6::Constant(inf);
  Vec6 lbS = lbA, ubS = ubA;
  VecN c = VecN::Zero().cwiseMax(ws.lower).cwiseMin(ws.upper);  // stay put unless asked
  int failures = 0;
  MatH H;
  VecN g;
  for (int k = 0; k <= set.num_levels; ++k) {
    const std::size_t ks = static_cast<std::size_t>(k);
    const bool pref = k == set.num_levels;
    Scalar mu = Scalar(0);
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
      // Tikhonov term centred at the previous answer: H > 0, and the re-solves below remove
      // its bias (proximal-point iterations on the level's own objective).
      mu = set.proximal_weight * std::max(H.diagonal().maxCoeff(), Scalar(1e-3));
      H.diagonal().array() += mu;
    }
    const int passes = pref ? 1 : set.proximal_passes;
    bool ok = ws.qp.refactor(H, ws.J) == Status::Ok;
    bool slab = false;
    for (int p = 0; ok && p < passes; ++p) {
      const VecN f = g - mu * c;
      ok = ws.qp.solve(f, ws.lower, ws.upper, slab ? lbS : lbA, slab ? ubS : ubA) == Status::Ok;
      if (!ok && !slab) {
        slab = true;
        ws.qp.reset_working_set();
        ok = ws.qp.solve(f, ws.lower, ws.upper, lbS, ubS) == Status::Ok;
      }
      if (ok) c = ws.qp.x().cwiseMax(ws.lower).cwiseMin(ws.upper);
    }
    if (!ok) ++failures;
    ws.level_x[ks] = c;
    ws.level_z[ks] = ok ? ws.qp.multipliers_bounds() : VecN::Zero();
    ws.level_y[ks] = ok ? ws.qp.multipliers_constraints() : Vec6::Zero();
    ws.level_lbA[ks] = slab ? lbS : lbA;
    ws.level_ubA[ks] = slab ? ubS : ubA;
    if (pref) break;
    // Hold this level's axes at what it achieved.
    for (int a = 0; a < 6; ++a) {
      if (al.level_of_axis[static_cast<std::size_t>(a)] != k) continue;
      const Scalar held = ws.J.row(a).dot(c);
      const Scalar slack = set.hold_slack * std::max(Scalar(1), std::abs(held));
      lbA(a) = ubA(a) = held;
      lbS(a) = held - slack;
      ubS(a) = held + slack;
    }
  }
  ws.step = c;
  return failures;
}

}  // namespace detail
}  // namespace tiltctl
