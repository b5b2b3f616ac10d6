#pragma once

/// \file
/// `MpcProblem<Scalar>`: the design-time description of a condensed, delta-u linear MPC
/// (thesis §8.4, eqs 8.27–8.34, appendices A and B). `condense()` (mpc/condense.hpp) turns it
/// into the prediction, cost and constraint matrices; `Mpc` (mpc/controller.hpp) runs it.
/// docs/mpc.md gives the formulation with the thesis's equation numbers and corrections.

#include <cmath>
#include <limits>
#include <string>

#include "tiltctl/core/detail/checks.hpp"
#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"

namespace tiltctl::mpc {

/// What the MPC predicts with, what it minimises and what it must respect.
///
/// Model (thesis eqs A.1, A.2):  x(k+1) = A x(k) + B u(k),  y(k) = C x(k),  n states, m
/// inputs, p outputs. When an inner state-feedback loop adds -K_inner x to the MPC's input
/// (appendix B, eq A.4: applied input u_t = u - K_inner x), A must already contain that loop,
/// A = A_plant - B K_inner, as the thesis's eqs 8.10 and 8.14 do; K_inner is then given only so
/// that the input bounds act on u_t (the rows depend on the predicted states).
///
/// Cost (eq 8.28, with an optional terminal term and soft-constraint slacks):
///   J = sum_{i=1}^{Nx} (y(k+i) - r(k+i))' Q (y(k+i) - r(k+i))
///     + sum_{i=0}^{Nu-1} du(k+i)' R du(k+i)
///     + soft_weight |s|^2 + soft_linear_weight sum(s),
/// where, when Q_terminal is given, the output term at i = Nx is replaced by
/// xi(k+Nx)' Q_terminal xi(k+Nx) (the usual terminal cost V_f of the last predicted state),
/// with du(k+i) = u(k+i) - u(k+i-1), du = 0 beyond the control horizon, and the augmented
/// state xi = [x; u(k-1)] (eq A.15).
///
/// Constraints, over the horizon: du_min <= du(k+i) <= du_max (i < Nu; simple bounds on the
/// decision variable); u_min <= u_t(k+j) <= u_max (j < Nu without an inner loop, j < Nx with
/// one, since u_t then keeps moving after the last increment); and, when y_min/y_max are
/// given, y_min - s <= C_soft x(k+i) <= y_max + s, s >= 0 (i = 1..Nx; one slack per softened
/// output, shared along the horizon). With an inner loop, optionally also
/// dut_min <= u_t(k+j) - u_t(k+j-1) <= dut_max on the increments of the applied input
/// (appendix B, eqs A.17–A.27 corrected), j = 0..Nx-1: after the control horizon u is held
/// but u_t = u - K_inner x keeps changing with the predicted state.
///
/// Empty vectors/matrices mean "not used". Entries of bounds may be +-infinity.
/// \tparam Scalar float or double (a float problem is condensed in double, see condense()).
template <class Scalar = double>
struct MpcProblem {
  MatrixX<Scalar> A;  ///< (n×n) discrete prediction model (inner loop, if any, closed)
  MatrixX<Scalar> B;  ///< (n×m) input matrix of the MPC input u
  MatrixX<Scalar> C;  ///< (p×n) tracked outputs y = C x
  int Nx = 0;         ///< prediction horizon (steps), >= 1
  int Nu = 0;         ///< control horizon (steps), 1 <= Nu <= Nx
  MatrixX<Scalar> Q;  ///< (p×p) output weight, symmetric positive semidefinite (Q_mpc)
  MatrixX<Scalar> R;  ///< (m×m) increment weight, symmetric positive definite (R_mpc)
  /// Optional terminal weight on xi(k+Nx) = [x(k+Nx); u(k+Nx-1)]: empty, (n×n) (acts on
  /// x(k+Nx) only) or ((n+m)×(n+m)); symmetric positive semidefinite. It replaces the output
  /// term at i = Nx and penalises the terminal augmented state itself (not its distance to a
  /// reference): e.g. the DARE solution P of the delta-u augmented model for a regulator, with
  /// which Nu = Nx gives the infinite-horizon LQR on du.
  MatrixX<Scalar> Q_terminal;
  VectorX<Scalar> u_min, u_max;    ///< (m) bounds on the applied input u_t (both or neither)
  VectorX<Scalar> du_min, du_max;  ///< (m) bounds on du, du_min <= 0 <= du_max (both or neither)
  MatrixX<Scalar> K_inner;         ///< (m×n) inner-loop gain, u_t = u - K_inner x (appendix B)
  /// (m) bounds on the applied-input increments u_t(k+j) - u_t(k+j-1), j = 0..Nx-1 (appendix B,
  /// eqs A.17–A.27); both or neither, dut_min <= dut_max, +-inf allowed. Only with K_inner
  /// (without an inner loop u_t = u and these are du_min/du_max). The row of j = 0 needs the
  /// previous applied input u_t(k-1): see Mpc::step.
  VectorX<Scalar> dut_min, dut_max;
  /// (q×n) softened outputs (empty: q = p and C_soft = C). Only used with y_min/y_max.
  MatrixX<Scalar> C_soft;
  VectorX<Scalar> y_min, y_max;    ///< (q) soft output bounds (both or neither); +-inf allowed
  Scalar soft_weight = Scalar(1);  ///< quadratic slack weight, > 0
  Scalar soft_linear_weight = Scalar(1e3);  ///< linear slack weight, >= 0 (exact penalty when
                                            ///< above the largest constraint multiplier)
};

namespace detail {

/// Every check of an MpcProblem: "" when it is usable, else what to fix (names the field).
template <class Scalar>
std::string check_mpc_problem(const MpcProblem<Scalar>& pr) {
  using namespace tiltctl::detail;  // NOLINT(google-build-using-namespace): format, check_*
  const Eigen::Index n = pr.A.rows(), m = pr.B.cols(), p = pr.C.rows();
  if (n < 1 || pr.A.cols() != n)
    return format("A is %ldx%ld but must be square with at least one state", static_cast<long>(n),
                  static_cast<long>(pr.A.cols()));
  std::string e;
  if (m < 1) return "B has no columns; the MPC needs at least one input";
  if (p < 1) return "C has no rows; the MPC needs at least one tracked output";
  if (!(e = check_size("B", pr.B, n, m, "one row per state of A")).empty()) return e;
  if (!(e = check_size("C", pr.C, p, n, "one column per state of A")).empty()) return e;
  if (!(e = check_finite("A", pr.A)).empty() || !(e = check_finite("B", pr.B)).empty() ||
      !(e = check_finite("C", pr.C)).empty())
    return e;
  if (pr.Nx < 1) return format("Nx = %d, but the prediction horizon must be >= 1", pr.Nx);
  if (pr.Nu < 1) return format("Nu = %d, but the control horizon must be >= 1", pr.Nu);
  if (pr.Nu > pr.Nx)
    return format(
        "Nu = %d exceeds Nx = %d: the control horizon cannot be longer than the "
        "prediction horizon",
        pr.Nu, pr.Nx);
  if (!(e = check_weight("Q", pr.Q, p, false)).empty()) return e;
  if (!(e = check_weight("R", pr.R, m, true)).empty())
    return e + " (R must be positive definite so that the QP Hessian is)";
  if (pr.Q_terminal.size() > 0) {
    const Eigen::Index t = pr.Q_terminal.rows() == n ? n : n + m;
    if (!(e = check_weight("Q_terminal", pr.Q_terminal, t, false)).empty())
      return e + format(" (Q_terminal is %ldx%ld, n = %ld, n + m = %ld)",
                        static_cast<long>(pr.Q_terminal.rows()),
                        static_cast<long>(pr.Q_terminal.cols()), static_cast<long>(n),
                        static_cast<long>(n + m));
  }
  // A pair of bound vectors: both empty or both of size k, no NaN, lo <= hi, nonempty box.
  auto check_pair = [](const char* lo_name, const char* hi_name, const VectorX<Scalar>& lo,
                       const VectorX<Scalar>& hi, Eigen::Index k) -> std::string {
    if (lo.size() == 0 && hi.size() == 0) return {};
    if (lo.size() != k || hi.size() != k)
      return format(
          "%s and %s have %ld and %ld entries but must both have %ld (or both be "
          "empty)",
          lo_name, hi_name, static_cast<long>(lo.size()), static_cast<long>(hi.size()),
          static_cast<long>(k));
    for (Eigen::Index i = 0; i < k; ++i) {
      const double l = static_cast<double>(lo(i)), h = static_cast<double>(hi(i));
      if (std::isnan(l) || std::isnan(h))
        return format("%s(%ld) or %s(%ld) is NaN", lo_name, static_cast<long>(i), hi_name,
                      static_cast<long>(i));
      if (!(l <= h) || l == std::numeric_limits<double>::infinity() ||
          h == -std::numeric_limits<double>::infinity())
        return format("empty feasible box: %s(%ld) = %g is not below %s(%ld) = %g", lo_name,
                      static_cast<long>(i), l, hi_name, static_cast<long>(i), h);
    }
    return {};
  };
  if (!(e = check_pair("u_min", "u_max", pr.u_min, pr.u_max, m)).empty()) return e;
  if (!(e = check_pair("du_min", "du_max", pr.du_min, pr.du_max, m)).empty()) return e;
  for (Eigen::Index i = 0; i < pr.du_min.size(); ++i) {
    if (pr.du_min(i) > Scalar(0) || pr.du_max(i) < Scalar(0))
      return format(
          "du_min(%ld) = %g, du_max(%ld) = %g: du = 0 must be admissible so that "
          "the input can be held",
          static_cast<long>(i), static_cast<double>(pr.du_min(i)), static_cast<long>(i),
          static_cast<double>(pr.du_max(i)));
  }
  if (pr.K_inner.size() > 0) {
    if (!(e = check_size("K_inner", pr.K_inner, m, n, "u_t = u - K_inner x")).empty()) return e;
    if (!(e = check_finite("K_inner", pr.K_inner)).empty()) return e;
  }
  if (pr.dut_min.size() > 0 || pr.dut_max.size() > 0) {
    if (pr.K_inner.size() == 0)
      return "dut_min/dut_max bound the increments of the applied input u_t = u - K_inner x, "
             "but K_inner is empty: without an inner loop u_t = u, so use du_min/du_max instead";
    if (!(e = check_pair("dut_min", "dut_max", pr.dut_min, pr.dut_max, m)).empty()) return e;
    for (Eigen::Index i = 0; i < m; ++i) {
      if (pr.dut_min(i) > Scalar(0) || pr.dut_max(i) < Scalar(0))
        return format(
            "dut_min(%ld) = %g, dut_max(%ld) = %g: a zero applied-input increment must be "
            "admissible, otherwise no equilibrium satisfies the bounds",
            static_cast<long>(i), static_cast<double>(pr.dut_min(i)), static_cast<long>(i),
            static_cast<double>(pr.dut_max(i)));
    }
  }
  if (pr.y_min.size() > 0 || pr.y_max.size() > 0) {
    const Eigen::Index q = pr.C_soft.size() > 0 ? pr.C_soft.rows() : p;
    if (pr.C_soft.size() > 0) {
      if (!(e = check_size("C_soft", pr.C_soft, q, n, "one column per state of A")).empty())
        return e;
      if (!(e = check_finite("C_soft", pr.C_soft)).empty()) return e;
    }
    if (!(e = check_pair("y_min", "y_max", pr.y_min, pr.y_max, q)).empty()) return e;
    if (!(static_cast<double>(pr.soft_weight) > 0.0) || !std::isfinite(pr.soft_weight))
      return format("soft_weight = %g, but the quadratic slack weight must be finite and > 0",
                    static_cast<double>(pr.soft_weight));
    if (!(static_cast<double>(pr.soft_linear_weight) >= 0.0) ||
        !std::isfinite(pr.soft_linear_weight))
      return format("soft_linear_weight = %g, but it must be finite and >= 0",
                    static_cast<double>(pr.soft_linear_weight));
  }
  return {};
}

}  // namespace detail
}  // namespace tiltctl::mpc
