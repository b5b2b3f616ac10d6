#pragma once

/// \file
/// `DualActiveSet<Scalar, Nv, Nc>`: the dual active-set iteration behind `ActiveSetSolver`,
/// on a problem that ActiveSetSolver has already checked and equilibrated (H positive
/// definite, finite data, lb <= ub). It is a dual method of the Goldfarb-Idnani family in
/// least-distance (LDP) form with LDL' updates of the working set (the approach of DAQP:
/// Arnstrom, Bemporad & Axehill, "A dual active-set solver for embedded quadratic programming
/// using recursive LDL' updates", IEEE TAC 2022). Our own implementation.
///
///   minimize   1/2 x'Hx + f'x   subject to  lb <= x <= ub,  lbA <= A x <= ubA,   H > 0.
///
/// With H = L L' and u = L' x + L^{-1} f the problem is the least-distance problem
///   minimize 1/2 ||u||^2   subject to  m_r' u  (<= or >=)  b_r + m_r' v,   v = L^{-1} f,
/// with normals m_r = L^{-1} c_r (c_r = e_i for bound i: no row stored; a_j for row j). Its
/// dual Hessian G = C H^{-1} C' and the maps H^{-1} C' are precomputed by setup()
/// (dual_gram.hpp); solve() only forms x_unc = -H^{-1} f and the shifted bounds.
///
/// Feasibility tolerances (docs/qp.md "Tolerances"): bound i is violated when its violation
/// exceeds tolerance * (unit_i + |bound|), where unit_i is the "1" of that variable in the
/// caller's units (1 / d_i after the scaling x = D x~); row j when its violation exceeds
/// tolerance * (1 + |bound| + |a_j|'|x|), the rounding error of the row. Never by an entry of
/// an unrelated constraint or variable.

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "tiltctl/core/status.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/qp/detail/dual_gram.hpp"
#include "tiltctl/qp/detail/working_set.hpp"
#include "tiltctl/qp/settings.hpp"

namespace tiltctl::qp::detail {

/// The data of one solve, in the solver's (equilibrated) units; filled by ActiveSetSolver.
template <class Scalar, int Nv, int Nc>
struct SolveData {
  Vector<Scalar, Nv> f, lb, ub;  ///< (n) linear term and simple bounds
  Vector<Scalar, Nv> unit;       ///< (n) the tolerance's "1" of each variable (design time)
  Vector<Scalar, Nc> lbA, ubA;   ///< (m) row bounds
};

/// \tparam Nv variables n (or Dynamic), \tparam Nc rows m (or Dynamic; may be 0).
template <class Scalar, int Nv, int Nc>
class DualActiveSet {
 public:
  using Index = Eigen::Index;
  using Settings = ActiveSetSettings<Scalar>;
  using VectorNv = Vector<Scalar, Nv>;
  using VectorNc = Vector<Scalar, Nc>;
  using MatrixNvNv = Matrix<Scalar, Nv, Nv>;
  using MatrixNcNv = Matrix<Scalar, Nc, Nv>;

  /// Design time. H (n×n) symmetric positive definite (checked by the caller), A (m×n),
  /// settings valid. Factors H, forms the tables, sizes every buffer; in.unit becomes 1.
  /// NonConvex only when the Cholesky factorisation fails (the caller has already
  /// classified H, so that is a round-off accident at the edge of its test).
  Status setup(const MatrixNvNv& H, const MatrixNcNv& A, const Settings& settings) {
    const Index n = H.rows();
    const Index m = A.rows();
    n_ = n;
    m_ = m;
    settings_ = settings;
    cycle_limit_ = settings.cycle_limit > 0 ? settings.cycle_limit : static_cast<int>(3 * n + 30);
    const Status g = gram_.compute(H, A);
    if (g != Status::Ok) return g;
    ws_.resize(gram_);
    xu_.setZero(n);
    Axu_.setZero(m);
    u_.setZero(n);
    w_.setZero(n);
    x_.setZero(n);
    in.f.setZero(n);
    in.lb.setZero(n);
    in.ub.setZero(n);
    in.unit.setOnes(n);
    in.lbA.setZero(m);
    in.ubA.setZero(m);
    Ax_.setZero(m);
    objective_ = Scalar(0);
    iterations_ = 0;
    keep_working_set_ = false;
    return Status::Ok;
  }

  /// Run time: solves the problem in `in` with at most `max_iterations` iterations, starting
  /// from the previous working set unless reset_working_set() was called or the previous
  /// solve failed. Statuses as ActiveSetSolver::solve (never InvalidArgument: the caller
  /// validates). x(), lambda() and objective() are not checked for finiteness here.
  Status solve(int max_iterations) noexcept {
    iterations_ = 0;
    max_iterations_ = max_iterations;
    load();
    status_ = iterate();
    finish();
    keep_working_set_ = (status_ == Status::Ok || status_ == Status::MaxIterations) && !singular_;
    return status_;
  }

  void reset_working_set() noexcept { keep_working_set_ = false; }
  /// The next solve() starts from the empty set; also cleared by a failed solve.
  bool keeps_working_set() const noexcept { return keep_working_set_; }

  SolveData<Scalar, Nv, Nc> in;  ///< the data of the next solve

  const VectorNv& x() const noexcept { return x_; }
  /// H x at x() (formed for the objective by finish()).
  const VectorNv& hx() const noexcept { return u_; }
  Scalar objective() const noexcept { return objective_; }
  int iterations() const noexcept { return iterations_; }
  Index working_set_size() const noexcept { return ws_.factor.size(); }
  Index working_set_index(Index p) const noexcept { return ws_.index(p); }
  Scalar working_set_multiplier(Index p) const noexcept { return ws_.lambda(p); }
  const DualGram<Scalar, Nv, Nc>& gram() const noexcept { return gram_; }
  Index n() const noexcept { return n_; }
  Index m() const noexcept { return m_; }

 private:
  static constexpr Scalar inf() noexcept { return std::numeric_limits<Scalar>::infinity(); }

  // ---- data loading and warm start -------------------------------------------------------

  void load() noexcept {
    // The unconstrained minimiser and its row values: every shifted bound derives from them.
    gram_.unconstrained(in.f, xu_);
    gram_.a_times(xu_, Axu_);
    if (!keep_working_set_) ws_.clear();
    // The factor of M_W M_W' depends only on H and A, so it stays valid; only the sides
    // (senses) and the shifted bounds d_W change. Entries whose active side is gone go.
    for (Index p = ws_.factor.size() - 1; p >= 0; --p) {
      const Index r = ws_.index(p);
      const Scalar lo = lower(r), hi = upper(r);
      Index s = ws_.sense(p);
      if (lo == hi) {
        s = 0;
      } else if ((s == 0) || (s > 0 && !(hi < inf())) || (s < 0 && !(lo > -inf()))) {
        ws_.remove(p);
        continue;
      }
      ws_.sense(p) = s;
    }
    for (Index p = 0; p < ws_.factor.size(); ++p) {
      ws_.d(p) = shifted_bound(ws_.index(p), ws_.sense(p));
      ws_.lambda(p) = Scalar(0);
    }
    ws_.bounds_changed();
    singular_ = false;
    full_step_ = false;
    ws_.excluded.setZero();
    excluded_any_ = false;
  }

  Scalar lower(Index r) const noexcept { return r < n_ ? in.lb(r) : in.lbA(r - n_); }
  Scalar upper(Index r) const noexcept { return r < n_ ? in.ub(r) : in.ubA(r - n_); }

  /// b_r + m_r' v = b_r - c_r' x_unc: the bound of constraint r in the least-distance
  /// variables (the constraint reads m_r' u <= or >= this).
  Scalar shifted_bound(Index r, Index s) const noexcept {
    const Scalar b = s > 0 ? upper(r) : lower(r);
    return b - (r < n_ ? xu_(r) : Axu_(r - n_));
  }

  // ---- primal point -----------------------------------------------------------------------

  /// The primal point of the dual iterate: x = x_unc - H^{-1} C_W' lambda and
  /// A x = A x_unc - A H^{-1} C_W' lambda (u = -M_W' lambda in the least-distance variables).
  void compute_primal() noexcept {
    values_exact_ = false;
    x_ = xu_;
    Ax_ = Axu_;
    gram_.subtract_columns(ws_.index, ws_.lambda, ws_.factor.size(), x_, Ax_);
  }

  Scalar value(Index r) const noexcept { return r < n_ ? x_(r) : Ax_(r - n_); }
  Scalar side_bound(Index r, Index s) const noexcept { return s > 0 ? upper(r) : lower(r); }

  /// Iterative refinement of (x, lambda) on the KKT system of the working set,
  ///   [H C_W'; C_W 0] [dx; dl] = -[H x + f + C_W' lambda; C_W x - b_W],
  /// with residuals formed from the original H and A and the correction solved through the
  /// factors we have: G_W dl = r_p - M_W' L^{-1} r_s,  dx = -L^{-T} (L^{-1} r_s + M_W' dl).
  /// The correction is small, so its own rounding (which grows with the condition of H) no
  /// longer limits the accuracy of x. Skipped when the residuals are at round-off level.
  void refine() noexcept {
    const Index k = ws_.factor.size();
    const Scalar eps = std::numeric_limits<Scalar>::epsilon();
    for (int it = 0; it < settings_.refinement_steps; ++it) {
      const Scalar xmax = x_.cwiseAbs().maxCoeff();
      // r_s = H x + f + C_W' lambda, in u_.
      gram_.h_times(x_, u_);
      u_ += in.f;
      Scalar gmax = in.f.cwiseAbs().maxCoeff();
      for (Index p = 0; p < k; ++p) {
        gram_.row_axpy(ws_.index(p), ws_.lambda(p), u_);
        gmax = std::max(gmax, std::abs(ws_.lambda(p)) * gram_.row_norm(ws_.index(p)));
      }
      bool small =
          u_.cwiseAbs().maxCoeff() <= Scalar(4) * eps * Scalar(n_) * (gmax + gram_.hmax() * xmax);
      for (Index p = 0; p < k; ++p) {
        const Index r = ws_.index(p);
        const Scalar b = side_bound(r, ws_.sense(p));
        ws_.scratch(p) = value(r) - b;
        small = small && std::abs(ws_.scratch(p)) <=
                             Scalar(4) * eps * (std::abs(b) + quick_magnitude(r, xmax));
      }
      if (small) return;
      // h = H^{-1} r_s in w_; G_W dl = r_p - C_W h; dx = -(h + H^{-1} C_W' dl).
      gram_.hinv_times(u_, w_);
      for (Index p = 0; p < k; ++p) ws_.scratch(p) -= gram_.row_dot(ws_.index(p), w_);
      ws_.factor.solve_in_place(ws_.scratch);
      x_ -= w_;
      for (Index p = 0; p < k; ++p) {
        ws_.lambda(p) += ws_.scratch(p);
        gram_.add_column(ws_.index(p), -ws_.scratch(p), x_, Ax_);
      }
      gram_.a_times(x_, Ax_);
    }
  }

  /// True when every working-set constraint holds to a few ulps at x (with exact row values).
  /// (The rounding error of c_r' x is a few eps * |c_r|'|x| + eps |b|: a bound's value is
  /// x_i itself, so that a small bound is held to its own precision.)
  bool active_residual_small() const noexcept {
    const Scalar eps = std::numeric_limits<Scalar>::epsilon();
    const Scalar xmax = x_.cwiseAbs().maxCoeff();
    for (Index p = 0; p < ws_.factor.size(); ++p) {
      const Index r = ws_.index(p);
      const Scalar b = side_bound(r, ws_.sense(p));
      if (std::abs(value(r) - b) > Scalar(4) * eps * (std::abs(b) + quick_magnitude(r, xmax)))
        return false;
    }
    return true;
  }

  /// An O(1) stand-in for magnitude(r) where refinement decides whether to go on: exact for
  /// a bound, the upper bound ||a_j||_1 ||x||_inf for a row (the exact |a_j|'|x| would cost
  /// n per active row at every refinement; the acceptance of the result, settle_active()
  /// and most_violated(), uses the exact row tolerance).
  Scalar quick_magnitude(Index r, Scalar xmax) const noexcept {
    return r < n_ ? std::abs(x_(r)) : gram_.row_norm1(r) * xmax;
  }

  /// After refinement: puts every active bound's variable on its bound, recomputes A x, and
  /// checks that every active row holds to its tolerance (beyond_tolerance). Refinement
  /// cannot always recover x: when |x| is far below |x_unc| (badly scaled data), the dual
  /// path x = x_unc - H^{-1} C_W' lambda cancels down to the round-off of x_unc, and so do
  /// the corrections. A vertex of bounds is then still exact; an active row that does not
  /// hold means the result failed verification (false).
  bool settle_active() noexcept {
    const Index k = ws_.factor.size();
    for (Index p = 0; p < k; ++p) {
      const Index r = ws_.index(p);
      if (r < n_) x_(r) = ws_.sense(p) > 0 ? in.ub(r) : in.lb(r);
    }
    gram_.a_times(x_, Ax_);
    const Scalar xmax = x_.cwiseAbs().maxCoeff();
    Scalar lmax = Scalar(0);
    for (Index p = 0; p < k; ++p) lmax = std::max(lmax, std::abs(ws_.lambda(p)));
    const Scalar dtol = settings_.dual_tolerance * (Scalar(1) + lmax);
    for (Index p = 0; p < k; ++p) {
      const Index r = ws_.index(p);
      // The corrections may have flipped a multiplier's sign: no longer an optimum.
      if (ws_.sense(p) != 0 && Scalar(ws_.sense(p)) * ws_.lambda(p) < -dtol) return false;
      if (r < n_) continue;
      const Scalar b = side_bound(r, ws_.sense(p) != 0 ? ws_.sense(p) : Index(-1));
      if (beyond_tolerance(r, std::abs(b), std::abs(Ax_(r - n_) - b), xmax)) return false;
    }
    return true;
  }

  /// True when no working-set multiplier has the wrong sign beyond sqrt(dual_tolerance) with
  /// each multiplier weighted by the norm of its normal, ||m_r|| = sqrt(G_rr): lambda_r ||m_r||
  /// is the multiplier in the units of the objective, whatever the scale of c_r. (The
  /// iteration's own test, relative to the largest unweighted multiplier, lets a row with a
  /// tiny normal and a huge multiplier hide a wrong sign elsewhere.) O(k).
  bool signs_hold() const noexcept {
    const Index k = ws_.factor.size();
    Scalar wmax = Scalar(0);
    for (Index p = 0; p < k; ++p)
      wmax = std::max(wmax, std::abs(ws_.lambda(p)) * std::sqrt(ws_.gamma(ws_.index(p))));
    // A check for gross errors, so at the square root of the dual tolerance: the weights
    // amplify the round-off of multipliers with long normals.
    const Scalar dtol = std::sqrt(settings_.dual_tolerance) * (Scalar(1) + wmax);
    for (Index p = 0; p < k; ++p) {
      const Index s = ws_.sense(p);
      if (s != 0 &&
          Scalar(s) * ws_.lambda(p) * std::sqrt(ws_.gamma(ws_.index(p))) < -dtol)
        return false;
    }
    return true;
  }

  /// True when every constraint left out of this solve as redundant (a dependent row whose
  /// null direction failed the infeasibility check) holds at x to its tolerance.
  bool excluded_hold() const noexcept {
    const Scalar xmax = x_.cwiseAbs().maxCoeff();
    for (Index r = 0; r < n_ + m_; ++r) {
      if (ws_.excluded(r) == 0) continue;
      const Scalar v = value(r), lo = lower(r), hi = upper(r);
      if (v > hi && beyond_tolerance(r, std::abs(hi), v - hi, xmax)) return false;
      if (v < lo && beyond_tolerance(r, std::abs(lo), lo - v, xmax)) return false;
    }
    return true;
  }

  /// |c_r|'|x|: |x_i| for bound i, |a_j|'|x| for row j (the scale of the rounding error of
  /// c_r' x). O(1) for a bound, O(n) for a row.
  Scalar magnitude(Index r) const noexcept {
    return r < n_ ? std::abs(x_(r)) : gram_.abs_row_dot(r - n_, x_);
  }

  /// Constraint r with bound magnitude |b| and violation viol: beyond its tolerance,
  /// tolerance * (unit_r + |b|) for a bound, tolerance * (1 + |b| + |a_r|'|x|) for a row?
  /// The row's |a_r|'|x| is formed only when ||a_r||_1 ||x||_inf, its upper bound, leaves the
  /// answer open.
  bool beyond_tolerance(Index r, Scalar b, Scalar viol, Scalar xmax) const noexcept {
    const Scalar tol = settings_.tolerance;
    if (r < n_) return viol > tol * (in.unit(r) + b);
    if (!(viol > tol * (Scalar(1) + b))) return false;
    if (viol > tol * (Scalar(1) + b + gram_.row_norm1(r) * xmax)) return true;
    return viol > tol * (Scalar(1) + b + magnitude(r));
  }

  /// Checks the Farkas certificate y = p (sign-feasible multipliers on the working set with
  /// C_W' y ~ 0 and b_W' y < 0) in the original variables: for every x near the current
  /// scale, y' C x <= y' b would be violated. Guards the Infeasible status against a null
  /// direction that is an artefact of round-off (a consistent, redundant row).
  bool certifies_infeasibility() noexcept {
    const Index k = ws_.factor.size();
    const Scalar xmax = x_.cwiseAbs().maxCoeff();
    u_.setZero();  // scratch: C_W' y
    Scalar gap = Scalar(0), scale = Scalar(0);
    for (Index p = 0; p < k; ++p) {
      const Index r = ws_.index(p);
      const Scalar y = ws_.scratch(p);
      const Scalar b = ws_.sense(p) != 0 ? side_bound(r, ws_.sense(p)) : lower(r);
      gram_.row_axpy(r, y, u_);
      gap += y * b;
      const Scalar unit = r < n_ ? in.unit(r) : Scalar(1);
      scale += std::abs(y) * (unit + std::abs(b) + gram_.row_norm(r) * xmax);
    }
    // |y' C x| <= sum_i |(C'y)_i| (unit_i + ||x||_inf) for x of the current size.
    Scalar residual = Scalar(0);
    for (Index i = 0; i < n_; ++i) residual += std::abs(u_(i)) * (in.unit(i) + xmax);
    return gap + residual < -settings_.tolerance * scale;
  }

  /// A bound on the rounding error of value(r) as compute_primal() forms it,
  /// c_r' x_unc - sum_p ws_.lambdap G(r, w_p): a violation below it may be an artefact (two
  /// nearly identical vertices of a degenerate set would otherwise alternate forever). Zero
  /// once the values come from A itself.
  Scalar rounding_bound(Index r) const noexcept {
    if (values_exact_) return Scalar(0);
    Scalar sum = std::abs(r < n_ ? xu_(r) : Axu_(r - n_));
    for (Index p = 0; p < ws_.factor.size(); ++p)
      sum += std::abs(ws_.lambda(p) * gram_.gram(r, ws_.index(p)));
    return Scalar(8) * std::numeric_limits<Scalar>::epsilon() * sum;
  }

  /// The most violated constraint outside the working set: among those violated beyond their
  /// tolerance, the largest scaled violation (the first index among equals) whose violation
  /// exceeds the rounding bound of its computed value; -1 when there is none. The rounding bound costs k look-ups,
  /// so a scan checks it only for its winner; a rejected winner is passed over by the next
  /// scan (rare: only near a degenerate vertex), which gives the same answer as checking it
  /// for every candidate.
  Index most_violated(Index& sense) const noexcept {
    Scalar xmax = Scalar(-1);   // ||x||_inf, formed only when something is violated
    Scalar rejected_v = inf();  // (scaled violation, index) of the last rejected winner
    Index rejected = -1;
    for (;;) {
      Index best = -1, best_s = 0;
      Scalar best_v = Scalar(0), best_viol = Scalar(0);
      const auto consider = [&](Index r, Scalar val, Scalar lo, Scalar hi) noexcept {
        const Scalar above = val - hi, below = lo - val;
        if (!(above > Scalar(0)) && !(below > Scalar(0))) return;
        const bool up = above > Scalar(0);
        const Scalar viol = up ? above : below;
        const Scalar b = std::abs(up ? hi : lo);
        if (xmax < Scalar(0)) xmax = x_.cwiseAbs().maxCoeff();
        // Which violated constraint enters: the largest violation relative to the scale of
        // the point (a cheap measure, the classic choice); whether it may enter: its own
        // tolerance (beyond_tolerance), checked only for a constraint that would win.
        const Scalar scaled = viol / (Scalar(1) + b + gram_.row_norm(r) * xmax);
        if (scaled > best_v && (scaled < rejected_v || (scaled == rejected_v && r > rejected)) &&
            beyond_tolerance(r, b, viol, xmax)) {
          best_v = scaled;
          best = r;
          best_viol = viol;
          best_s = (lo == hi) ? 0 : (up ? 1 : -1);
        }
      };
      for (Index i = 0; i < n_; ++i) {
        if (ws_.position(i) < 0 && ws_.excluded(i) == 0) consider(i, x_(i), in.lb(i), in.ub(i));
      }
      for (Index j = 0; j < m_; ++j) {
        const Index r = n_ + j;
        if (ws_.position(r) < 0 && ws_.excluded(r) == 0) consider(r, Ax_(j), in.lbA(j), in.ubA(j));
      }
      if (best < 0 || best_viol > rounding_bound(best)) {
        if (best >= 0) sense = best_s;
        return best;
      }
      rejected_v = best_v;
      rejected = best;
    }
  }

  // ---- the dual active-set iteration --------------------------------------------------------

  Status iterate() noexcept {
    const int max_it = max_iterations_;
    int stall = 0;
    int full_steps = 0;  // of this solve
    bool refactorised = false;
    Scalar j_best = Scalar(0);  // dual objective 1/2 l'Gl + d'l at lambda = 0
    Index sing_dir = 0;         // direction of the dependent row's multiplier
    for (;;) {
      if (singular_) {
        if (iterations_ >= max_it) return Status::MaxIterations;
        ++iterations_;
        // The last row depends on the others: move along the null direction p of M_W'
        // (the dual objective falls linearly along it) until a multiplier reaches zero.
        const Index k = ws_.factor.size();
        ws_.factor.singular_direction(ws_.scratch, Scalar(sing_dir));
        Index block = -1;
        Scalar alpha = inf();
        for (Index p = 0; p + 1 < k; ++p) {
          const Index s = ws_.sense(p);
          if (s == 0 || Scalar(s) * ws_.scratch(p) >= Scalar(0)) continue;
          const Scalar a = std::max(Scalar(0), -ws_.lambda(p) / ws_.scratch(p));
          if (a < alpha) {
            alpha = a;
            block = p;
          }
        }
        // No multiplier blocks: the dual is unbounded, a certificate of primal infeasibility,
        // unless the direction is a round-off artefact of a redundant row; then that row
        // leaves the set for the rest of this solve.
        if (block < 0) {
          if (certifies_infeasibility()) return Status::Infeasible;
          const Index r = ws_.index(k - 1);
          ws_.position(r) = -1;
          ws_.excluded(r) = 1;
          excluded_any_ = true;
          ws_.pop_back();
          singular_ = false;
          ++stall;
          if (!guard(stall, refactorised)) return Status::Cycling;
          continue;
        }
        for (Index p = 0; p < k; ++p) ws_.lambda(p) += alpha * ws_.scratch(p);
        const Index r = ws_.index(k - 1), s = ws_.sense(k - 1);
        const Scalar lam = ws_.lambda(k - 1), d = ws_.d(k - 1);
        ws_.position(r) = -1;
        ws_.pop_back();
        ws_.remove(block);
        singular_ = !ws_.append(gram_, r, s, lam, d, settings_.singular_tolerance);
        ++stall;
        if (!guard(stall, refactorised)) return Status::Cycling;
        continue;
      }

      // Constrained stationary point of the working set: G_W lambda* = -d_W.
      const Index k = ws_.factor.size();
      Scalar lmax = Scalar(0);
      ws_.stationary_point();
      for (Index p = 0; p < k; ++p) lmax = std::max(lmax, std::abs(ws_.lambda_star(p)));
      const Scalar dtol = settings_.dual_tolerance * (Scalar(1) + lmax);
      Index block = -1;
      Scalar alpha = inf();
      for (Index p = 0; p < k; ++p) {
        const Index s = ws_.sense(p);
        if (s == 0 || Scalar(s) * ws_.lambda_star(p) >= -dtol) continue;
        const Scalar den = ws_.lambda(p) - ws_.lambda_star(p);
        const Scalar a = std::max(Scalar(0), std::min(Scalar(1), ws_.lambda(p) / den));
        if (a < alpha) {
          alpha = a;
          block = p;
        }
      }
      if (block >= 0) {
        if (iterations_ >= max_it) return Status::MaxIterations;
        ++iterations_;
        // Partial step towards lambda*, then drop the constraint whose multiplier hit zero.
        // A zero-length step (typical right after a warm start, where lambda = 0) blocks every
        // wrong-signed multiplier that is zero at once: dropping them all is one valid step
        // of the dual method and saves a stationary-point solve per constraint.
        if (alpha > Scalar(0)) {
          for (Index p = 0; p < k; ++p)
            ws_.lambda(p) += alpha * (ws_.lambda_star(p) - ws_.lambda(p));
          ws_.remove(block);
        } else {
          for (Index p = k - 1; p >= 0; --p) {
            const Index s = ws_.sense(p);
            if (s != 0 && Scalar(s) * ws_.lambda_star(p) < -dtol &&
                Scalar(s) * ws_.lambda(p) <= Scalar(0))
              ws_.remove(p);
          }
        }
        ++stall;
        if (!guard(stall, refactorised)) return Status::Cycling;
        continue;
      }
      // Full step: lambda* is dual feasible; it is the dual of the LDP on the working set.
      Scalar jstar = Scalar(0);
      for (Index p = 0; p < k; ++p) {
        ws_.lambda(p) = ws_.lambda_star(p);
        jstar += ws_.d(p) * ws_.lambda(p);
      }
      jstar *= Scalar(0.5);
      const Scalar eps = std::numeric_limits<Scalar>::epsilon();
      if (jstar < j_best - Scalar(16) * eps * (Scalar(1) + std::abs(j_best))) {
        j_best = jstar;
        stall = 0;
      } else {
        ++stall;
      }
      compute_primal();
      if (ws_.ill_conditioned()) {
        refine();
        gram_.a_times(x_, Ax_);
        values_exact_ = true;
      }
      full_step_ = true;
      ++full_steps;
      Index sense = 0;
      Index r = most_violated(sense);
      if (r < 0) {
        // Candidate optimum: confirm it with row values from A itself, so the answer never
        // rests on the precomputed products alone; refine (x, lambda) when the working set
        // is ill-conditioned or its constraints are not met to round-off.
        gram_.a_times(x_, Ax_);
        values_exact_ = true;
        if (ws_.ill_conditioned() || !active_residual_small()) {
          refine();
          if (!settle_active()) return Status::NotConverged;
        }
        r = most_violated(sense);
        if (r < 0)
          return (excluded_any_ && !excluded_hold()) || !signs_hold() ? Status::NotConverged
                                                                      : Status::Ok;
      }
      if (iterations_ >= max_it) return Status::MaxIterations;
      ++iterations_;
      if (!guard(stall, refactorised)) return Status::Cycling;
      if (sense == 0)
        sing_dir = upper(r) < (r < n_ ? x_(r) : Ax_(r - n_)) ? 1 : -1;
      else
        sing_dir = sense;
      singular_ = !ws_.append(gram_, r, sense, Scalar(0), shifted_bound(r, sense),
                              settings_.singular_tolerance);
      // More violated constraints join in the same step (while their normals are independent
      // of the set): each one saves a primal point and a scan, the dominant cost of a full
      // step; one that turns out not to be needed leaves again through the ratio test, for
      // the price of a factor update. Worth it when a solve builds a large set (after a
      // set-point step): from the third full step on, while the set holds at most n/2 rows
      // (nearer a vertex the next most violated constraints are more often redundant).
      const bool several = full_steps > 2 && 2 * ws_.factor.size() <= n_;
      const int additions = several ? settings_.additions_per_step : 1;
      for (int added = 1; added < additions && !singular_ && iterations_ < max_it; ++added) {
        Index s2 = 0;
        const Index r2 = most_violated(s2);
        if (r2 < 0) break;
        if (!ws_.append(gram_, r2, s2, Scalar(0), shifted_bound(r2, s2),
                        settings_.singular_tolerance)) {
          ws_.pop_back();
          break;
        }
        ++iterations_;
      }
    }
  }

  /// Cycling guard: first overrun refactorises the working set, the second reports Cycling.
  bool guard(int& stall, bool& refactorised) noexcept {
    if (stall <= cycle_limit_) return true;
    if (refactorised) return false;
    refactorised = true;
    stall = 0;
    ws_.refactorise(gram_, settings_.singular_tolerance);
    singular_ = false;
    return true;
  }

  /// Primal point and objective (the multipliers are the working set's). On Ok, x() is the optimum.
  /// Otherwise x() is the minimiser of the last relaxation solved (the QP restricted to the
  /// working set of the last full step, whose objective bounds the optimum from below), or the
  /// unconstrained minimiser when no full step was taken.
  void finish() noexcept {
    const Index k = ws_.factor.size();
    if (status_ != Status::Ok && !full_step_) {
      for (Index p = 0; p < k; ++p) ws_.lambda(p) = Scalar(0);
      compute_primal();
    }
    gram_.h_times(x_, u_);
    objective_ = Scalar(0.5) * x_.dot(u_) + in.f.dot(x_);
  }

  // ---- data ---------------------------------------------------------------------------------
  Index n_ = 0, m_ = 0;
  Settings settings_{};
  int cycle_limit_ = 0;
  bool keep_working_set_ = false;
  bool singular_ = false;
  bool full_step_ = false;
  bool excluded_any_ = false;  ///< a constraint was left out as redundant in this solve
  bool values_exact_ = false;  ///< Ax_ computed from A (not from the precomputed products)
  Status status_ = Status::InvalidArgument;
  int iterations_ = 0;
  int max_iterations_ = 0;
  Scalar objective_ = Scalar(0);

  detail::DualGram<Scalar, Nv, Nc> gram_;  ///< G = C H^{-1} C', H^{-1} C', H, A'
  detail::WorkingSet<Scalar, Nv, Nc> ws_;  ///< the working set and its LDL' factor

  VectorNv xu_;         ///< (n) unconstrained minimiser -H^{-1} f
  VectorNc Axu_;        ///< (m) A xu_
  VectorNv u_, w_, x_;  ///< scratch, scratch, primal point
  VectorNc Ax_;         ///< (m) A x
};

}  // namespace tiltctl::qp::detail
