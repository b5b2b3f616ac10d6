#pragma once

/// \file
/// Settings of the dual active-set QP solver (`ActiveSetSolver<Scalar, Nv, Nc>::Settings`).

#include <type_traits>

namespace tiltctl::qp {

/// Tuning of `ActiveSetSolver`. The defaults suit double-precision MPC problems and the
/// Maros–Mészáros dense set; `float` gets looser defaults (chosen by the Scalar type).
///
/// All tolerances are relative (scaled), see docs/qp.md "Tolerances".
/// \tparam Scalar float or double
template <class Scalar>
struct ActiveSetSettings {
  /// Cap on active-set iterations (one iteration = one constraint added, removed or
  /// exchanged). solve() returns MaxIterations when it is hit; iterations() never exceeds it.
  int max_iterations = 1000;

  /// Primal feasibility, each constraint on its own scale: bound i holds when
  /// x_i <= ub_i + tolerance * (1 + |ub_i|) (and likewise at lb_i); row j when its violation
  /// is at most tolerance * (1 + |bound_j| + |a_j|'|x|), the rounding error of a_j'x. Never
  /// scaled by an unrelated entry.
  Scalar tolerance = std::is_same<Scalar, float>::value ? Scalar(1e-5) : Scalar(1e-10);

  /// Dual feasibility: a working-set multiplier of the wrong sign blocks only when it is wrong
  /// by more than dual_tolerance * (1 + max|lambda|).
  Scalar dual_tolerance = std::is_same<Scalar, float>::value ? Scalar(1e-6) : Scalar(1e-12);

  /// A constraint whose normal is this close (relative squared distance in the least-distance
  /// metric, D_kk / ||m_k||^2) to the span of the working set is treated as linearly dependent.
  Scalar singular_tolerance = std::is_same<Scalar, float>::value ? Scalar(1e-6) : Scalar(1e-12);

  /// Iterations without strict progress of the dual objective before the cycling guard fires
  /// (first: refactorise the working set; second: return Cycling). 0 = automatic, 3 n + 30.
  int cycle_limit = 0;

  /// Cap on the iterative-refinement steps of (x, lambda) on the KKT system of the working
  /// set, taken at the end and, when the working set is ill-conditioned, at every full step.
  /// Refinement stops as soon as the residuals are at round-off level (usually after 0 or 1
  /// step; each costs about one iteration). Recovers accuracy when H is ill-conditioned.
  int refinement_steps = 5;

  /// Constraints added per full step while a solve builds a large working set (from its
  /// third full step on, while the set holds at most n/2 rows): the most violated one and,
  /// while their normals are independent of the set, the next most violated ones (each
  /// counts as an iteration). One added needlessly leaves again through the ratio test.
  /// Saves primal points and scans, the dominant cost of an iteration, when many
  /// constraints become active at once (after a set-point step); 1 is the classic method.
  int additions_per_step = 3;

  /// Semidefinite H (an eigenvalue of the equilibrated H within n eps lambda_max of 0): the
  /// proximal-point iterations solve inner QPs with H + eps I, eps = proximal_epsilon *
  /// max(lambda_max, 1) of the equilibrated H (whose diagonal is ~1). Range [0, 1);
  /// 0 refuses such an H in setup() (NonConvex). Larger: better-conditioned inner QPs, more
  /// iterations.
  Scalar proximal_epsilon = std::is_same<Scalar, float>::value ? Scalar(1e-3) : Scalar(1e-6);

  /// Cap on proximal-point iterations per solve (each is one warm-started inner solve; all
  /// share max_iterations). solve() returns NotConverged when it is hit. >= 1.
  int proximal_iterations = 100;
};

}  // namespace tiltctl::qp
