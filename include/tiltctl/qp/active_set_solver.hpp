#pragma once

/// \file
/// `ActiveSetSolver<Scalar, Nv, Nc>`: dense convex QP
///
///   minimize   1/2 x'Hx + f'x   subject to  lb <= x <= ub,  lbA <= A x <= ubA,   H >= 0,
///
/// by the dual active-set method of detail/dual_active_set.hpp, behind three guards: setup()
/// equilibrates H (x = D x~, D H D with a unit diagonal, detail/scaling.hpp) and classifies it
/// by its spectrum; a semidefinite H is solved by proximal-point iterations on H + eps I
/// (detail/proximal.hpp); solve() never returns Ok with a non-finite x, objective or
/// multiplier. docs/qp.md describes the algorithm, its tolerances, cost and statuses.

#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

#include <Eigen/Core>

#include "tiltctl/core/result.hpp"
#include "tiltctl/core/status.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/qp/detail/dual_active_set.hpp"
#include "tiltctl/qp/detail/proximal.hpp"
#include "tiltctl/qp/detail/scaling.hpp"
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
  /// What solve() takes: any contiguous vector (a Dynamic or fixed vector, a .head(), a
  /// segment, a Map) binds without a copy; other expressions are evaluated into a temporary.
  using RefNv = Eigen::Ref<const VectorNv>;
  using RefNc = Eigen::Ref<const VectorNc>;

  /// \designtime Checks the data, equilibrates H (D H D with a unit diagonal, D a power of
  /// two per variable; skipped when the diagonal of H spans at most a factor 2^10 around
  /// moderate values), classifies it by the spectrum of D H D, factors it once and forms the
  /// tables of the dual method. May allocate (Dynamic sizes only). Clears the working set.
  /// setup_message() says what was found; condition_estimate() is cond_2(D H D).
  /// \param[in] H (n×n) symmetric positive (semi)definite Hessian
  /// \param[in] A (m×n) constraint matrix; may have zero rows
  /// \return Ok (definite; or semidefinite to working precision, solved by proximal-point
  ///         iterations); InvalidArgument (sizes, non-finite entries, asymmetric H, bad
  ///         settings); NonConvex (H has a negative eigenvalue, or a zero one to working
  ///         precision while Settings::proximal_epsilon = 0).
  Status setup(const MatrixNvNv& H, const MatrixNcNv& A, const Settings& settings = {}) {
    ready_ = false;
    condition_ = std::numeric_limits<Scalar>::quiet_NaN();
    proximal_ = false;
    const Index n = H.rows();
    const Index m = A.rows();
    if (n < 1 || H.cols() != n || (m > 0 && A.cols() != n))
      return refuse(Status::InvalidArgument, "ActiveSetSolver: H must be n×n (n >= 1) and A m×n");
    if (settings.max_iterations < 0 || !(settings.tolerance > 0) ||
        !(settings.dual_tolerance >= 0) || !(settings.singular_tolerance > 0) ||
        settings.cycle_limit < 0 || settings.refinement_steps < 0 ||
        settings.additions_per_step < 1 || !(settings.proximal_epsilon >= 0) ||
        !(settings.proximal_epsilon < 1) || settings.proximal_iterations < 1)
      return refuse(Status::InvalidArgument,
                    "ActiveSetSolver: invalid settings (see qp/settings.hpp for the ranges)");
    if (!H.allFinite() || (m > 0 && !A.allFinite()))
      return refuse(Status::InvalidArgument, "ActiveSetSolver: H or A has a non-finite entry");
    if (!detail::jacobi_scaling(H, d_, scaled_)) {
      scaled_ = false;
      return refuse(Status::NonConvex,
                    "ActiveSetSolver: H has a negative diagonal entry, so a negative eigenvalue");
    }
    scaled_ = !scaled_;
    unit_ = d_.cwiseInverse();  // exact: powers of two
    MatrixNvNv Ht = scaled_ ? MatrixNvNv(d_.asDiagonal() * H * d_.asDiagonal()) : H;
    const MatrixNcNv At = scaled_ && m > 0 ? MatrixNcNv(A * d_.asDiagonal()) : A;
    const Scalar eps = std::numeric_limits<Scalar>::epsilon();
    if ((Ht - Ht.transpose()).cwiseAbs().maxCoeff() > Scalar(100) * eps * Ht.cwiseAbs().maxCoeff())
      return refuse(Status::InvalidArgument, "ActiveSetSolver: H is not symmetric");
    const detail::Spectrum<Scalar> sp = detail::spectrum(Ht);
    condition_ = sp.condition();
    if (sp.indefinite())
      return refuse(Status::NonConvex,
                    tiltctl::detail::format(
                        "ActiveSetSolver: H is indefinite: D H D (unit diagonal) has the "
                        "eigenvalue %.3g < 0 (largest %.3g)",
                        double(sp.lambda_min), double(sp.lambda_max)));
    settings_ = settings;
    Status st = Status::NonConvex;
    if (sp.definite()) {
      st = core_.setup(Ht, At, settings);
      message_ = tiltctl::detail::format(
          "H is positive definite: condition estimate %.3g after equilibration%s",
          double(condition_), scaled_ ? "" : " (none needed)");
    }
    if (st != Status::Ok) {  // semidefinite to working precision
      const Scalar lmax = std::max(sp.lambda_max, Scalar(1));
      if (!(settings.proximal_epsilon > 0))
        return refuse(Status::NonConvex,
                      tiltctl::detail::format(
                          "ActiveSetSolver: H is positive semidefinite to working precision "
                          "(ill-conditioned: condition estimate %.3g after equilibration, "
                          "smallest eigenvalue %.3g of %.3g); set proximal_epsilon > 0 or "
                          "regularise H",
                          double(sp.lambda_max / std::max(sp.lambda_min, Scalar(0))),
                          double(sp.lambda_min), double(sp.lambda_max)));
      epsilon_ = settings.proximal_epsilon * lmax;
      Ht.diagonal().array() += epsilon_;
      st = core_.setup(Ht, At, settings);
      if (st != Status::Ok)
        return refuse(st, "ActiveSetSolver: the proximal Hessian H + eps I failed to factor");
      proximal_ = true;
      message_ = tiltctl::detail::format(
          "H is positive semidefinite to working precision (condition estimate %.3g after "
          "equilibration): solved by proximal-point iterations on H + %.3g I",
          double(sp.lambda_max / std::max(sp.lambda_min, Scalar(0))), double(epsilon_));
    }
    n_ = n;
    m_ = m;
    core_.in.unit = unit_;
    x_.setZero(n);
    mult_bounds_.setZero(n);
    mult_rows_.setZero(m);
    f_.setZero(n);
    center_.setZero(n);
    step_.setZero(n);
    hd_.setZero(n);
    objective_ = Scalar(0);
    iterations_ = 0;
    status_ = Status::InvalidArgument;
    detail_ = "no solve yet";
    ready_ = true;
    configured_ = true;
    return Status::Ok;
  }

  /// \realtime Replaces H and A by new matrices of the same sizes and factors them, keeping the
  /// settings of the last successful setup(): the run-time counterpart of setup() for problems
  /// whose Hessian and constraint matrix change between solves (a linearisation that moves).
  /// Fixed sizes only; noexcept, allocation-free, O(n^3 + n^2 m). Unlike setup() it neither
  /// computes the spectrum nor writes setup_message() (both allocate or cost an
  /// eigen-decomposition): H must be positive definite (add a Tikhonov term if need be), and a
  /// Cholesky pivot at round-off level is refused. Equilibrates H as setup() does, clears the
  /// working set (the tables of the old H are gone), and condition_estimate() becomes NaN.
  /// \param[in] H (n×n) symmetric positive definite Hessian
  /// \param[in] A (m×n) constraint matrix
  /// \return Ok; InvalidArgument (Dynamic sizes, no successful setup() before, a non-finite
  ///         entry, an asymmetric H); NonConvex (H not numerically positive definite). After a failure
  ///         solve() returns InvalidArgument until the next successful setup() or refactor().
  Status refactor(const MatrixNvNv& H, const MatrixNcNv& A) noexcept {
    // A run-time refusal, not a static_assert: explicit instantiations of a Dynamic solver
    // (the qp tests have one) instantiate every member.
    if (Nv == Eigen::Dynamic || Nc == Eigen::Dynamic) return Status::InvalidArgument;
    ready_ = false;
    proximal_ = false;
    condition_ = std::numeric_limits<Scalar>::quiet_NaN();
    detail_ = "refactor failed";
    if (!configured_) return Status::InvalidArgument;
    if (!H.allFinite() || !A.allFinite()) return Status::InvalidArgument;
    bool identity = false;
    if (!detail::jacobi_scaling(H, d_, identity)) return Status::NonConvex;
    scaled_ = !identity;
    unit_ = d_.cwiseInverse();  // exact: powers of two
    MatrixNvNv Ht = H;
    MatrixNcNv At = A;
    if (scaled_) {
      Ht = d_.asDiagonal() * H * d_.asDiagonal();
      At = A * d_.asDiagonal();
    }
    const Scalar eps = std::numeric_limits<Scalar>::epsilon();
    if ((Ht - Ht.transpose()).cwiseAbs().maxCoeff() > Scalar(100) * eps * Ht.cwiseAbs().maxCoeff())
      return Status::InvalidArgument;
    if (core_.setup(Ht, At, settings_) != Status::Ok) return Status::NonConvex;
    core_.in.unit = unit_;
    x_.setZero();
    mult_bounds_.setZero();
    mult_rows_.setZero();
    objective_ = Scalar(0);
    iterations_ = 0;
    status_ = Status::InvalidArgument;
    detail_ = "no solve yet";
    ready_ = true;
    return Status::Ok;
  }

  /// \realtime Solves the QP for new linear term and bounds; noexcept, allocation-free
  /// (for vectors that bind to the Ref without a temporary), at most Settings::max_iterations
  /// active-set iterations in all. Starts from the previous working set unless
  /// reset_working_set() was called or the previous solve failed.
  /// \param[in] f (n) linear term
  /// \param[in] lb, ub (n) simple bounds, -inf/+inf allowed, lb <= ub (lb = ub fixes x_i)
  /// \param[in] lbA, ubA (m) row bounds, -inf/+inf allowed, lbA <= ubA (equal: equality)
  /// \return Ok (x(), the multipliers and objective() finite, within the tolerances);
  ///         Infeasible (certified by dual unboundedness); MaxIterations or Cycling (x() is
  ///         then the minimiser of the last relaxation solved, a lower bound on the optimum,
  ///         not feasible in general); NotConverged (the result overflowed, or, semidefinite H:
  ///         the objective is unbounded below or the proximal iterations did not converge;
  ///         status_detail() says which); InvalidArgument (no setup, wrong sizes, NaN,
  ///         lb > ub, lb = +inf or ub = -inf).
  Status solve(const RefNv& f, const RefNv& lb, const RefNv& ub, const RefNc& lbA,
               const RefNc& ubA) noexcept {
    iterations_ = 0;
    status_ = load(f, lb, ub, lbA, ubA);
    if (status_ != Status::Ok) {
      core_.reset_working_set();
      detail_ = status_ == Status::NotConverged
                    ? "overflow: f or a bound is out of range in the equilibrated units"
                    : "invalid argument: no setup, wrong sizes, NaN, or lb > ub";
      return status_;
    }
    detail_ = "";
    if (!proximal_) {
      status_ = core_.solve(settings_.max_iterations);
      iterations_ = core_.iterations();
      objective_ = core_.objective();
    } else {
      status_ = detail::proximal_solve(core_, f_, epsilon_, settings_, center_, step_,
                                       hd_, iterations_, objective_, detail_);
    }
    if (status_ == Status::NotConverged && detail_[0] == '\0')
      detail_ = "inaccurate: the result failed verification (an active row off its bound, a "
                "wrong-signed multiplier, or a violated constraint dropped as redundant; badly "
                "scaled data)";
    unscale();
    if (status_ == Status::Ok && !(x_.allFinite() && mult_bounds_.allFinite() &&
                                   mult_rows_.allFinite() && std::isfinite(objective_))) {
      status_ = Status::NotConverged;
      detail_ = "overflow: the solution or its multipliers are not representable";
      core_.reset_working_set();
    }
    if (detail_[0] == '\0') detail_ = to_string(status_);
    return status_;
  }

  /// \realtime The next solve() starts from the empty working set (the unconstrained minimum).
  void reset_working_set() noexcept { core_.reset_working_set(); }

  /// (n) primal solution of the last solve.
  const VectorNv& x() const noexcept { return x_; }
  /// (n) multipliers of the simple bounds: > 0 at ub, < 0 at lb, 0 when inactive.
  const VectorNv& multipliers_bounds() const noexcept { return mult_bounds_; }
  /// (m) multipliers of the rows: > 0 at ubA, < 0 at lbA, 0 when inactive.
  const VectorNc& multipliers_constraints() const noexcept { return mult_rows_; }
  /// 1/2 x'Hx + f'x at x().
  Scalar objective() const noexcept { return objective_; }
  /// Active-set iterations of the last solve, over all proximal iterations
  /// (<= Settings::max_iterations).
  int iterations() const noexcept { return iterations_; }
  /// Status of the last solve.
  Status status() const noexcept { return status_; }
  /// \realtime Why the last solve ended as it did, one static sentence (e.g. "overflow: ...",
  /// "unbounded: ..."); the status name when there is nothing more to say. Never null.
  const char* status_detail() const noexcept { return detail_; }
  /// What setup() found (e.g. "H is positive definite: condition estimate 12.3 after
  /// equilibration"), or why it refused.
  const std::string& setup_message() const noexcept { return message_; }
  /// cond_2 of the equilibrated Hessian D H D after the last setup(): lambda_max /
  /// lambda_min, +inf when it is semidefinite to working precision, NaN before a setup that
  /// got that far.
  Scalar condition_estimate() const noexcept { return condition_; }
  /// True when setup() found H semidefinite and solve() runs proximal-point iterations.
  bool proximal() const noexcept { return proximal_; }
  /// (n) the diagonal equilibration D (x = D x~); all ones when it is skipped.
  const VectorNv& scaling() const noexcept { return d_; }
  /// Size of the working set at the end of the last solve.
  Index working_set_size() const noexcept { return core_.working_set_size(); }
  /// Constraint index of working-set entry p: i < n is bound i, n + j is row j.
  Index working_set_index(Index p) const noexcept { return core_.working_set_index(p); }
  /// Number of variables n and rows m given to setup().
  Index num_variables() const noexcept { return n_; }
  Index num_constraints() const noexcept { return m_; }
  /// The settings given to setup().
  const Settings& settings() const noexcept { return settings_; }

 private:
  Status refuse(Status s, std::string message) {
    message_ = std::move(message);
    return s;
  }

  static bool bounds_ok(Scalar lo, Scalar hi) noexcept {
    constexpr Scalar inf = std::numeric_limits<Scalar>::infinity();
    return !std::isnan(lo) && !std::isnan(hi) && lo <= hi && lo < inf && hi > -inf;
  }

  /// Checks the data and stores it in the solver's units: f~ = D f, lb~ = D^{-1} lb (exact).
  Status load(const RefNv& f, const RefNv& lb, const RefNv& ub, const RefNc& lbA,
              const RefNc& ubA) noexcept {
    if (!ready_) return Status::InvalidArgument;
    if (f.size() != n_ || lb.size() != n_ || ub.size() != n_ || lbA.size() != m_ ||
        ubA.size() != m_)
      return Status::InvalidArgument;
    auto& in = core_.in;
    for (Index i = 0; i < n_; ++i) {
      if (!std::isfinite(f(i)) || !bounds_ok(lb(i), ub(i))) return Status::InvalidArgument;
    }
    for (Index j = 0; j < m_; ++j) {
      if (!bounds_ok(lbA(j), ubA(j))) return Status::InvalidArgument;
    }
    if (scaled_) {
      in.f = d_.cwiseProduct(f);
      in.lb = unit_.cwiseProduct(lb);
      in.ub = unit_.cwiseProduct(ub);
      // Exact unless a value leaves the range: then the problem has no representable
      // equilibrated form (nor, with |H x| ~ |f| / d, a representable KKT point).
      bool range = in.f.allFinite();
      for (Index i = 0; i < n_ && range; ++i)
        range = std::isfinite(in.lb(i)) == std::isfinite(lb(i)) &&
                std::isfinite(in.ub(i)) == std::isfinite(ub(i));
      if (!range) return Status::NotConverged;
    } else {
      in.f = f;
      in.lb = lb;
      in.ub = ub;
    }
    in.lbA = lbA;
    in.ubA = ubA;
    if (proximal_) f_ = in.f;
    return Status::Ok;
  }

  /// x = D x~, bound multipliers z = D^{-1} z~ (H x + f + z + A'y = 0 is D^{-1} times the
  /// scaled condition), row multipliers unchanged.
  void unscale() noexcept {
    mult_bounds_.setZero();
    mult_rows_.setZero();
    for (Index p = 0; p < core_.working_set_size(); ++p) {
      const Index r = core_.working_set_index(p);
      const Scalar lam = core_.working_set_multiplier(p);
      if (r < n_)
        mult_bounds_(r) = scaled_ ? lam * unit_(r) : lam;
      else
        mult_rows_(r - n_) = lam;
    }
    if (scaled_)
      x_ = d_.cwiseProduct(core_.x());
    else
      x_ = core_.x();
  }

  // ---- data ---------------------------------------------------------------------------------
  Index n_ = 0, m_ = 0;
  Settings settings_{};
  bool ready_ = false;
  bool configured_ = false;  ///< a setup() succeeded: settings_ are valid for refactor()
  bool scaled_ = false;    ///< D != I
  bool proximal_ = false;  ///< H semidefinite: proximal-point iterations
  Scalar epsilon_ = Scalar(0);
  Scalar condition_ = std::numeric_limits<Scalar>::quiet_NaN();
  Status status_ = Status::InvalidArgument;
  const char* detail_ = "no setup";
  std::string message_ = "no setup";
  int iterations_ = 0;
  Scalar objective_ = Scalar(0);

  detail::DualActiveSet<Scalar, Nv, Nc> core_;  ///< the iteration, in the scaled units
  VectorNv d_, unit_;                           ///< (n) D and D^{-1}
  VectorNv x_;                                  ///< (n) primal point, caller's units
  VectorNv mult_bounds_;                        ///< (n)
  VectorNc mult_rows_;                          ///< (m)
  VectorNv f_, center_, step_, hd_;             ///< (n) proximal: f~, centre, step, H d
};

}  // namespace tiltctl::qp
