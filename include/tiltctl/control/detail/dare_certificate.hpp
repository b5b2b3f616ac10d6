#pragma once

/// \file
/// The DARE's residual, gain and certificate, in the form with the cross term S
/// (cost x'Qx + u'Ru + 2x'Su):
///   Res(P) = Q + A'PA − (B'PA + S')' (R + B'PB)^-1 (B'PA + S') − P,
///   K(P)   = (R + B'PB)^-1 (B'PA + S').
/// Res is evaluated in closed-loop form (docs/control.md, "Certificate"), which has no
/// cancellation of large terms when ‖A'PA‖ ≫ ‖P‖:
///   Res(P) = [I; −K]' [Q S; S' R] [I; −K] + (A − BK)' P (A − BK) − P     with K = K(P).

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "tiltctl/core/detail/balance.hpp"
#include "tiltctl/core/detail/checks.hpp"
#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"

namespace tiltctl::detail {

/// (M + M')/2, evaluated into a new matrix (assigning it to M in place would alias).
template <class W>
MatrixX<W> symmetrized(const MatrixX<W>& M) {
  return (W(0.5) * (M + M.transpose())).eval();
}

template <class W>
W spectral_radius(const MatrixX<W>& M) {
  if (M.size() == 0) return W(0);
  return balanced_eigenvalues(M).cwiseAbs().maxCoeff();
}

/// The DARE's data in working precision W; S is n×m (zero without a cross term).
template <class W>
struct DareData {
  MatrixX<W> A, B, Q, R, S;
};

/// K(P) = (R + B'PB)^-1 (B'PA + S'), solved after a Jacobi scaling of R + B'PB by powers of
/// two (exact), so that the units of u do not enter the factorisation's pivoting.
template <class W>
MatrixX<W> dare_gain(const DareData<W>& d, const MatrixX<W>& P) {
  const MatrixX<W> PB = P * d.B;
  MatrixX<W> M = d.R + d.B.transpose() * PB;
  MatrixX<W> N = PB.transpose() * d.A + d.S.transpose();
  VectorX<W> s(M.rows());
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    const W mii = std::abs(M(i, i));
    s(i) = mii > W(0) && std::isfinite(static_cast<double>(mii))
               ? std::ldexp(W(1), -static_cast<int>(std::round(0.5 * std::log2(double(mii)))))
               : W(1);
  }
  M = s.asDiagonal() * M * s.asDiagonal();
  N = s.asDiagonal() * N;
  return s.asDiagonal() * MatrixX<W>(M.ldlt().solve(N));
}

/// Res(P) in closed-loop form, and K = K(P) and the terms' size ‖J‖ + ‖Acl'PAcl‖ + ‖P‖.
template <class W>
MatrixX<W> dare_residual(const DareData<W>& d, const MatrixX<W>& P, MatrixX<W>& K, W& size) {
  K = dare_gain(d, P);
  const MatrixX<W> Acl = d.A - d.B * K;
  // [I; -K]'[Q S; S' R][I; -K] = Q - S K - K'S' + K'R K  (positive semidefinite)
  const MatrixX<W> SK = d.S * K;
  const MatrixX<W> J = symmetrized(MatrixX<W>(d.Q - SK - SK.transpose() + K.transpose() * d.R * K));
  const MatrixX<W> L = symmetrized(MatrixX<W>(Acl.transpose() * P * Acl));
  size = J.norm() + L.norm() + P.norm();
  return symmetrized(MatrixX<W>(J + L - P));
}

/// Smith doubling for the Stein equation X − F'XF = M (ρ(F) < 1): X = Σ (F')^k M F^k.
template <class W>
bool solve_stein(const MatrixX<W>& F, const MatrixX<W>& M, MatrixX<W>& X, int max_iterations) {
  X = M;
  MatrixX<W> Fk = F;
  for (int it = 0; it < max_iterations; ++it) {
    const MatrixX<W> dX = Fk.transpose() * X * Fk;
    X += dX;
    X = symmetrized(X);
    if (dX.norm() <= Eigen::NumTraits<W>::epsilon() * X.norm()) return X.allFinite();
    Fk = (Fk * Fk).eval();
  }
  return false;
}

/// The certificate's figures for a candidate P (all in working precision W).
template <class W>
struct DareCertificate {
  MatrixX<W> K;  ///< K(P)
  /// ‖Res(P)‖_F / (‖[I;−K]'[Q S;S' R][I;−K]‖_F + ‖Acl'PAcl‖_F + ‖P‖_F)
  W residual = std::numeric_limits<W>::infinity();
  /// ‖X‖_F / ‖P‖_F of the Newton correction X − Acl'XAcl = Res(P) (0 when P = 0 and Res = 0)
  W correction = std::numeric_limits<W>::infinity();
  W min_eig = -std::numeric_limits<W>::infinity();         ///< smallest eigenvalue of (P + P')/2
  W rho = std::numeric_limits<W>::infinity();              ///< spectral radius of A − BK
  W symmetry_defect = std::numeric_limits<W>::infinity();  ///< of P itself
  W p_norm{0};                                             ///< ‖P‖_F
};

/// Computes every figure of the certificate of P (which need not be symmetric).
template <class W>
DareCertificate<W> certify(const DareData<W>& d, const MatrixX<W>& P_in, int max_stein) {
  DareCertificate<W> c;
  if (!P_in.allFinite()) return c;
  c.symmetry_defect = static_cast<W>(symmetry_defect(P_in));
  const MatrixX<W> P = symmetrized(P_in);
  W size{0};
  const MatrixX<W> Res = dare_residual(d, P, c.K, size);
  if (!c.K.allFinite() || !Res.allFinite()) return c;
  c.residual = size > W(0) ? Res.norm() / size : W(0);
  c.min_eig = min_symmetric_eigenvalue(P);
  c.p_norm = P.norm();
  const MatrixX<W> Acl = d.A - d.B * c.K;
  c.rho = spectral_radius(Acl);
  if (c.rho < W(1)) {
    MatrixX<W> X;
    if (solve_stein(Acl, Res, X, max_stein)) {
      const W pn = P.norm();
      c.correction = pn > W(0) ? X.norm() / pn : (X.norm() == W(0) ? W(0) : c.correction);
    }
  }
  return c;
}

/// Empty when the certificate passes the bounds, else which figure failed and by how much.
/// `tau` bounds residual and correction. P ⪰ 0 is required to the accuracy P is known to:
/// smallest eigenvalue ≥ −(100·eps_psd + 2·correction)·‖P‖_F.
template <class W>
std::string certificate_failure(const DareCertificate<W>& c, W tau, W eps_psd) {
  if (!std::isfinite(static_cast<double>(c.residual))) return "the solution is not finite";
  if (!(c.symmetry_defect <= std::sqrt(Eigen::NumTraits<W>::epsilon()))) {
    return format("the Riccati iterate lost symmetry (relative defect %.3g)",
                  static_cast<double>(c.symmetry_defect));
  }
  if (!(c.residual <= tau)) {
    return format(
        "relative residual %.3g exceeds %.3g; the problem is too ill-conditioned "
        "(check the scaling of the weights)",
        static_cast<double>(c.residual), static_cast<double>(tau));
  }
  if (!(c.rho < W(1))) {
    return format(
        "the closed loop has spectral radius %.9g >= 1: the solution found is not "
        "stabilizing",
        static_cast<double>(c.rho));
  }
  if (!(c.correction <= tau)) {
    return format(
        "a Newton correction would change P by %.3g relative (bound %.3g): the closed loop is "
        "too close to the unit circle for P to be trusted",
        static_cast<double>(c.correction), static_cast<double>(tau));
  }
  const W psd_tol = (W(100) * eps_psd + W(2) * c.correction) * c.p_norm;
  if (!(c.min_eig >= -psd_tol)) {
    return format("the Riccati solution is not positive semidefinite (eigenvalue %.3g)",
                  static_cast<double>(c.min_eig));
  }
  return {};
}

}  // namespace tiltctl::detail
