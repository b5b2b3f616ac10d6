#pragma once

/// \file
/// What the dual active-set solver precomputes from H and A alone (setup() time).
///
/// In the least-distance form (u = L'x + L^{-1} f, H = L L') constraint r has the normal
/// m_r = L^{-1} c_r (c_r = e_i for bound i, a_j for row j), and everything the dual iteration
/// needs is made of inner products of those normals: the dual Hessian
///   G = M M' = C H^{-1} C'          (entries m_r' m_s),
/// and the primal point of a dual iterate lambda,
///   x = x_unc - H^{-1} C_W' lambda,   C x = C x_unc - G(:, W) lambda,   x_unc = -H^{-1} f.
/// So instead of the normals we store the blocks of G and of H^{-1} C': H^{-1} (bounds-bounds),
/// H^{-1} A' and A H^{-1} (bounds-rows), A H^{-1} A' (rows-rows). Simple bounds need no rows of
/// their own. One column of each block is contiguous, so an update of x and C x by one
/// working-set entry is two contiguous axpys of lengths n and m.

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "tiltctl/core/status.hpp"
#include "tiltctl/core/types.hpp"

namespace tiltctl::qp::detail {

/// \tparam Nv variables (or Dynamic), \tparam Nc rows (or Dynamic).
template <class Scalar, int Nv, int Nc>
class DualGram {
 public:
  using Index = Eigen::Index;
  using MatrixNvNv = Matrix<Scalar, Nv, Nv>;
  using MatrixNcNv = Matrix<Scalar, Nc, Nv>;
  using MatrixNvNc = Matrix<Scalar, Nv, Nc>;
  using MatrixNcNc = Matrix<Scalar, Nc, Nc>;
  using VectorNv = Vector<Scalar, Nv>;
  using VectorNc = Vector<Scalar, Nc>;
  using VectorRows = Vector<Scalar, tiltctl::detail::add_sizes(Nv, Nc)>;

  /// Design time. Factors H (already checked finite and symmetric; symmetrised here) and
  /// forms the blocks. NonConvex when H is not numerically positive definite.
  Status compute(const MatrixNvNv& H, const MatrixNcNv& A) {
    const Index n = H.rows(), m = A.rows();
    const Scalar eps = std::numeric_limits<Scalar>::epsilon();
    H_ = Scalar(0.5) * H + Scalar(0.5) * H.transpose();  // (H + H' may overflow)
    hmax_ = H_.cwiseAbs().maxCoeff();
    Eigen::LLT<MatrixNvNv> llt(H_);
    if (llt.info() != Eigen::Success) return Status::NonConvex;
    // A pivot at round-off level means H is only semidefinite numerically.
    const Scalar dmin = MatrixNvNv(llt.matrixL()).diagonal().cwiseAbs2().minCoeff();
    if (!(dmin > Scalar(n) * eps * hmax_)) return Status::NonConvex;
    // H^{-1} = L^{-T} L^{-1}, formed from L^{-1} so that it is symmetric to the last bit.
    MatrixNvNv Linv = MatrixNvNv::Identity(n, n);
    llt.matrixL().solveInPlace(Linv);
    // Triangular and symmetric products: half the flops of general ones.
    Hinv_.noalias() = Linv.transpose().template triangularView<Eigen::Upper>() * Linv;
    Hinv_ = Hinv_.template triangularView<Eigen::Lower>();
    Hinv_.template triangularView<Eigen::StrictlyUpper>() = Hinv_.transpose();
    At_ = A.transpose();
    if (m > 0) {
      MatrixNvNc Mt = At_;  // L^{-1} A'
      llt.matrixL().solveInPlace(Mt);
      HinvAt_.noalias() = Linv.transpose().template triangularView<Eigen::Upper>() * Mt;
      AHinv_ = HinvAt_.transpose();
      // (A plain product: rankUpdate() takes a compile-time 1-row Mt' for a vector.)
      AHinvAt_.noalias() = Mt.transpose() * Mt;
    } else {
      HinvAt_.resize(n, 0);
      AHinv_.resize(0, n);
      AHinvAt_.resize(0, 0);
    }
    row_norm_.resize(n + m);
    row_norm1_.resize(n + m);
    for (Index i = 0; i < n; ++i) row_norm_(i) = row_norm1_(i) = Scalar(1);
    for (Index j = 0; j < m; ++j) {
      row_norm_(n + j) = A.row(j).norm();
      row_norm1_(n + j) = A.row(j).template lpNorm<1>();
    }
    n_ = n;
    m_ = m;
    return Status::Ok;
  }

  Index n() const noexcept { return n_; }
  Index m() const noexcept { return m_; }

  /// G(r, s) = m_r' m_s = c_r' H^{-1} c_s.
  Scalar gram(Index r, Index s) const noexcept {
    if (r < n_) return s < n_ ? Hinv_(s, r) : AHinv_(s - n_, r);
    return s < n_ ? HinvAt_(s, r - n_) : AHinvAt_(s - n_, r - n_);
  }

  /// x += alpha H^{-1} c_r and Ax += alpha A H^{-1} c_r.
  void add_column(Index r, Scalar alpha, VectorNv& x, VectorNc& Ax) const noexcept {
    if (r < n_) {
      x += alpha * Hinv_.col(r);
      if (m_ > 0) Ax += alpha * AHinv_.col(r);
    } else {
      x += alpha * HinvAt_.col(r - n_);
      Ax += alpha * AHinvAt_.col(r - n_);
    }
  }

  /// x -= sum_p w(p) H^{-1} c_{r(p)} and Ax -= sum_p w(p) A H^{-1} c_{r(p)} over the k entries
  /// (the primal point of a dual iterate, the dominant cost of an iteration). Four columns
  /// per pass, so that x and Ax are loaded and stored once per four columns, not per column.
  template <class IndexVec, class WeightVec>
  void subtract_columns(const IndexVec& r, const WeightVec& w, Index k, VectorNv& x,
                        VectorNc& Ax) const noexcept {
    using MapNv = Eigen::Map<const VectorNv>;
    using MapNc = Eigen::Map<const VectorNc>;
    Index p = 0;
    for (; p + 4 <= k; p += 4) {
      const Index r0 = r(p), r1 = r(p + 1), r2 = r(p + 2), r3 = r(p + 3);
      const Scalar w0 = w(p), w1 = w(p + 1), w2 = w(p + 2), w3 = w(p + 3);
      x.noalias() -= w0 * MapNv(x_column(r0), n_) + w1 * MapNv(x_column(r1), n_) +
                     w2 * MapNv(x_column(r2), n_) + w3 * MapNv(x_column(r3), n_);
      if (m_ > 0)
        Ax.noalias() -= w0 * MapNc(ax_column(r0), m_) + w1 * MapNc(ax_column(r1), m_) +
                        w2 * MapNc(ax_column(r2), m_) + w3 * MapNc(ax_column(r3), m_);
    }
    for (; p < k; ++p) add_column(r(p), -w(p), x, Ax);
  }

  /// c_r' y.
  Scalar row_dot(Index r, const VectorNv& y) const noexcept {
    return r < n_ ? y(r) : At_.col(r - n_).dot(y);
  }

  /// y += alpha c_r.
  void row_axpy(Index r, Scalar alpha, VectorNv& y) const noexcept {
    if (r < n_)
      y(r) += alpha;
    else
      y += alpha * At_.col(r - n_);
  }

  /// x = -H^{-1} f (symmetric H^{-1}: contiguous column dots).
  void unconstrained(const VectorNv& f, VectorNv& x) const noexcept {
    for (Index i = 0; i < n_; ++i) x(i) = -Hinv_.col(i).dot(f);
  }

  /// y = H^{-1} r.
  void hinv_times(const VectorNv& r, VectorNv& y) const noexcept {
    for (Index i = 0; i < n_; ++i) y(i) = Hinv_.col(i).dot(r);
  }

  /// y = H x.
  void h_times(const VectorNv& x, VectorNv& y) const noexcept {
    for (Index i = 0; i < n_; ++i) y(i) = H_.col(i).dot(x);
  }

  /// Ax = A x, from A itself (exact up to one rounding per term).
  void a_times(const VectorNv& x, VectorNc& Ax) const noexcept {
    for (Index j = 0; j < m_; ++j) Ax(j) = At_.col(j).dot(x);
  }

  /// |a_j|'|x| (the scale of the rounding error of a_j' x).
  Scalar abs_row_dot(Index j, const VectorNv& x) const noexcept {
    return At_.col(j).cwiseAbs().dot(x.cwiseAbs());
  }

  /// ||c_r||: 1 for bounds.
  Scalar row_norm(Index r) const noexcept { return row_norm_(r); }
  /// ||c_r||_1: 1 for bounds.
  Scalar row_norm1(Index r) const noexcept { return row_norm1_(r); }
  /// max |H_ij|.
  Scalar hmax() const noexcept { return hmax_; }

 private:
  /// Start of the contiguous column H^{-1} c_r (n entries) and of A H^{-1} c_r (m entries).
  const Scalar* x_column(Index r) const noexcept {
    return r < n_ ? Hinv_.data() + r * n_ : HinvAt_.data() + (r - n_) * n_;
  }
  const Scalar* ax_column(Index r) const noexcept {
    return r < n_ ? AHinv_.data() + r * m_ : AHinvAt_.data() + (r - n_) * m_;
  }

  Index n_ = 0, m_ = 0;
  MatrixNvNv H_;         ///< (n×n) H, for refinement residuals
  MatrixNvNv Hinv_;      ///< (n×n) H^{-1}: G of bound pairs; column i = H^{-1} e_i
  MatrixNvNc HinvAt_;    ///< (n×m) H^{-1} A'; column j = H^{-1} a_j
  MatrixNcNv AHinv_;     ///< (m×n) A H^{-1}; column i = A H^{-1} e_i
  MatrixNcNc AHinvAt_;   ///< (m×m) A H^{-1} A': G of row pairs
  MatrixNvNc At_;        ///< (n×m) A', for exact row values
  VectorRows row_norm_;  ///< (n+m) ||c_r||
  VectorRows row_norm1_;  ///< (n+m) ||c_r||_1
  Scalar hmax_ = Scalar(0);
};

}  // namespace tiltctl::qp::detail
