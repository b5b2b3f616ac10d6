#pragma once

/// \file
/// `ActiveSetSolver<Scalar, Nv, Nc>`: dense convex QP by a dual active-set method of the
/// Goldfarb–Idnani family, in least-distance (LDP) form with LDL' updates of the working set
/// (the approach of DAQP: Arnström, Bemporad & Axehill, "A dual active-set solver for embedded
/// quadratic programming using recursive LDL' updates", IEEE TAC 2022). Our own implementation.
///
///   minimize   1/2 x'Hx + f'x   subject to  lb <= x <= ub,  lbA <= A x <= ubA,   H > 0.
///
/// With H = L L' and u = L' x + L^{-1} f the problem is the least-distance problem
///   minimize 1/2 ||u||^2   subject to  m_r' u  (<= or >=)  b_r + m_r' v,   v = L^{-1} f,
/// with normals m_r = L^{-1} c_r (c_r = e_i for bound i: no row stored; a_j for row j). Its
/// dual Hessian G = C H^{-1} C' and the maps H^{-1} C' are precomputed by setup()
/// (detail/dual_gram.hpp); solve() only forms x_unc = -H^{-1} f and the shifted bounds.
/// docs/qp.md describes the algorithm, its cost and its statuses.

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "tiltctl/core/status.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/qp/detail/dual_gram.hpp"
#include "tiltctl/qp/detail/working_set.hpp"
#include "tiltctl/qp/settings.hpp"

namespace tiltctl::qp {

/// Dense dual active-set QP solver, warm-started from the previous working set.
///
/// \tparam Scalar float or double
/// \tparam Nv number of variables n (or Eigen::Dynamic)
/// \tparam Nc number of general constraint rows m (or Eigen::Dynamic; may be 0)
///
/// Fixed sizes keep every buffer inside the object (about (2 Nv^2 + Nv Nc) scalars; keep each
/// fixed matrix under Eigen's 128 KiB stack-object limit, i.e. Nv, Nc <= ~120 for double, or
/// use Eigen::Dynamic). With Eigen::Dynamic, setup() sizes every buffer once.
template <class Scalar = double, int Nv = Eigen::Dynamic, int Nc = Eigen::Dynamic>
class ActiveSetSolver {
  static_assert(std::is_floating_point<Scalar>::value, "Scalar must be float or double");

 public:
  using Index = Eigen::Index;
  using Settings = ActiveSetSettings<Scalar>;
  using VectorNv = Vector<Scalar, Nv>;        ///< (n)
  using VectorNc = Vector<Scalar, Nc>;        ///< (m)
  using MatrixNvNv = Matrix<Scalar, Nv, Nv>;  ///< (n×n)
  using MatrixNcNv = Matrix<Scalar, Nc, Nv>;  ///< (m×n)

  /// \designtime Checks the data, factors H = L L' once and forms L^{-1} and L^{-1} A'.
  /// May allocate (Dynamic sizes only). Clears the working set.
  /// \param[in] H (n×n) symmetric positive definite Hessian
  /// \param[in] A (m×n) constraint matrix; may have zero rows
  /// \return Ok; InvalidArgument (sizes, non-finite entries, asymmetric H, bad settings);
  ///         NonConvex (H not numerically positive definite).
  Status setup(const MatrixNvNv& H, const MatrixNcNv& A, const Settings& settings = {}) {
    ready_ = false;
    const Index n = H.rows();
    const Index m = A.rows();
    if (n < 1 || H.cols() != n || (m > 0 && A.cols() != n)) return Status::InvalidArgument;
    if (settings.max_iterations < 0 || !(settings.tolerance > 0) ||
        !(settings.dual_tolerance >= 0) || !(settings.singular_tolerance > 0) ||
        settings.cycle_limit < 0 || settings.refinement_steps < 0 ||
        settings.additions_per_step < 1)
      return Status::InvalidArgument;
    if (!H.allFinite() || (m > 0 && !A.allFinite())) return Status::InvalidArgument;
    const Scalar hmax = H.cwiseAbs().maxCoeff();
    const Scalar eps = std::numeric_limits<Scalar>::epsilon();
    if ((H - H.transpose()).cwiseAbs().maxCoeff() > Scalar(100) * eps * hmax)
      return Status::InvalidArgument;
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
    mult_bounds_.setZero(n);
    mult_rows_.setZero(m);
    lb_.setZero(n);
    f_.setZero(n);
    ub_.setZero(n);
    lbA_.setZero(m);
    ubA_.setZero(m);
    Ax_.setZero(m);
    objective_ = Scalar(0);
    iterations_ = 0;
    keep_working_set_ = false;
    ready_ = true;
    return Status::Ok;
  }

  /// \realtime Solves the QP for new linear term and bounds; noexcept, allocation-free,
  /// at most Settings::max_iterations iterations. Starts from the previous working set unless
  /// reset_working_set() was called or the previous solve failed.
  /// \param[in] f (n) linear term
  /// \param[in] lb, ub (n) simple bounds, -inf/+inf allowed, lb <= ub (lb = ub fixes x_i)
  /// \param[in] lbA, ubA (m) row bounds, -inf/+inf allowed, lbA <= ubA (equal: equality)
  /// \return Ok; Infeasible (certified by dual unboundedness); MaxIterations or Cycling (x()
  ///         is then the minimiser of the last relaxation solved, a lower bound on the
  ///         optimum, not feasible in general); InvalidArgument (no setup, wrong sizes, NaN,
  ///         lb > ub, lb = +inf or ub = -inf).
  Status solve(const VectorNv& f, const VectorNv& lb, const VectorNv& ub, const VectorNc& lbA,
               const VectorNc& ubA) noexcept {
    iterations_ = 0;
    status_ = load(f, lb, ub, lbA, ubA);
    if (status_ != Status::Ok) {
      keep_working_set_ = false;
      return status_;
    }
    status_ = iterate();
    finish();
    keep_working_set_ = (status_ == Status::Ok || status_ == Status::MaxIterations) && !singular_;
    return status_;
  }

  /// \realtime The next solve() starts from the empty working set (the unconstrained minimum).
  void reset_working_set() noexcept { keep_working_set_ = false; }

  /// (n) primal solution of the last solve.
  const VectorNv& x() const noexcept { return x_; }
  /// (n) multipliers of the simple bounds: > 0 at ub, < 0 at lb, 0 when inactive.
  const VectorNv& multipliers_bounds() const noexcept { return mult_bounds_; }
  /// (m) multipliers of the rows: > 0 at ubA, < 0 at lbA, 0 when inactive.
  const VectorNc& multipliers_constraints() const noexcept { return mult_rows_; }
  /// 1/2 x'Hx + f'x at x().
  Scalar objective() const noexcept { return objective_; }
  /// Iterations of the last solve (<= Settings::max_iterations).
  int iterations() const noexcept { return iterations_; }
  /// Status of the last solve.
  Status status() const noexcept { return status_; }
  /// Size of the working set at the end of the last solve.
  Index working_set_size() const noexcept { return ws_.factor.size(); }
  /// Constraint index of working-set entry p: i < n is bound i, n + j is row j.
  Index working_set_index(Index p) const noexcept { return ws_.index(p); }
  /// Number of variables n and rows m given to setup().
  Index num_variables() const noexcept { return n_; }
  Index num_constraints() const noexcept { return m_; }
  /// The settings given to setup().
  const Settings& settings() const noexcept { return settings_; }

 private:
  static constexpr Scalar inf() noexcept { return std::numeric_limits<Scalar>::infinity(); }

  // ---- data loading and warm start -------------------------------------------------------

  Status load(const VectorNv& f, const VectorNv& lb, const VectorNv& ub, const VectorNc& lbA,
              const VectorNc& ubA) noexcept {
    if (!ready_) return Status::InvalidArgument;
    if (f.size() != n_ || lb.size() != n_ || ub.size() != n_ || lbA.size() != m_ ||
        ubA.size() != m_)
      return Status::InvalidArgument;
    for (Index i = 0; i < n_; ++i) {
      if (!std::isfinite(f(i)) || !bounds_ok(lb(i), ub(i))) return Status::InvalidArgument;
      f_(i) = f(i);
      lb_(i) = lb(i);
      ub_(i) = ub(i);
    }
    for (Index j = 0; j < m_; ++j) {
      if (!bounds_ok(lbA(j), ubA(j))) return Status::InvalidArgument;
      lbA_(j) = lbA(j);
      ubA_(j) = ubA(j);
    }
    // The unconstrained minimiser and its row values: every shifted bound derives from them.
    gram_.unconstrained(f, xu_);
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
    return Status::Ok;
  }

  static bool bounds_ok(Scalar lo, Scalar hi) noexcept {
    return !std::isnan(lo) && !std::isnan(hi) && lo <= hi && lo < inf() && hi > -inf();
  }

  Scalar lower(Index r) const noexcept { return r < n_ ? lb_(r) : lbA_(r - n_); }
  Scalar upper(Index r) const noexcept { return r < n_ ? ub_(r) : ubA_(r - n_); }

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
      u_ += f_;
      Scalar gmax = f_.cwiseAbs().maxCoeff();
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
                             Scalar(4) * eps * (std::abs(b) + gram_.row_norm(r) * xmax);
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
  bool active_residual_small() const noexcept {
    const Scalar eps = std::numeric_limits<Scalar>::epsilon();
    const Scalar xmax = x_.cwiseAbs().maxCoeff();
    for (Index p = 0; p < ws_.factor.size(); ++p) {
      const Index r = ws_.index(p);
      const Scalar b = side_bound(r, ws_.sense(p));
      if (std::abs(value(r) - b) > Scalar(4) * eps * (std::abs(b) + gram_.row_norm(r) * xmax))
        return false;
    }
    return true;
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
      scale += std::abs(y) * (Scalar(1) + std::abs(b) + gram_.row_norm(r) * xmax);
    }
    const Scalar residual = u_.template lpNorm<1>() * (Scalar(1) + xmax);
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

  /// The most violated constraint outside the working set: the largest scaled violation
  /// above the tolerance (the first index among equals) whose violation exceeds the rounding
  /// bound of its computed value; -1 when there is none. The rounding bound costs k look-ups,
  /// so a scan checks it only for its winner; a rejected winner is passed over by the next
  /// scan (rare: only near a degenerate vertex), which gives the same answer as checking it
  /// for every candidate.
  Index most_violated(Index& sense) const noexcept {
    Scalar xmax = Scalar(-1);   // ||x||_inf, formed only when something is violated
    Scalar rejected_v = inf();  // (scaled violation, index) of the last rejected winner
    Index rejected = -1;
    for (;;) {
      Index best = -1, best_s = 0;
      Scalar best_v = settings_.tolerance, best_viol = Scalar(0);
      const auto consider = [&](Index r, Scalar val, Scalar lo, Scalar hi) noexcept {
        const Scalar above = val - hi, below = lo - val;
        if (!(above > Scalar(0)) && !(below > Scalar(0))) return;
        const bool up = above > Scalar(0);
        const Scalar viol = up ? above : below;
        if (xmax < Scalar(0)) xmax = x_.cwiseAbs().maxCoeff();
        const Scalar scaled =
            viol / (Scalar(1) + std::abs(up ? hi : lo) + gram_.row_norm(r) * xmax);
        if (scaled > best_v && (scaled < rejected_v || (scaled == rejected_v && r > rejected))) {
          best_v = scaled;
          best = r;
          best_viol = viol;
          best_s = (lo == hi) ? 0 : (up ? 1 : -1);
        }
      };
      for (Index i = 0; i < n_; ++i) {
        if (ws_.position(i) < 0 && ws_.excluded(i) == 0) consider(i, x_(i), lb_(i), ub_(i));
      }
      for (Index j = 0; j < m_; ++j) {
        const Index r = n_ + j;
        if (ws_.position(r) < 0 && ws_.excluded(r) == 0) consider(r, Ax_(j), lbA_(j), ubA_(j));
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
    const int max_it = settings_.max_iterations;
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
        if (ws_.ill_conditioned() || !active_residual_small()) refine();
        r = most_violated(sense);
        if (r < 0) return Status::Ok;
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

  /// Iterative refinement, primal point, multipliers and objective. On Ok, x() is the optimum.
  /// Otherwise x() is the minimiser of the last relaxation solved (the QP restricted to the
  /// working set of the last full step, whose objective bounds the optimum from below), or the
  /// unconstrained minimiser when no full step was taken.
  void finish() noexcept {
    const Index k = ws_.factor.size();
    if (status_ != Status::Ok && !full_step_) {
      for (Index p = 0; p < k; ++p) ws_.lambda(p) = Scalar(0);
      compute_primal();
    }
    mult_bounds_.setZero();
    mult_rows_.setZero();
    for (Index p = 0; p < k; ++p) {
      const Index r = ws_.index(p);
      if (r < n_)
        mult_bounds_(r) = ws_.lambda(p);
      else
        mult_rows_(r - n_) = ws_.lambda(p);
    }
    gram_.h_times(x_, u_);
    objective_ = Scalar(0.5) * x_.dot(u_) + f_.dot(x_);
  }

  // ---- data ---------------------------------------------------------------------------------
  Index n_ = 0, m_ = 0;
  Settings settings_{};
  int cycle_limit_ = 0;
  bool ready_ = false;
  bool keep_working_set_ = false;
  bool singular_ = false;
  bool full_step_ = false;
  bool values_exact_ = false;  ///< Ax_ computed from A (not from the precomputed products)
  Status status_ = Status::InvalidArgument;
  int iterations_ = 0;
  Scalar objective_ = Scalar(0);

  detail::DualGram<Scalar, Nv, Nc> gram_;  ///< G = C H^{-1} C', H^{-1} C', H, A'
  detail::WorkingSet<Scalar, Nv, Nc> ws_;  ///< the working set and its LDL' factor

  VectorNv xu_;         ///< (n) unconstrained minimiser -H^{-1} f
  VectorNc Axu_;        ///< (m) A xu_
  VectorNv u_, w_, x_;  ///< scratch, scratch, primal point
  VectorNv mult_bounds_;
  VectorNc mult_rows_;
  VectorNv lb_, ub_, f_;
  VectorNc lbA_, ubA_, Ax_;
};

}  // namespace tiltctl::qp
