#pragma once

/// \file
/// The DARE solver proper (docs/control.md, "solve_dare"): existence tests, the reduction of
/// the cross term, symplectic balancing, structure-preserving doubling, Newton–Kleinman
/// refinement and the fallback for unstable modes that Q does not see.

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "tiltctl/control/detail/dare_certificate.hpp"
#include "tiltctl/core/controllability.hpp"
#include "tiltctl/core/detail/balance.hpp"

namespace tiltctl::detail {

template <class W>
struct DareWork {
  MatrixX<W> P, K;
  int doubling{0}, newton{0};
};

/// Structure-preserving doubling (Chu, Fan, Lin 2005), from A0 = A, G0 = B R^-1 B', H0:
///   W = I + G H;  A+ = A W^-1 A;  G+ = G + A W^-1 G A';  H+ = H + A' H W^-1 A;   H -> P.
/// Converges quadratically; returns whether ||H+ - H|| <= tol ||H+|| within the cap.
template <class W, class Settings>
bool doubling(const MatrixX<W>& A, const MatrixX<W>& G, const MatrixX<W>& H0, const Settings& s,
              MatrixX<W>& P, int& iterations) {
  const W tol = std::max(W(s.tolerance), W(8) * Eigen::NumTraits<W>::epsilon());
  const MatrixX<W> I = MatrixX<W>::Identity(A.rows(), A.rows());
  MatrixX<W> Ak = A, Gk = G, Hk = H0;
  bool converged = false;
  iterations = 0;
  while (iterations < s.max_doubling_iterations && !converged) {
    ++iterations;
    Eigen::PartialPivLU<MatrixX<W>> lu(I + Gk * Hk);
    const MatrixX<W> WinvA = lu.solve(Ak);
    const MatrixX<W> WinvG = lu.solve(Gk);
    const MatrixX<W> Hn = symmetrized(MatrixX<W>(Hk + Ak.transpose() * Hk * WinvA));
    Gk = symmetrized(MatrixX<W>(Gk + Ak * WinvG * Ak.transpose()));
    Ak = (Ak * WinvA).eval();
    if (!Hn.allFinite() || !Gk.allFinite() || !Ak.allFinite()) {
      Hk = Hn;
      break;
    }
    converged = (Hn - Hk).norm() <= tol * Hn.norm();
    Hk = Hn;
  }
  P = Hk;
  return converged;
}

/// Newton–Kleinman in correction form: X − Acl'XAcl = Res(P), P += X (Hewer 1971), as Sima &
/// Benner recommend to polish any DARE solver's result. The merit is the size of the
/// correction ‖X‖/‖P‖ itself, not the residual: near the unit circle a step that cuts the
/// error of P from 2e-4 to 4e-7 can raise the residual from 1.5e-9 to 5e-9. A step is kept
/// while the next correction is smaller. At most `steps` steps; leaves P, K, count in `w`.
template <class W, class Settings>
void newton_refine(const DareData<W>& d, const Settings& s, int steps, DareWork<W>& w) {
  // Newton correction of P: X, with K = K(P); false when A - BK is not stable.
  const auto correction_of = [&](const MatrixX<W>& P, MatrixX<W>& K, MatrixX<W>& X, W& rel) {
    W size{0};
    const MatrixX<W> Res = dare_residual(d, P, K, size);
    if (!Res.allFinite() || !K.allFinite()) return false;
    const MatrixX<W> Acl = d.A - d.B * K;
    if (!(spectral_radius(Acl) < W(1))) return false;
    if (!solve_stein(Acl, Res, X, s.max_stein_iterations)) return false;
    const W pn = P.norm();
    rel = pn > W(0) ? X.norm() / pn : (X.norm() > W(0) ? W(1) : W(0));
    return true;
  };
  w.newton = 0;
  MatrixX<W> X;
  W rel{0};
  if (!correction_of(w.P, w.K, X, rel)) {
    W size{0};
    dare_residual(d, w.P, w.K, size);
    return;
  }
  for (int k = 0; k < steps && rel > W(4) * Eigen::NumTraits<W>::epsilon(); ++k) {
    const MatrixX<W> Pn = symmetrized(MatrixX<W>(w.P + X));
    MatrixX<W> Kn, Xn;
    W reln{0};
    if (!correction_of(Pn, Kn, Xn, reln) || !(reln < rel)) break;
    w.P = Pn;
    w.K.swap(Kn);
    X.swap(Xn);
    rel = reln;
    ++w.newton;
  }
}

/// Why a DARE could not be solved; which mode, when a PBH test failed.
enum class DareFailure : std::uint8_t { None, Stabilizability, Detectability, Numerical };

template <class W>
struct DareOutcome {
  DareFailure failure = DareFailure::None;
  std::complex<W> mode{};  ///< the offending eigenvalue of A (of A − B R^-1 S' for detectability)
  std::string detail;      ///< what went wrong numerically
};

/// Solves the DARE of `d` (checked arguments, working precision W) for its stabilizing
/// solution; `out` holds P, K (of the user's coordinates) when failure == None. The result is
/// not yet certified.
template <class W, class Settings>
DareOutcome<W> solve_dare_core(const DareData<W>& d, const Settings& s, DareWork<W>& out) {
  DareOutcome<W> outcome;
  const Eigen::Index n = d.A.rows();
  RankTolerance<W> rank;
  rank.pbh = W(s.rank.pbh);
  rank.boundary = W(s.rank.boundary);
  // Cross term: with u = v − R^-1 S' x the cost has no cross term (Abar, Qbar below) and the
  // gain is K = Kbar + R^-1 S'. [Q S; S' R] ⪰ 0 makes Qbar ⪰ 0 (its Schur complement).
  const Eigen::LLT<MatrixX<W>> Rllt(d.R);
  const MatrixX<W> LinvSt = Rllt.matrixL().solve(d.S.transpose());
  const MatrixX<W> Abar = d.A - d.B * Rllt.solve(d.S.transpose());
  const MatrixX<W> Qbar = symmetrized(MatrixX<W>(d.Q - LinvSt.transpose() * LinvSt));
  // Existence of the stabilizing solution: (A, B) stabilizable and no mode of Abar on the
  // unit circle unobservable from Qbar (kernel of Qbar = kernel of Qbar^(1/2)).
  const auto lost = unstabilizable_modes(d.A, d.B, TimeDomain::Discrete, rank);
  if (!lost.empty()) {
    outcome.failure = DareFailure::Stabilizability;
    outcome.mode = lost.front().eigenvalue;
    return outcome;
  }
  const W margin = rank.boundary;
  const auto invisible = uncontrollable_modes<W>(
      MatrixX<W>(Abar.transpose()), Qbar,
      [margin](std::complex<W> l) { return std::abs(std::abs(l) - W(1)) <= margin; }, rank);
  if (!invisible.empty()) {
    outcome.failure = DareFailure::Detectability;
    outcome.mode = invisible.front().eigenvalue;
    return outcome;
  }
  // Balance the symplectic data (x = D xb, powers of two: exact), solve there, un-scale.
  const MatrixX<W> LinvBt = Rllt.matrixL().solve(d.B.transpose());
  const MatrixX<W> G = LinvBt.transpose() * LinvBt;  // B R^-1 B'
  const Balance<W> bal = balance_symplectic<W>(Abar, G, Qbar);
  const VectorX<W> dinv = bal.d.cwiseInverse();
  DareData<W> b;
  b.A = dinv.asDiagonal() * Abar * bal.d.asDiagonal();
  b.B = dinv.asDiagonal() * d.B;
  b.Q = bal.d.asDiagonal() * Qbar * bal.d.asDiagonal();
  b.R = d.R;
  b.S = MatrixX<W>::Zero(n, d.B.cols());
  const MatrixX<W> Gb = dinv.asDiagonal() * G * dinv.asDiagonal();

  DareWork<W> w;
  bool converged = doubling(b.A, Gb, b.Q, s, w.P, w.doubling);
  if (w.P.allFinite()) newton_refine(b, s, s.max_newton_steps, w);
  W rho = w.P.allFinite() && w.K.allFinite() ? spectral_radius(MatrixX<W>(b.A - b.B * w.K)) : W(2);
  if (!(rho < W(1))) {
    // Modes of Abar outside the unit circle that Qbar does not see: the stabilizing solution
    // exists, but doubling from H0 = Qbar may converge to another one (Q = 0 stays at P = 0).
    // Start from the stabilizing solution of a nearby detectable problem (Qbar + eps I,
    // eps = sqrt(eps)·||Qbar||, or sqrt(eps)/||G|| for Q = 0, balanced) and let Newton's method,
    // which keeps the closed loop stable and decreases P monotonically (Hewer 1971), converge to
    // the true one; it may need more steps than a polish, as the start is sqrt(eps) away. Q and 1/G
    // have the units of P: the shift is relative to whichever is not zero.
    const W qn = b.Q.norm(), gn = Gb.norm();
    const W eps = std::sqrt(Eigen::NumTraits<W>::epsilon()) *
                  (qn > W(0) ? qn : (gn > W(0) ? W(1) / gn : W(1)));
    DareWork<W> retry;
    const MatrixX<W> Qeps = b.Q + eps * MatrixX<W>::Identity(n, n);
    converged = doubling(b.A, Gb, Qeps, s, retry.P, retry.doubling);
    if (retry.P.allFinite()) {
      newton_refine(b, s, std::max(s.max_newton_steps, 4 * s.max_newton_steps + 8), retry);
      retry.doubling += w.doubling;
      w = retry;
    }
  }
  if (!w.P.allFinite()) {
    outcome.failure = DareFailure::Numerical;
    outcome.detail = "the doubling iteration diverged (a closed-loop pole on the unit circle?)";
    return outcome;
  }
  out.P = dinv.asDiagonal() * w.P * dinv.asDiagonal();
  out.K = dare_gain(d, symmetrized(out.P));
  out.doubling = w.doubling;
  out.newton = w.newton;
  if (!converged) {
    const DareCertificate<W> c = certify(d, out.P, s.max_stein_iterations);
    if (!(c.residual <= W(s.max_residual))) {
      outcome.failure = DareFailure::Numerical;
      outcome.detail =
          format("the doubling iteration did not converge in %d iterations", w.doubling);
    }
  }
  return outcome;
}

}  // namespace tiltctl::detail
