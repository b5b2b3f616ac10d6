#pragma once

/// \file
/// Robust eigenstructure assignment: the eigenvector-selection core of `tiltctl::place`.
/// Not part of the public API.
///
/// References
///  [KNV85] J. Kautsky, N. K. Nichols, P. Van Dooren, "Robust pole assignment in linear state
///          feedback", Int. J. Control 41(5):1129-1155, 1985 (method 0).
///  [TY96]  A. L. Tits, Y. Yang, "Globally convergent algorithms for robust pole assignment by
///          state feedback", IEEE TAC 41(10):1432-1452, 1996.
///
/// With B = [U0 U1] [Z; 0] (QR, Z m x m invertible), A - B K = X Lambda X^-1 holds for some K
/// iff U1' (A X - X Lambda) = 0 [KNV85], i.e. iff each eigenvector x_j lies in
/// S_j = null(U1' (A - lambda_j I)), an m-dimensional subspace when (A, B) is controllable.
/// Then K = Z^-1 U0' (A - X Lambda X^-1). The freedom left (m > 1) is spent on making X well
/// conditioned, which bounds the sensitivity of every closed-loop eigenvalue (Bauer-Fike).
/// Following [TY96] we maximise |det X| over unit-norm columns x_j in S_j, by block coordinate
/// ascent: with all other columns fixed, det X is linear in the free column(s), so each update
/// has a closed form and |det X| never decreases; the sweeps stop when the relative gain of a
/// sweep is below a tolerance or at an iteration cap. Real poles are updated two at a time (the
/// rank-2 step of [TY96]: a leading singular pair), which converges in a few sweeps where
/// one column at a time needs hundreds; a lone real pole gets the rank-one step of [KNV85]
/// method 0 (project the normal of the other columns onto S_j); a conjugate pair (x, conj x)
/// gets the pair update of [TY96] (a Hermitian eigenvector), done here in real form so
/// that X Lambda X^-1, hence K, is real.

#include <algorithm>
#include <cmath>
#include <complex>
#include <initializer_list>
#include <limits>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>

#include "tiltctl/control/detail/place_poles.hpp"
#include "tiltctl/core/types.hpp"

namespace tiltctl::detail {

template <class Scalar>
using PlaceComplexMatrix = Eigen::Matrix<std::complex<Scalar>, Eigen::Dynamic, Eigen::Dynamic>;

/// What the eigenstructure step produced.
template <class Scalar>
struct PlaceEigenstructure {
  MatrixX<Scalar> X;       ///< (n x n) real-form eigenvectors: a pair occupies [Re x, Im x]
  MatrixX<Scalar> Lambda;  ///< (n x n) real block-diagonal spectrum matching X
  Scalar condition_number = Scalar(1);  ///< 2-norm condition of X in complex form, unit columns
  int iterations = 0;                   ///< sweeps performed
  bool converged = true;                ///< false when the sweep cap was hit first
};

/// Orthonormal basis (n x m) of S = null(U1' (A - lambda I)) for a real lambda: the last m
/// columns of the full Q of (A - lambda I)' U1, whose range is the orthogonal complement of S.
template <class Scalar>
MatrixX<Scalar> place_real_subspace(const MatrixX<Scalar>& A, const MatrixX<Scalar>& U1,
                                    Scalar lambda, Eigen::Index m) {
  const Eigen::Index n = A.rows();
  if (U1.cols() == 0) return MatrixX<Scalar>::Identity(n, n);
  MatrixX<Scalar> M = A.transpose() * U1;
  M -= lambda * U1;
  Eigen::HouseholderQR<MatrixX<Scalar>> qr(M);
  const MatrixX<Scalar> Q = qr.householderQ();
  return Q.rightCols(m);
}

/// Complex version: null(U1' (A - lambda I)) is the complement of range((A' - conj(lambda) I) U1).
template <class Scalar>
PlaceComplexMatrix<Scalar> place_complex_subspace(const MatrixX<Scalar>& A,
                                                  const MatrixX<Scalar>& U1,
                                                  std::complex<Scalar> lambda, Eigen::Index m) {
  using C = std::complex<Scalar>;
  const Eigen::Index n = A.rows();
  if (U1.cols() == 0) return PlaceComplexMatrix<Scalar>::Identity(n, n);
  PlaceComplexMatrix<Scalar> M = (A.transpose() * U1).template cast<C>();
  M -= std::conj(lambda) * U1.template cast<C>();
  Eigen::HouseholderQR<PlaceComplexMatrix<Scalar>> qr(M);
  const PlaceComplexMatrix<Scalar> Q = qr.householderQ();
  return Q.rightCols(m);
}

/// |det X| (0 for an empty or singular X).
template <class Scalar>
Scalar place_abs_determinant(const MatrixX<Scalar>& X) {
  if (X.rows() == 0) return Scalar(1);
  return std::abs(Eigen::PartialPivLU<MatrixX<Scalar>>(X).determinant());
}

/// Orthonormal basis of the orthogonal complement of the columns of X other than `free`
/// (sorted, distinct): the last |free| columns of the full Q of the remaining n x (n - |free|)
/// matrix.
template <class Scalar>
MatrixX<Scalar> place_complement(const MatrixX<Scalar>& X,
                                 std::initializer_list<Eigen::Index> free) {
  const Eigen::Index n = X.rows();
  const auto w = static_cast<Eigen::Index>(free.size());
  MatrixX<Scalar> rest(n, n - w);
  Eigen::Index r = 0;
  for (Eigen::Index j = 0; j < n; ++j) {
    if (std::find(free.begin(), free.end(), j) == free.end()) rest.col(r++) = X.col(j);
  }
  if (rest.cols() == 0) return MatrixX<Scalar>::Identity(n, n).rightCols(w);
  Eigen::HouseholderQR<MatrixX<Scalar>> qr(rest);
  const MatrixX<Scalar> Q = qr.householderQ();
  return Q.rightCols(w);
}

/// Chooses the eigenvectors. `A` (n x n), `U1` (n x (n-m)) from the QR of B, `blocks` as
/// grouped by `place_group_poles` (real poles first, then pairs).
template <class Scalar>
PlaceEigenstructure<Scalar> place_assign_eigenstructure(
    const MatrixX<Scalar>& A, const MatrixX<Scalar>& U1, Eigen::Index m,
    const std::vector<PlacePoleBlock<Scalar>>& blocks, int max_iterations, Scalar tolerance) {
  using C = std::complex<Scalar>;
  const Eigen::Index n = A.rows();
  const std::size_t nb = blocks.size();
  PlaceEigenstructure<Scalar> out;
  out.X = MatrixX<Scalar>::Zero(n, n);
  out.Lambda = MatrixX<Scalar>::Zero(n, n);

  // The subspaces S_j, computed once (O(n^3) each).
  std::vector<MatrixX<Scalar>> S_real(nb);
  std::vector<PlaceComplexMatrix<Scalar>> S_complex(nb);
  std::vector<Eigen::Index> column(nb);
  Eigen::Index c = 0;
  for (std::size_t k = 0; k < nb; ++k) {
    const auto& b = blocks[k];
    column[k] = c;
    // Repeated poles share S_j; starting their eigenvectors from different (orthonormal)
    // basis vectors keeps X nonsingular from the start.
    const Eigen::Index start = static_cast<Eigen::Index>(b.occurrence) % m;
    if (b.size == 1) {
      S_real[k] = place_real_subspace(A, U1, b.lambda.real(), m);
      out.X.col(c) = S_real[k].col(start);
      out.Lambda(c, c) = b.lambda.real();
    } else {
      S_complex[k] = place_complex_subspace(A, U1, b.lambda, m);
      const Eigen::Matrix<C, Eigen::Dynamic, 1> x = S_complex[k].col(start);
      out.X.col(c) = x.real();
      out.X.col(c + 1) = x.imag();
      out.Lambda(c, c) = b.lambda.real();
      out.Lambda(c, c + 1) = b.lambda.imag();
      out.Lambda(c + 1, c) = -b.lambda.imag();
      out.Lambda(c + 1, c + 1) = b.lambda.real();
    }
    c += b.size;
  }

  // Single input: each S_j is a line, X is determined up to column scaling (no freedom, no
  // iteration) [KNV85].
  std::vector<std::size_t> real_blocks;
  for (std::size_t k = 0; k < nb; ++k) {
    if (blocks[k].size == 1) real_blocks.push_back(k);
  }
  if (m > 1) {
    Scalar det_old = place_abs_determinant(out.X);
    out.converged = false;
    for (int it = 0; it < max_iterations; ++it) {
      // Real poles, two at a time [TY96]: with u, v spanning the complement of the
      // other columns, det X = det[others, u, v] * (u'x_i v'x_j - v'x_i u'x_j)
      //                     = ... * a' S_i' (u v' - v u') S_j b   for x_i = S_i a, x_j = S_j b,
      // maximised over unit a, b by the leading singular pair of that m x m matrix. This
      // converges much faster than one column at a time (KNV method 0), which is used when
      // there is a single real pole.
      if (real_blocks.size() >= 2) {
        for (std::size_t ii = 0; ii < real_blocks.size(); ++ii) {
          for (std::size_t jj = ii + 1; jj < real_blocks.size(); ++jj) {
            const std::size_t ki = real_blocks[ii];
            const std::size_t kj = real_blocks[jj];
            const Eigen::Index ci = column[ki];
            const Eigen::Index cj = column[kj];
            const MatrixX<Scalar> N = place_complement(out.X, {ci, cj});
            const VectorX<Scalar> iu = S_real[ki].transpose() * N.col(0);
            const VectorX<Scalar> iv = S_real[ki].transpose() * N.col(1);
            const VectorX<Scalar> ju = S_real[kj].transpose() * N.col(0);
            const VectorX<Scalar> jv = S_real[kj].transpose() * N.col(1);
            const MatrixX<Scalar> M = iu * jv.transpose() - iv * ju.transpose();
            Eigen::JacobiSVD<MatrixX<Scalar>> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
            if (svd.singularValues()(0) > Scalar(0)) {
              out.X.col(ci) = S_real[ki] * svd.matrixU().col(0);
              out.X.col(cj) = S_real[kj] * svd.matrixV().col(0);
            }
          }
        }
      } else if (real_blocks.size() == 1) {
        // det X = det[others, y] * (y' x_j), y the unit normal of the others: the best unit
        // x_j in S_j is the normalised projection S_j S_j' y [KNV85 method 0].
        const std::size_t k = real_blocks[0];
        const Eigen::Index ck = column[k];
        const MatrixX<Scalar> N = place_complement(out.X, {ck});
        const VectorX<Scalar> a = S_real[k].transpose() * N.col(0);
        const Scalar norm = a.norm();
        if (norm > Scalar(0)) out.X.col(ck) = S_real[k] * (a / norm);
      }
      for (std::size_t k = 0; k < nb; ++k) {
        if (blocks[k].size != 2) continue;
        const Eigen::Index ck = column[k];
        const MatrixX<Scalar> N = place_complement(out.X, {ck, ck + 1});
        // With u, v spanning the complement of the other columns and x = S a (|a| = 1):
        // det X = det[others, u, v] * Im(conj(u'x) v'x) = ... * a^H H a, where
        // H = (p q^H - q p^H) / (2i), p = S^H u, q = S^H v, is Hermitian. The best a is the
        // eigenvector of H for its eigenvalue of largest modulus [TY96].
        const Eigen::Matrix<C, Eigen::Dynamic, 1> p =
            S_complex[k].adjoint() * N.col(0).template cast<C>();
        const Eigen::Matrix<C, Eigen::Dynamic, 1> q =
            S_complex[k].adjoint() * N.col(1).template cast<C>();
        PlaceComplexMatrix<Scalar> H = (p * q.adjoint() - q * p.adjoint()) * C(0, Scalar(-0.5));
        H = (H + H.adjoint()).eval() * Scalar(0.5);
        Eigen::SelfAdjointEigenSolver<PlaceComplexMatrix<Scalar>> es(H);
        if (es.info() != Eigen::Success) continue;
        const auto& ev = es.eigenvalues();
        Eigen::Index best = 0;
        for (Eigen::Index i = 1; i < ev.size(); ++i) {
          if (std::abs(ev(i)) > std::abs(ev(best))) best = i;
        }
        if (std::abs(ev(best)) > Scalar(0)) {
          const Eigen::Matrix<C, Eigen::Dynamic, 1> x = S_complex[k] * es.eigenvectors().col(best);
          out.X.col(ck) = x.real();
          out.X.col(ck + 1) = x.imag();
        }
      }
      out.iterations = it + 1;
      const Scalar det_new = place_abs_determinant(out.X);
      if (det_new > Scalar(0) && det_new - det_old <= tolerance * det_new) {
        out.converged = true;
        break;
      }
      det_old = det_new;
    }
  }

  // Condition number of the (complex) eigenvector matrix with unit columns: the robustness
  // measure of [KNV85] (kappa_2(X) bounds every eigenvalue's sensitivity).
  PlaceComplexMatrix<Scalar> Xc(n, n);
  for (std::size_t k = 0; k < nb; ++k) {
    const Eigen::Index ck = column[k];
    if (blocks[k].size == 1) {
      const Scalar nrm = out.X.col(ck).norm();
      Xc.col(ck) = (out.X.col(ck) / (nrm > Scalar(0) ? nrm : Scalar(1))).template cast<C>();
    } else {
      Eigen::Matrix<C, Eigen::Dynamic, 1> x(n);
      x.real() = out.X.col(ck);
      x.imag() = out.X.col(ck + 1);
      const Scalar nrm = x.norm();
      if (nrm > Scalar(0)) x /= nrm;
      Xc.col(ck) = x;
      Xc.col(ck + 1) = x.conjugate();
    }
  }
  if (n > 0) {
    Eigen::JacobiSVD<PlaceComplexMatrix<Scalar>> svd(Xc);
    const auto& s = svd.singularValues();
    out.condition_number =
        s(n - 1) > Scalar(0) ? s(0) / s(n - 1) : std::numeric_limits<Scalar>::infinity();
  } else {
    out.condition_number = Scalar(1);
  }
  return out;
}

}  // namespace tiltctl::detail
