#pragma once

/// \file
/// `PriorityWorkspace<Scalar, Nr>`: the run-time scratch of the prioritised allocator (its QP
/// solver and the data of the last linearisation), and `make_priority_workspace`.

#include <array>

#include "tiltctl/allocation/priority_allocator.hpp"
#include "tiltctl/core/result.hpp"
#include "tiltctl/core/status.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/qp/active_set_solver.hpp"

namespace tiltctl {

/// Run-time scratch of `allocate`: the QP solver and the data of the last linearisation,
/// kept for diagnostics (the tests check every level's KKT conditions from it). Build it
/// with `make_priority_workspace`; one per allocator and thread.
template <class Scalar, int Nr>
struct PriorityWorkspace {
  static constexpr int Nv = 3 * Nr;                 ///< QP variables
  static constexpr int Nl = kMaxPriorityLevels + 1;  ///< levels plus the preference
  qp::ActiveSetSolver<Scalar, Nv, 6> qp{};  ///< re-factored per level and linearisation
  /// (6×Nv) Jacobian of the wrench in the allocator's units (rows / wrench_scale, columns
  /// times f_max or s_unit) at the last linearisation point.
  Matrix<Scalar, 6, Nv> J = Matrix<Scalar, 6, Nv>::Zero();
  Vector<Scalar, 6> residual = Vector<Scalar, 6>::Zero();  ///< (6) (w_des - w(x)) / scale
  Vector<Scalar, Nv> lower = Vector<Scalar, Nv>::Zero();   ///< (Nv) step bounds, scaled
  Vector<Scalar, Nv> upper = Vector<Scalar, Nv>::Zero();   ///< (Nv)
  Vector<Scalar, Nv> pref_target = Vector<Scalar, Nv>::Zero();  ///< preference level target
  Vector<Scalar, Nv> pref_weight = Vector<Scalar, Nv>::Ones();  ///< its diagonal weights
  Vector<Scalar, Nv> step = Vector<Scalar, Nv>::Zero();    ///< (Nv) the step taken, scaled
  /// Per level (then the preference, at index num_levels): the answer of its last QP pass,
  /// its bound and row multipliers (ActiveSetSolver signs; rows: hold_rows) and the row bounds.
  std::array<Vector<Scalar, Nv>, static_cast<std::size_t>(Nl)> level_x{}, level_z{};
  std::array<Vector<Scalar, 6>, static_cast<std::size_t>(Nl)> level_y{}, level_lbA{},
      level_ubA{};
  /// Rows held by the level being solved: an orthonormal basis (num_held rows, the rest zero)
  /// of the Jacobian rows of the earlier levels' axes, and the value each held row keeps;
  /// level k of the last linearisation held the first level_held[k] rows.
  Matrix<Scalar, 6, Nv> hold_rows = Matrix<Scalar, 6, Nv>::Zero();
  Vector<Scalar, 6> hold_value = Vector<Scalar, 6>::Zero();
  int num_held = 0;
  std::array<int, static_cast<std::size_t>(Nl)> level_held{};
  int qp_failures = 0;  ///< level QPs that did not return Ok in the last allocate()
  int correction_failures = 0;  ///< of those: in the thrust-only corrections (fixed tilts)
  /// Level QPs that failed and were solved again with a larger Tikhonov weight (lexicographic.hpp)
  int regularised_retries = 0;
  Status last_qp_failure = Status::Ok;  ///< status of the last failed level QP (Ok: none)
  /// Iterations of the last allocate(): steps accepted and rejected (trust region halved).
  int accepted_steps = 0, rejected_steps = 0;
  /// [actuator units] trust-region radius when the last allocate() stopped.
  Scalar trust_radius = Scalar(0);
};

/// Builds the workspace (sets up its QP with the solver's default settings). Design time.
template <class Scalar, int Nr>
Result<PriorityWorkspace<Scalar, Nr>> make_priority_workspace(
    const PriorityAllocator<Scalar, Nr>& /*allocator*/) {
  using W = PriorityWorkspace<Scalar, Nr>;
  constexpr int Nv = W::Nv;
  Result<W> out{W{}};
  const Status st = out.value().qp.setup(Matrix<Scalar, Nv, Nv>::Identity(),
                                         Matrix<Scalar, 6, Nv>::Zero());
  if (st != Status::Ok) {
    return Result<W>::failure(st, "make_priority_workspace: " + out.value().qp.setup_message());
  }
  return out;
}

}  // namespace tiltctl
