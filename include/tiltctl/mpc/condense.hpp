#pragma once

/// \file
/// `condense()`: from an `MpcProblem` to the matrices of the condensed QP (thesis appendix A,
/// eqs A.15–A.21 and 8.28–8.31; appendix B, eqs A.1–A.27 of that appendix), corrected where the
/// printed forms are garbled (docs/mpc.md, "Corrections to the thesis").
///
/// Decision variable z = [dU; s]: dU = [du(k); ...; du(k+Nu-1)] (Nu·m) and the slacks s (q,
/// only with soft output constraints). With xi = [x(k); u(k-1)] and the stacked reference
/// r̄ = [r(k+1); ...; r(k+Nx)], every step solves
///   minimize 1/2 z' H z + f' z,   f = f0 + F_xi xi + F_r r̄,
///   subject to lb <= z <= ub,  lbA0 - E xi <= A_qp z <= ubA0 - E xi
/// (plus u_t(k-1) on both bounds of the first applied-increment block, see nc_dut).

#include <algorithm>
#include <limits>
#include <string>
#include <type_traits>

#include "tiltctl/core/c2d.hpp"
#include "tiltctl/mpc/problem.hpp"

namespace tiltctl::mpc {

/// The condensed MPC: immutable design product, input of `Mpc::setup`.
/// Sizes: n states, m inputs, p outputs, q softened outputs, nxi = n + m, nv = Nu·m + q
/// decision variables, nc rows.
template <class Scalar = double>
struct CondensedMpc {
  Eigen::Index n = 0, m = 0, p = 0, q = 0;  ///< states, inputs, outputs, slacks
  int Nx = 0, Nu = 0;                       ///< prediction and control horizons
  Eigen::Index nv = 0;                      ///< decision variables, Nu·m + q
  Eigen::Index nc = 0;                      ///< constraint rows, nc_u + nc_dut + 2·Nx·q
  Eigen::Index nc_u = 0;                    ///< input-bound rows (0, Nu·m, or Nx·m with K_inner)
  /// Applied-increment rows (0, or Nx·m with dut_min/dut_max), rows nc_u .. nc_u + nc_dut - 1.
  /// Their first block (j = 0) also needs +u_t(k-1) on both bounds at run time (Mpc::step).
  Eigen::Index nc_dut = 0;
  bool inner_loop = false;                  ///< K_inner given: the u rows depend on the states
  MatrixX<Scalar> Phi;   ///< (Nx·p × nxi) free output response, Ŷ = Phi xi + G dU (eq A.21, φ)
  MatrixX<Scalar> G;     ///< (Nx·p × Nu·m) forced output response (eq A.21, corrected)
  MatrixX<Scalar> H;     ///< (nv×nv) QP Hessian, 2 (G'Q̄G + R̄ [+ terminal]) (eq 8.31), slacks
  MatrixX<Scalar> F_xi;  ///< (nv × nxi) linear term from xi, 2 G'Q̄ Phi (+ terminal)
  MatrixX<Scalar> F_r;   ///< (nv × Nx·p) linear term from the stacked reference, -2 G'Q̄
  MatrixX<Scalar> F_r1;  ///< (nv × p) the same for a reference held over the horizon
  VectorX<Scalar> f0;    ///< (nv) constant linear term (soft_linear_weight on the slacks)
  VectorX<Scalar> lb, ub;        ///< (nv) simple bounds: du_min/du_max per move, s >= 0
  MatrixX<Scalar> A_qp;          ///< (nc × nv) constraint rows (eqs A.16 / A.28, corrected)
  MatrixX<Scalar> E;             ///< (nc × nxi) free response of the rows, subtracted from bounds
  VectorX<Scalar> lbA0, ubA0;    ///< (nc) row bounds before the shift by -E xi
  VectorX<Scalar> u_min, u_max;  ///< (m) applied-input box (+-inf when not bounded)
  /// (m) applied-increment box (+-inf when not bounded), for the fallback
  VectorX<Scalar> dut_min, dut_max;
  MatrixX<Scalar> K_inner;       ///< (m×n) inner-loop gain (zero when none)

  /// The same product in another scalar (design in double, run in float).
  template <class T>
  CondensedMpc<T> cast() const {
    CondensedMpc<T> o;
    o.n = n, o.m = m, o.p = p, o.q = q, o.Nx = Nx, o.Nu = Nu, o.nv = nv, o.nc = nc;
    o.nc_u = nc_u, o.nc_dut = nc_dut, o.inner_loop = inner_loop;
    o.Phi = Phi.template cast<T>(), o.G = G.template cast<T>(), o.H = H.template cast<T>();
    o.F_xi = F_xi.template cast<T>(), o.F_r = F_r.template cast<T>();
    o.F_r1 = F_r1.template cast<T>(), o.f0 = f0.template cast<T>();
    o.lb = lb.template cast<T>(), o.ub = ub.template cast<T>();
    o.A_qp = A_qp.template cast<T>(), o.E = E.template cast<T>();
    o.lbA0 = lbA0.template cast<T>(), o.ubA0 = ubA0.template cast<T>();
    o.u_min = u_min.template cast<T>(), o.u_max = u_max.template cast<T>();
    o.dut_min = dut_min.template cast<T>(), o.dut_max = dut_max.template cast<T>();
    o.K_inner = K_inner.template cast<T>();
    return o;
  }
};

namespace detail {

template <class W, class Scalar>
CondensedMpc<W> condense_in(const MpcProblem<Scalar>& pr) {
  const Eigen::Index n = pr.A.rows(), m = pr.B.cols(), p = pr.C.rows(), nxi = n + m;
  const int N = pr.Nx, M = pr.Nu;
  const bool soft = pr.y_min.size() > 0;
  const MatrixX<W> A = pr.A.template cast<W>(), B = pr.B.template cast<W>(),
                   C = pr.C.template cast<W>(), Q = pr.Q.template cast<W>(),
                   R = pr.R.template cast<W>();
  const MatrixX<W> Cs = !soft                  ? MatrixX<W>()
                        : pr.C_soft.size() > 0 ? pr.C_soft.template cast<W>()
                                               : C;
  const Eigen::Index q = soft ? Cs.rows() : 0;
  const Eigen::Index nu = Eigen::Index(M) * m, nv = nu + q;

  CondensedMpc<W> c;
  c.n = n, c.m = m, c.p = p, c.q = q, c.Nx = N, c.Nu = M, c.nv = nv;
  c.inner_loop = pr.K_inner.size() > 0;
  c.K_inner = c.inner_loop ? MatrixX<W>(pr.K_inner.template cast<W>()) : MatrixX<W>::Zero(m, n);

  // Augmented model in increments, eq A.16 corrected: xi(k+1) = At xi(k) + Bt du(k),
  // At = [A B; 0 I], Bt = [B; I], y = [C 0_{p×m}] xi  (printed: xi(k) on the left, 0_{ny×nx}).
  MatrixX<W> At = MatrixX<W>::Zero(nxi, nxi), Bt(nxi, m);
  At.topLeftCorner(n, n) = A;
  At.topRightCorner(n, m) = B;
  At.bottomRightCorner(m, m).setIdentity();
  Bt << B, MatrixX<W>::Identity(m, m);

  // State predictions xi(k+i) = PhiX_i xi(k) + GamX_i dU for i = 0..Nx (block i of the
  // stacks below). GamX_i block column l is At^{i-1-l} Bt for l < min(i, Nu): the increments
  // stop at the control horizon, so the last (Nx - Nu)·m columns are dropped (the printed
  // "(Nx - Nu) n_x columns" is a typo).
  MatrixX<W> PhiX((N + 1) * nxi, nxi), GamX = MatrixX<W>::Zero((N + 1) * nxi, nu);
  PhiX.topRows(nxi).setIdentity();
  for (int i = 1; i <= N; ++i) {
    PhiX.middleRows(i * nxi, nxi).noalias() = At * PhiX.middleRows((i - 1) * nxi, nxi);
    GamX.middleRows(i * nxi, nxi).noalias() = At * GamX.middleRows((i - 1) * nxi, nxi);
    if (i - 1 < M) GamX.block(i * nxi, (i - 1) * m, nxi, m) = Bt;
  }

  // Outputs, eq A.21 corrected: Phi block i-1 = C̃ At^i, G block (i-1, l) = C̃ At^{i-1-l} Bt
  // (the printed C A^{i-1-l} B are the blocks of the absolute-input form A.13, not of the
  // increment form; they differ unless A = 0).
  c.Phi.resize(N * p, nxi);
  c.G.resize(N * p, nu);
  for (int i = 1; i <= N; ++i) {
    c.Phi.middleRows((i - 1) * p, p).noalias() = C * PhiX.block(i * nxi, 0, n, nxi);
    c.G.middleRows((i - 1) * p, p).noalias() = C * GamX.block(i * nxi, 0, n, nu);
  }

  // Cost, eqs 8.28–8.31 corrected: H = 2 (G'Q̄G + R̄), f = 2 G'Q̄ (Phi xi - r̄) (printed
  // "2 Q_N G (f - r)", whose dimensions do not match). Q̄ = diag(Q), R̄ = diag(R); with a
  // terminal weight the last block of Q̄ is 0 (the terminal term replaces it).
  const bool terminal = pr.Q_terminal.size() > 0;
  MatrixX<W> QG = MatrixX<W>::Zero(N * p, nu), QPhi = MatrixX<W>::Zero(N * p, nxi);
  for (int i = 0; i < (terminal ? N - 1 : N); ++i) {
    QG.middleRows(i * p, p).noalias() = Q * c.G.middleRows(i * p, p);
    QPhi.middleRows(i * p, p).noalias() = Q * c.Phi.middleRows(i * p, p);
  }
  c.H = MatrixX<W>::Zero(nv, nv);
  c.F_xi = MatrixX<W>::Zero(nv, nxi);
  c.F_r = MatrixX<W>::Zero(nv, N * p);
  c.H.topLeftCorner(nu, nu).noalias() = W(2) * c.G.transpose() * QG;
  for (int l = 0; l < M; ++l) c.H.block(l * m, l * m, m, m) += W(2) * R;
  c.F_xi.topRows(nu).noalias() = W(2) * c.G.transpose() * QPhi;
  c.F_r.topRows(nu).noalias() = W(-2) * QG.transpose();
  if (terminal) {
    MatrixX<W> P = MatrixX<W>::Zero(nxi, nxi);
    if (pr.Q_terminal.rows() == n)
      P.topLeftCorner(n, n) = pr.Q_terminal.template cast<W>();
    else
      P = pr.Q_terminal.template cast<W>();
    const auto GN = GamX.middleRows(N * nxi, nxi);
    const auto PN = PhiX.middleRows(N * nxi, nxi);
    c.H.topLeftCorner(nu, nu).noalias() += W(2) * GN.transpose() * P * GN;
    c.F_xi.topRows(nu).noalias() += W(2) * GN.transpose() * P * PN;
  }
  c.H = (W(0.5) * (c.H + c.H.transpose())).eval();  // exactly symmetric for the QP's check
  c.F_r1 = MatrixX<W>::Zero(nv, p);
  for (int i = 0; i < N; ++i) c.F_r1 += c.F_r.middleCols(i * p, p);
  c.f0 = VectorX<W>::Zero(nv);
  const W inf = std::numeric_limits<W>::infinity();
  c.lb = VectorX<W>::Constant(nv, -inf);
  c.ub = VectorX<W>::Constant(nv, inf);
  if (pr.du_min.size() > 0) {
    for (int l = 0; l < M; ++l) {
      c.lb.segment(l * m, m) = pr.du_min.template cast<W>();
      c.ub.segment(l * m, m) = pr.du_max.template cast<W>();
    }
  }
  if (soft) {
    c.H.bottomRightCorner(q, q).diagonal().setConstant(W(2) * W(pr.soft_weight));
    c.f0.tail(q).setConstant(W(pr.soft_linear_weight));
    c.lb.tail(q).setZero();
  }

  // Rows. Input bounds on the applied input u_t(k+j) = u(k+j) - K x(k+j) (appendix B, A.4,
  // A.9–A.16 corrected): u(k+j) is the u-part of xi(k+j+1) and x(k+j) the x-part of xi(k+j),
  // so row block j is  ([0 I] GamX_{j+1} - K [I 0] GamX_j) dU  with free response
  // ([0 I] PhiX_{j+1} - K [I 0] PhiX_j) xi. Without K this is the familiar u_prev + T dU and
  // only j < Nu is needed (u is constant afterwards); with K, u_t keeps moving with the
  // predicted state, so j runs over the whole prediction horizon (A.1 of appendix B: i = 1..Nx).
  const bool ubox = pr.u_min.size() > 0;
  c.u_min = ubox ? VectorX<W>(pr.u_min.template cast<W>()) : VectorX<W>::Constant(m, -inf);
  c.u_max = ubox ? VectorX<W>(pr.u_max.template cast<W>()) : VectorX<W>::Constant(m, inf);
  const int Ju = ubox ? (c.inner_loop ? N : M) : 0;
  const bool dutbox = pr.dut_min.size() > 0;  // only with K_inner (check_mpc_problem)
  c.dut_min = dutbox ? VectorX<W>(pr.dut_min.template cast<W>()) : VectorX<W>::Constant(m, -inf);
  c.dut_max = dutbox ? VectorX<W>(pr.dut_max.template cast<W>()) : VectorX<W>::Constant(m, inf);
  c.nc_u = Eigen::Index(Ju) * m;
  c.nc_dut = dutbox ? Eigen::Index(N) * m : 0;
  c.nc = c.nc_u + c.nc_dut + (soft ? 2 * Eigen::Index(N) * q : 0);
  c.A_qp = MatrixX<W>::Zero(c.nc, nv);
  c.E = MatrixX<W>::Zero(c.nc, nxi);
  c.lbA0.resize(c.nc);
  c.ubA0.resize(c.nc);
  // u_t(k+j) = Ut_j dU + Et_j xi, the applied input predicted from the states (j = 0..Nx-1).
  const auto applied = [&](int j, MatrixX<W>& Ut, MatrixX<W>& Et) {
    Ut = GamX.block((j + 1) * nxi + n, 0, m, nu);
    Et = PhiX.block((j + 1) * nxi + n, 0, m, nxi);
    if (c.inner_loop) {
      Ut.noalias() -= c.K_inner * GamX.block(j * nxi, 0, n, nu);
      Et.noalias() -= c.K_inner * PhiX.block(j * nxi, 0, n, nxi);
    }
  };
  MatrixX<W> Ut, Et, Ut_prev, Et_prev;
  for (int j = 0; j < Ju; ++j) {
    const Eigen::Index r0 = Eigen::Index(j) * m;
    applied(j, Ut, Et);
    c.A_qp.block(r0, 0, m, nu) = Ut;
    c.E.middleRows(r0, m) = Et;
    c.lbA0.segment(r0, m) = c.u_min;
    c.ubA0.segment(r0, m) = c.u_max;
  }
  // Applied-input increments, appendix B eqs A.17–A.27 corrected: du_t(k+j) = u_t(k+j) -
  // u_t(k+j-1) = (Ut_j - Ut_{j-1}) dU + (Et_j - Et_{j-1}) xi for j >= 1 (the printed H_I T
  // differencing, with the state-dependent part of H_u kept: u_t moves with x after Nu, so
  // j runs to Nx-1, one horizon throughout, not to Nu-1 as the printed A.18/A.22 rows do).
  // For j = 0 the previous applied input u_t(k-1) = u(k-1) - K x(k-1) is not a function of
  // xi = [x(k); u(k-1)]: the row is Ut_0 dU + Et_0 xi - u_t(k-1) and Mpc::step adds
  // u_t(k-1) to both bounds of this block (the printed f_I = P_I u_t(k-1)).
  for (int j = 0; j < (dutbox ? N : 0); ++j) {
    const Eigen::Index r0 = c.nc_u + Eigen::Index(j) * m;
    applied(j, Ut, Et);
    c.A_qp.block(r0, 0, m, nu) = Ut;
    c.E.middleRows(r0, m) = Et;
    if (j > 0) {
      c.A_qp.block(r0, 0, m, nu) -= Ut_prev;
      c.E.middleRows(r0, m) -= Et_prev;
    }
    c.lbA0.segment(r0, m) = c.dut_min;
    c.ubA0.segment(r0, m) = c.dut_max;
    Ut_prev.swap(Ut);
    Et_prev.swap(Et);
  }
  // Soft outputs: C_s x(k+i) - s <= y_max and C_s x(k+i) + s >= y_min, i = 1..Nx (two rows,
  // since the slack enters with opposite signs).
  if (soft) {
    const VectorX<W> ymin = pr.y_min.template cast<W>(), ymax = pr.y_max.template cast<W>();
    for (int i = 1; i <= N; ++i) {
      const Eigen::Index r0 = c.nc_u + c.nc_dut + 2 * Eigen::Index(i - 1) * q;
      const MatrixX<W> CG = Cs * GamX.block(i * nxi, 0, n, nu);
      const MatrixX<W> CP = Cs * PhiX.block(i * nxi, 0, n, nxi);
      c.A_qp.block(r0, 0, q, nu) = CG;
      c.A_qp.block(r0, nu, q, q) = -MatrixX<W>::Identity(q, q);
      c.E.middleRows(r0, q) = CP;
      c.lbA0.segment(r0, q).setConstant(-inf);
      c.ubA0.segment(r0, q) = ymax;
      c.A_qp.block(r0 + q, 0, q, nu) = CG;
      c.A_qp.block(r0 + q, nu, q, q).setIdentity();
      c.E.middleRows(r0 + q, q) = CP;
      c.lbA0.segment(r0 + q, q) = ymin;
      c.ubA0.segment(r0 + q, q).setConstant(inf);
    }
  }
  return c;
}

}  // namespace detail

/// Builds the condensed QP of an MPC problem (thesis appendices A and B, corrected).
///
/// \param problem the model, horizons, weights and constraints (see MpcProblem)
/// \return the matrices; `InvalidArgument` with a message naming the field to fix (sizes,
///         Nu > Nx, non-finite entries, empty bound boxes, du = 0 or du_t = 0 not
///         admissible, dut_min/dut_max without K_inner, bad slack weights); `NonConvex` when Q, Q_terminal are not semidefinite or R not definite.
/// \note Design time; allocates. A float problem is condensed in double and rounded once.
///       Cost: O(Nx² (n+m)² Nu m) for the stacks plus O(Nx p (Nu m)²) for H.
template <class Scalar>
Result<CondensedMpc<Scalar>> condense(const MpcProblem<Scalar>& problem) {
  using Out = Result<CondensedMpc<Scalar>>;
  const std::string e = detail::check_mpc_problem(problem);
  if (!e.empty()) {
    const bool convexity = e.find("not positive") != std::string::npos;
    return Out::failure(convexity ? Status::NonConvex : Status::InvalidArgument, "condense: " + e);
  }
  using W = tiltctl::detail::DesignScalar<Scalar>;
  CondensedMpc<W> c = detail::condense_in<W>(problem);
  if (!c.H.allFinite() || !c.F_xi.allFinite() || !c.A_qp.allFinite() || !c.E.allFinite())
    return Out::failure(Status::InvalidArgument,
                        "condense: the predictions overflowed (A has eigenvalues far outside the "
                        "unit circle for this horizon); shorten Nx or stabilise the model first");
  if constexpr (std::is_same<W, Scalar>::value) {
    return c;
  } else {
    return c.template cast<Scalar>();
  }
}

}  // namespace tiltctl::mpc
