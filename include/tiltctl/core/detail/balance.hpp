#pragma once

/// \file
/// Diagonal balancing by powers of two (exact in floating point), so that a change of units of
/// the state, x = T x' with T diagonal, cannot change the answer of a structural test or the
/// accuracy of a Riccati solve.
///
/// - `balance_pair(A, B)`: the state scaling D and input scaling E of D^-1 A D, D^-1 B E, in the
///   manner of LAPACK's gebal (rows against columns of A, excluding the diagonal, which a
///   similarity does not change) with the rows of B counted with the rows of A, as SLICOT's
///   TB01ID balances [A B; C 0]. B's columns are kept at unit 1-norm (a column scaling does not
///   change rank [A - lambda I, B]).
/// - `balance_symplectic(A, G, H)`: the state scaling D of D^-1 A D, D^-1 G D^-1, D H D: the
///   similarity diag(D^-1, D) of the symplectic pencil of the DARE (G = B R^-1 B', H = Q),
///   which is what the structured doubling iterates on.
///
/// Both minimise a sum of |entries| weighted by the scaling, a convex function of log D, one
/// coordinate at a time over powers of two, accepting a step only when it lowers the sum by 5%
/// (gebal's rule): this terminates, and two systems that differ by a diagonal change of units
/// end at nearly the same balanced matrices.

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "tiltctl/core/types.hpp"

namespace tiltctl::detail {

/// Largest exponent a balancing factor may take (2^±200 keeps products of three factors
/// with entries of 1e±30 far from overflow and underflow in double).
constexpr int kMaxBalanceExponent = 200;

/// Result of a balancing: the diagonal factors (powers of two).
template <class W>
struct Balance {
  VectorX<W> d;  ///< (n) state factors: x = D x_balanced
  VectorX<W> e;  ///< (m) input factors: u = E u_balanced (balance_pair only)
};

/// Exponent k of the power of two 2^k nearest to x > 0 (in the log sense).
template <class W>
int nearest_power_of_two(W x) {
  const double k = std::round(std::log2(static_cast<double>(x)));
  return static_cast<int>(std::clamp(k, -double(kMaxBalanceExponent), double(kMaxBalanceExponent)));
}

/// Balancing of the pair (A, B) for the PBH tests. A is n×n, B is n×m (m may be 0).
template <class W>
Balance<W> balance_pair(const MatrixX<W>& A, const MatrixX<W>& B, int max_sweeps = 40) {
  const Eigen::Index n = A.rows(), m = B.cols();
  Balance<W> bal{VectorX<W>::Ones(n), VectorX<W>::Ones(m)};
  MatrixX<W> As = A, Bs = B;  // the scaled matrices, kept current
  VectorX<int> exp_d = VectorX<int>::Zero(n);
  auto normalise_inputs = [&]() {
    bool changed = false;
    for (Eigen::Index k = 0; k < m; ++k) {
      const W c = Bs.col(k).cwiseAbs().sum();
      if (!(c > W(0)) || !std::isfinite(static_cast<double>(c))) continue;
      const int p = -nearest_power_of_two(c);
      if (p == 0) continue;
      Bs.col(k) = Bs.col(k) * std::ldexp(W(1), p);
      bal.e(k) = std::ldexp(bal.e(k), p);
      changed = true;
    }
    return changed;
  };
  normalise_inputs();
  for (int sweep = 0; sweep < max_sweeps; ++sweep) {
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      // Column i of D^-1 A D scales by f, row i (and row i of B) by 1/f.
      const W c = As.col(i).cwiseAbs().sum() - std::abs(As(i, i));
      // (A row of a B with no columns is never formed: Eigen would offset its null data.)
      const W rb = m > 0 ? W(Bs.row(i).cwiseAbs().sum()) : W(0);
      const W r = As.row(i).cwiseAbs().sum() - std::abs(As(i, i)) + rb;
      if (!(r > W(0)) || !std::isfinite(static_cast<double>(r)) ||
          !std::isfinite(static_cast<double>(c))) {
        continue;  // nothing moves this state: its mode is uncontrollable whatever the scaling
      }
      int p;
      if (c > W(0)) {
        p = nearest_power_of_two(std::sqrt(r / c));
        const W f = std::ldexp(W(1), p);
        if (!(c * f + r / f < W(0.95) * (c + r))) p = 0;
      } else {
        // The state drives no other state: only its own row scales. Bring the row to unit
        // 1-norm, the size of B's columns, so that its coupling is judged at unit scale.
        p = nearest_power_of_two(r);
      }
      p = std::clamp(p, -kMaxBalanceExponent - exp_d(i), kMaxBalanceExponent - exp_d(i));
      if (p == 0) continue;
      const W f = std::ldexp(W(1), p);
      As.col(i) *= f;
      As.row(i) /= f;
      if (m > 0) Bs.row(i) /= f;
      bal.d(i) = std::ldexp(bal.d(i), p);
      exp_d(i) += p;
      changed = true;
    }
    changed = normalise_inputs() || changed;
    if (!changed) break;
  }
  return bal;
}

/// Balancing of the DARE's symplectic data (A, G, H), G and H symmetric n×n: D such that
/// D^-1 A D, D^-1 G D^-1 and D H D have comparable row and column sums.
template <class W>
Balance<W> balance_symplectic(const MatrixX<W>& A, const MatrixX<W>& G, const MatrixX<W>& H,
                              int max_sweeps = 40) {
  const Eigen::Index n = A.rows();
  Balance<W> bal{VectorX<W>::Ones(n), VectorX<W>()};
  // With G = 0 or H = 0 a common factor on D lowers the sum without bound (D^-1 A D does not
  // see it): balance A alone then, as gebal would.
  const bool pencil = G.cwiseAbs().maxCoeff() > W(0) && H.cwiseAbs().maxCoeff() > W(0);
  MatrixX<W> As = A, Gs = pencil ? G : MatrixX<W>::Zero(n, n),
             Hs = pencil ? H : MatrixX<W>::Zero(n, n);
  VectorX<int> exp_d = VectorX<int>::Zero(n);
  for (int sweep = 0; sweep < max_sweeps; ++sweep) {
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      // Under d_i -> f d_i: off-diagonal column of A and row/column of H scale by f, the
      // diagonal of H by f^2; off-diagonal row of A and row/column of G by 1/f, G_ii by 1/f^2.
      const W a_up = As.col(i).cwiseAbs().sum() - std::abs(As(i, i));
      const W a_dn = As.row(i).cwiseAbs().sum() - std::abs(As(i, i));
      const W h2 = std::abs(Hs(i, i)), g2 = std::abs(Gs(i, i));
      const W up = a_up + W(2) * (Hs.row(i).cwiseAbs().sum() - h2);
      const W dn = a_dn + W(2) * (Gs.row(i).cwiseAbs().sum() - g2);
      const auto phi = [&](int p) {
        const W f = std::ldexp(W(1), p);
        return up * f + dn / f + h2 * f * f + g2 / (f * f);
      };
      const W phi0 = up + dn + h2 + g2;
      if (!std::isfinite(static_cast<double>(phi0)) || !(up + h2 > W(0)) || !(dn + g2 > W(0))) {
        continue;  // unbounded or nothing to balance in this coordinate
      }
      // Exact coordinate minimisation over powers of two (phi is convex in log f).
      int p = 0;
      W best = phi0;
      for (int dir : {1, -1}) {
        int q = dir;
        while (std::abs(exp_d(i) + q) <= kMaxBalanceExponent && phi(q) < best) {
          best = phi(q);
          p = q;
          q += dir;
        }
        if (p != 0) break;
      }
      if (p == 0 || !(best < W(0.95) * phi0)) continue;
      const W f = std::ldexp(W(1), p);
      As.col(i) *= f;
      As.row(i) /= f;
      Gs.row(i) /= f;
      Gs.col(i) /= f;
      Hs.row(i) *= f;
      Hs.col(i) *= f;
      bal.d(i) = std::ldexp(bal.d(i), p);
      exp_d(i) += p;
      changed = true;
    }
    if (!changed) break;
  }
  return bal;
}

/// Eigenvalues of a real square matrix after balancing it (as LAPACK's geev does by default;
/// Eigen's EigenSolver does not): a badly scaled matrix, T^-1 M T with T spread over 1e±6, has
/// ill-conditioned eigenvalues in its own coordinates and well-conditioned ones balanced.
template <class W>
ComplexVectorX<W> balanced_eigenvalues(const MatrixX<W>& M) {
  if (M.size() == 0) return ComplexVectorX<W>(0);
  const Balance<W> bal = balance_pair<W>(M, MatrixX<W>(M.rows(), 0));
  const MatrixX<W> Mb = bal.d.cwiseInverse().asDiagonal() * M * bal.d.asDiagonal();
  Eigen::EigenSolver<MatrixX<W>> es(Mb, false);
  return es.eigenvalues();
}

}  // namespace tiltctl::detail
