#pragma once

/// \file
/// `Mpc<Scalar, Nxs, Nus, Nys, Nv, Nc>`: the run-time condensed MPC. setup() (design time)
/// takes a `CondensedMpc` (or an `MpcProblem`, condensed on the spot) and factors the QP once;
/// step() (run time: noexcept, allocation-free, bounded by the QP's iteration cap) forms the
/// QP's linear term and bounds from x(k), u(k-1) and the reference, warm-starts the solve and
/// applies the first move (thesis eq 8.33), or a reported fallback when the QP fails.

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

#include "tiltctl/core/result.hpp"
#include "tiltctl/core/status.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/mpc/condense.hpp"
#include "tiltctl/mpc/output.hpp"
#include "tiltctl/qp/active_set_solver.hpp"

namespace tiltctl::mpc {

/// The sizes of a set-up controller (returned by Mpc::setup).
struct MpcSizes {
  Eigen::Index n = 0, m = 0, p = 0;  ///< states, inputs, outputs
  Eigen::Index nv = 0, nc = 0;       ///< QP variables and rows
  int Nx = 0, Nu = 0;                ///< horizons
};

/// Condensed delta-u MPC with a warm-started dual active-set QP.
///
/// \tparam Scalar float or double (a float controller is best set up from a problem designed
///         in double: `setup(condense(problem_double).value().cast<float>())`)
/// \tparam Nxs states n, \tparam Nus inputs m, \tparam Nys outputs p,
/// \tparam Nv QP variables Nu·m + q, \tparam Nc QP rows (see CondensedMpc::nc);
///         each fixed or Eigen::Dynamic. The thesis problem (n = 8, m = 2, p = 2, Nx = 18,
///         Nu = 6) is `Mpc<double, 8, 2, 2, 12, 12>`. With Eigen::Dynamic every buffer is sized
///         once by setup(); step() never allocates either way.
template <class Scalar = double, int Nxs = Eigen::Dynamic, int Nus = Eigen::Dynamic,
          int Nys = Eigen::Dynamic, int Nv = Eigen::Dynamic, int Nc = Eigen::Dynamic>
class Mpc {
  static_assert(std::is_floating_point<Scalar>::value, "Scalar must be float or double");

 public:
  static constexpr int Nxi = tiltctl::detail::add_sizes(Nxs, Nus);  ///< n + m
  using Solver = qp::ActiveSetSolver<Scalar, Nv, Nc>;
  using Settings = typename Solver::Settings;
  using Output = MpcOutput<Scalar, Nus>;

  /// \designtime Copies the condensed problem into the controller's buffers and factors the QP
  /// Hessian. Clears the warm start.
  /// \return the sizes; InvalidArgument when a fixed template size differs from the problem's
  ///         or the settings are invalid; the QP's NonConvex when H is not positive definite.
  Result<MpcSizes> setup(const CondensedMpc<Scalar>& c, const Settings& settings = {}) {
    ready_ = false;
    auto mismatch = [](const char* what, int fixed, Eigen::Index actual) {
      return fixed != Eigen::Dynamic && Eigen::Index(fixed) != actual
                 ? tiltctl::detail::format(
                       "Mpc: template size %s = %d but the condensed problem "
                       "has %ld; use %ld or Eigen::Dynamic",
                       what, fixed, static_cast<long>(actual), static_cast<long>(actual))
                 : std::string();
    };
    std::string e = mismatch("Nxs (states)", Nxs, c.n);
    if (e.empty()) e = mismatch("Nus (inputs)", Nus, c.m);
    if (e.empty()) e = mismatch("Nys (outputs)", Nys, c.p);
    if (e.empty()) e = mismatch("Nv (QP variables, Nu*m + slacks)", Nv, c.nv);
    if (e.empty()) e = mismatch("Nc (QP rows)", Nc, c.nc);
    if (e.empty() && (c.n < 1 || c.m < 1 || c.p < 1 || c.nv < 1 || c.Nx < 1 || c.Nu < 1))
      e = "Mpc: the condensed problem is empty; build it with condense()";
    // A CondensedMpc edited by hand must still be consistent (fixed-size copies below).
    const Eigen::Index nxi = c.n + c.m, NY = Eigen::Index(c.Nx) * c.p;
    auto shape = [&](const char* name, Eigen::Index r, Eigen::Index k, Eigen::Index rr,
                     Eigen::Index kk) {
      if (e.empty() && (r != rr || k != kk))
        e = tiltctl::detail::format("Mpc: CondensedMpc::%s is %ldx%ld but must be %ldx%ld", name,
                                    static_cast<long>(r), static_cast<long>(k),
                                    static_cast<long>(rr), static_cast<long>(kk));
    };
    shape("H", c.H.rows(), c.H.cols(), c.nv, c.nv);
    shape("F_xi", c.F_xi.rows(), c.F_xi.cols(), c.nv, nxi);
    shape("F_r", c.F_r.rows(), c.F_r.cols(), c.nv, NY);
    shape("F_r1", c.F_r1.rows(), c.F_r1.cols(), c.nv, c.p);
    shape("f0", c.f0.rows(), c.f0.cols(), c.nv, 1);
    shape("lb", c.lb.rows(), c.lb.cols(), c.nv, 1);
    shape("ub", c.ub.rows(), c.ub.cols(), c.nv, 1);
    shape("A_qp", c.A_qp.rows(), c.A_qp.cols(), c.nc, c.nv);
    shape("E", c.E.rows(), c.E.cols(), c.nc, nxi);
    shape("lbA0", c.lbA0.rows(), c.lbA0.cols(), c.nc, 1);
    shape("ubA0", c.ubA0.rows(), c.ubA0.cols(), c.nc, 1);
    shape("u_min", c.u_min.rows(), c.u_min.cols(), c.m, 1);
    shape("u_max", c.u_max.rows(), c.u_max.cols(), c.m, 1);
    shape("K_inner", c.K_inner.rows(), c.K_inner.cols(), c.m, c.n);
    shape("dut_min", c.dut_min.rows(), c.dut_min.cols(), c.m, 1);
    shape("dut_max", c.dut_max.rows(), c.dut_max.cols(), c.m, 1);
    shape("Phi", c.Phi.rows(), c.Phi.cols(), NY, nxi);
    shape("G", c.G.rows(), c.G.cols(), NY, Eigen::Index(c.Nu) * c.m);
    if (e.empty() && c.nv < Eigen::Index(c.Nu) * c.m + c.q)
      e = "Mpc: CondensedMpc::nv is smaller than Nu*m + q";
    if (e.empty() && (c.nc_u < 0 || c.nc_dut < 0 || c.nc_u + c.nc_dut > c.nc ||
                      (c.nc_dut > 0 && (c.nc_dut < c.m || !c.inner_loop))))
      e = "Mpc: CondensedMpc::nc_u + nc_dut exceed nc, or applied-increment rows without an "
          "inner loop";
    if (!e.empty()) return Result<MpcSizes>::failure(Status::InvalidArgument, e);
    const Status st = solver_.setup(c.H, c.A_qp, settings);
    if (st != Status::Ok)
      return Result<MpcSizes>::failure(
          st, tiltctl::detail::format(
                  "Mpc: the QP solver refused the condensed problem (%s): %s%s", to_string(st),
                  solver_.setup_message().c_str(),
                  st == Status::NonConvex ? "; raise R" : ""));
    n_ = c.n, m_ = c.m, p_ = c.p, nv_ = c.nv, nc_ = c.nc, nu_ = Eigen::Index(c.Nu) * c.m;
    Nx_ = c.Nx, Nu_ = c.Nu, q_ = c.q;
    inner_loop_ = c.inner_loop;
    nc_u_ = c.nc_u, dut_ = c.nc_dut > 0;
    dut_min_ = c.dut_min, dut_max_ = c.dut_max;
    x_prev_.setZero(n_);
    ut_prev_.setZero(m_);
    kx_.setZero(m_);
    has_x_prev_ = ut_known_ = false;
    F_xi_ = c.F_xi, F_r1_ = c.F_r1, F_r_ = c.F_r, f0_ = c.f0, lb_ = c.lb, ub_ = c.ub;
    E_ = c.E, lbA0_ = c.lbA0, ubA0_ = c.ubA0, K_ = c.K_inner, u_min_ = c.u_min, u_max_ = c.u_max;
    Phi_ = c.Phi, G_ = c.G;
    xi_.setZero(n_ + m_);
    f_.setZero(nv_);
    lbA_.setZero(nc_);
    ubA_.setZero(nc_);
    r_.setZero(Eigen::Index(Nx_) * p_);
    lo_.setZero(m_);
    hi_.setZero(m_);
    out_.status = out_.qp_status = Status::InvalidArgument;
    out_.iterations = 0;
    out_.fallback = true;
    out_.objective = out_.max_slack = Scalar(0);
    out_.u.setZero(m_);
    out_.du.setZero(m_);
    ready_ = true;
    MpcSizes s;
    s.n = n_, s.m = m_, s.p = p_, s.nv = nv_, s.nc = nc_, s.Nx = Nx_, s.Nu = Nu_;
    return s;
  }

  /// \designtime Condenses `problem` (see condense()) and sets up from it.
  Result<MpcSizes> setup(const MpcProblem<Scalar>& problem, const Settings& settings = {}) {
    ready_ = false;
    auto c = condense(problem);
    if (!c.ok()) return tiltctl::detail::forward_failure<MpcSizes>(c);
    return setup(c.value(), settings);
  }

  /// \realtime One MPC step: noexcept, allocation-free, at most Settings::max_iterations QP
  /// iterations (O(nv (n + m + Nx p) + nc (n + m)) flops to form the QP, plus the solve).
  ///
  /// \param[in] x (n) current (estimated) state x(k)
  /// \param[in] u_prev (m) MPC input applied at k-1, u(k-1) (without the inner loop's -K x)
  /// \param[in] r (p) reference held over the horizon, or (Nx·p) preview
  ///            [r(k+1); ...; r(k+Nx)]
  /// \return output().status: Ok, or why the fallback u = clip(u_prev) was applied: the QP's
  ///         Infeasible / MaxIterations / Cycling, or InvalidArgument (not set up, a size that
  ///         does not match, a NaN or inf in x, u_prev or r).
  /// \note With applied-increment bounds (MpcProblem::dut_min/dut_max) the first row block
  ///       needs the previous applied input u_t(k-1) = u(k-1) - K_inner x(k-1). This overload
  ///       takes x(k-1) from the previous call (the x it was given, which the inner loop used at
  ///       k-1); on the first step after setup() or forget_previous_state(), or after a call
  ///       whose x was not finite or mis-sized, that block is left unbounded (the blocks of
  ///       j >= 1 still hold). Pass u_t(k-1) explicitly with the four-argument overload when
  ///       the inner loop ran on another state estimate or the actuator saturated.
  template <class DX, class DU, class DR>
  Status step(const Eigen::MatrixBase<DX>& x, const Eigen::MatrixBase<DU>& u_prev,
              const Eigen::MatrixBase<DR>& r) noexcept {
    return step_impl(x, u_prev, r, UtSource::Stored);
  }

  /// \realtime As step(x, u_prev, r), with the previous applied input given.
  /// \param[in] ut_prev (m) u_t(k-1), the input the actuator received at k-1 (bounds the first
  ///            block of the applied-increment rows; ignored without dut_min/dut_max)
  /// \return as the three-argument step(); InvalidArgument also when ut_prev has the wrong
  ///         size, or (with applied-increment bounds) is not finite.
  template <class DX, class DU, class DR, class DT>
  Status step(const Eigen::MatrixBase<DX>& x, const Eigen::MatrixBase<DU>& u_prev,
              const Eigen::MatrixBase<DR>& r, const Eigen::MatrixBase<DT>& ut_prev) noexcept {
    if (!ready_ || ut_prev.size() != m_) return step_impl(x, u_prev, r, UtSource::BadSize);
    for (Eigen::Index i = 0; i < m_; ++i) ut_prev_(i) = at(ut_prev, i);
    return step_impl(x, u_prev, r, UtSource::Given);
  }

  /// \realtime Forgets the stored x(k-1), so the next three-argument step() leaves the first
  /// applied-increment block unbounded (e.g. after a pause of the control loop).
  void forget_previous_state() noexcept { has_x_prev_ = false; }

  /// \realtime The result of the last step().
  const Output& output() const noexcept { return out_; }

  /// \realtime Predicted outputs of the last successful step, Ŷ = Phi xi + G dU* (eq A.20).
  /// \param[out] Y (Nx·p) [y(k+1); ...; y(k+Nx)]
  /// \return Ok; InvalidArgument when Y has the wrong size or the last step fell back.
  Status predicted_outputs(Eigen::Ref<VectorX<Scalar>> Y) const noexcept {
    if (!ready_ || out_.fallback || Y.size() != Eigen::Index(Nx_) * p_)
      return Status::InvalidArgument;
    Y.noalias() = Phi_ * xi_;
    Y.noalias() += G_ * solver_.x().head(nu_);
    return Status::Ok;
  }

  /// \realtime The next step() solves from an empty working set (a cold start).
  void reset_working_set() noexcept { solver_.reset_working_set(); }
  /// The QP solver (its solution, multipliers and working set).
  const Solver& solver() const noexcept { return solver_; }
  /// Applied-input box of the fallback and of the u rows: (m) u_min, u_max.
  const Vector<Scalar, Nus>& u_min() const noexcept { return u_min_; }
  const Vector<Scalar, Nus>& u_max() const noexcept { return u_max_; }
  /// True once setup() succeeded.
  bool ready() const noexcept { return ready_; }

 private:
  enum class UtSource { Stored, Given, BadSize };

  template <class DX, class DU, class DR>
  Status step_impl(const Eigen::MatrixBase<DX>& x, const Eigen::MatrixBase<DU>& u_prev,
                   const Eigen::MatrixBase<DR>& r, UtSource ut_source) noexcept {
    out_.iterations = 0;
    out_.objective = Scalar(0);
    out_.max_slack = Scalar(0);
    out_.qp_status = Status::InvalidArgument;
    ut_known_ = false;
    if (!ready_) {
      out_.fallback = true;
      return out_.status = Status::InvalidArgument;
    }
    const bool constant_r = r.size() == p_;
    if (x.size() != n_ || u_prev.size() != m_ || (!constant_r && r.size() != r_.size()) ||
        ut_source == UtSource::BadSize) {
      // Sizes unknown to the caller's vectors: hold the last output, clipped.
      has_x_prev_ = false;
      fallback_from(out_.u, false);
      return out_.status = Status::InvalidArgument;
    }
    bool finite = true;
    for (Eigen::Index i = 0; i < n_; ++i) {
      xi_(i) = at(x, i);
      finite = finite && std::isfinite(xi_(i));
    }
    for (Eigen::Index i = 0; i < m_; ++i) {
      xi_(n_ + i) = at(u_prev, i);
      finite = finite && std::isfinite(xi_(n_ + i));
    }
    for (Eigen::Index i = 0; i < r.size(); ++i) {
      r_(i) = at(r, i);
      finite = finite && std::isfinite(r_(i));
    }
    const bool x_finite = xi_.head(n_).allFinite();
    if (dut_) {
      // u_t(k-1): given, or u(k-1) - K x(k-1) from the x of the previous call.
      if (ut_source == UtSource::Given) {
        finite = finite && ut_prev_.allFinite();
      } else if (has_x_prev_) {
        ut_prev_ = xi_.tail(m_);
        ut_prev_.noalias() -= K_ * x_prev_;
      }
      ut_known_ = (ut_source == UtSource::Given || has_x_prev_) && ut_prev_.allFinite();
      has_x_prev_ = x_finite;
      if (x_finite) x_prev_ = xi_.head(n_);
    }
    if (!finite) {
      fallback_from(xi_.tail(m_), x_finite);
      return out_.status = Status::InvalidArgument;
    }
    // f = f0 + F_xi xi + F_r r̄  (eq 8.31: f_qp = 2 G'Q̄(Phi xi - r̄), corrected)
    f_ = f0_;
    f_.noalias() += F_xi_ * xi_;
    if (constant_r)
      f_.noalias() += F_r1_ * r_.head(p_);
    else
      f_.noalias() += F_r_ * r_;
    // Row bounds shifted by the free response (eqs A.16, A.28: bounds - f_u - H_u u(k-1)).
    lbA_ = lbA0_;
    lbA_.noalias() -= E_ * xi_;
    ubA_ = ubA0_;
    ubA_.noalias() -= E_ * xi_;
    if (dut_) {
      // First applied-increment block: u_t(k) - u_t(k-1), so + u_t(k-1) on both bounds (the
      // f_I = P_I u_t(k-1) of eqs A.23–A.27); unbounded while u_t(k-1) is unknown.
      constexpr Scalar inf = std::numeric_limits<Scalar>::infinity();
      if (ut_known_) {
        lbA_.segment(nc_u_, m_) += ut_prev_;
        ubA_.segment(nc_u_, m_) += ut_prev_;
      } else {
        lbA_.segment(nc_u_, m_).setConstant(-inf);
        ubA_.segment(nc_u_, m_).setConstant(inf);
      }
    }
    const Status st = solver_.solve(f_, lb_, ub_, lbA_, ubA_);
    out_.qp_status = st;
    out_.iterations = solver_.iterations();
    // Any non-Ok status (NotConverged included: overflow, an inaccurate or unbounded
    // result) applies the fallback; an Ok result is finite (the solver guarantees it, and
    // the command is checked once more, so that no non-finite command is ever applied).
    if (st != Status::Ok || !solver_.x().head(m_).allFinite()) {
      fallback_from(xi_.tail(m_), true);
      return out_.status = st != Status::Ok ? st : Status::NotConverged;
    }
    // First move only (receding horizon, eq 8.33).
    out_.du = solver_.x().head(m_);
    out_.u = xi_.tail(m_) + out_.du;
    out_.objective = solver_.objective();
    if (q_ > 0) out_.max_slack = std::max(Scalar(0), solver_.x().tail(q_).maxCoeff());
    out_.fallback = false;
    return out_.status = Status::Ok;
  }

  /// Entry i of a row or column vector expression (any expression, linear access or not).
  template <class D>
  static Scalar at(const Eigen::MatrixBase<D>& v, Eigen::Index i) noexcept {
    return static_cast<Scalar>(v.cols() == 1 ? v.coeff(i, 0) : v.coeff(0, i));
  }

  /// u = previous input clipped into the admissible box [u_min, u_max] of the applied input,
  /// shifted by +K x when an inner loop adds -K x (so that u_t = u - K x is inside the box).
  /// With applied-increment bounds and u_t(k-1) known, u is first clipped into
  /// [u_t(k-1) + dut_min, u_t(k-1) + dut_max] + K x (so that u_t(k) - u_t(k-1) is inside the
  /// increment box) and then into the actuator box, which takes priority where the two do not
  /// intersect. Non-finite entries of the previous input are replaced by 0 before clipping
  /// (without increment bounds: the box point nearest to 0).
  template <class D>
  void fallback_from(const Eigen::MatrixBase<D>& u_prev, bool x_finite) noexcept {
    lo_ = u_min_;
    hi_ = u_max_;
    const bool shifted = inner_loop_ && x_finite;
    if (shifted) {
      kx_.noalias() = K_ * xi_.head(n_);
      lo_ += kx_;
      hi_ += kx_;
    }
    const bool increments = dut_ && ut_known_ && shifted;
    for (Eigen::Index i = 0; i < m_; ++i) {
      const Scalar v0 = at(u_prev, i);
      const bool ok = std::isfinite(v0);
      Scalar u = ok ? v0 : Scalar(0);
      if (increments) {
        const Scalar base = ut_prev_(i) + kx_(i);
        u = std::min(std::max(u, base + dut_min_(i)), base + dut_max_(i));
      }
      u = std::min(std::max(u, lo_(i)), hi_(i));
      out_.du(i) = ok ? u - v0 : Scalar(0);
      out_.u(i) = u;
    }
    out_.fallback = true;
  }

  Solver solver_;
  Matrix<Scalar, Nv, Nxi> F_xi_;
  Matrix<Scalar, Nv, Nys> F_r1_;
  Matrix<Scalar, Nv, Eigen::Dynamic> F_r_;
  Vector<Scalar, Nv> f0_, lb_, ub_, f_;
  Matrix<Scalar, Nc, Nxi> E_;
  Vector<Scalar, Nc> lbA0_, ubA0_, lbA_, ubA_;
  Matrix<Scalar, Nus, Nxs> K_;
  Vector<Scalar, Nus> u_min_, u_max_, lo_, hi_;
  Vector<Scalar, Nus> dut_min_, dut_max_, ut_prev_, kx_;  // applied increments, u_t(k-1), K x
  Vector<Scalar, Nxi> xi_;
  Vector<Scalar, Nxs> x_prev_;  // x(k-1) of the previous step (applied-increment rows)
  VectorX<Scalar> r_;        // (Nx·p) the reference of the last step
  MatrixX<Scalar> Phi_, G_;  // predictions only (predicted_outputs)
  Output out_;
  Eigen::Index n_ = 0, m_ = 0, p_ = 0, nv_ = 0, nc_ = 0, nu_ = 0, q_ = 0, nc_u_ = 0;
  int Nx_ = 0, Nu_ = 0;
  bool inner_loop_ = false;
  bool dut_ = false;         // applied-increment rows present
  bool has_x_prev_ = false;  // x_prev_ holds the x of the previous step
  bool ut_known_ = false;    // ut_prev_ holds u_t(k-1) for this step
  bool ready_ = false;
};

}  // namespace tiltctl::mpc
