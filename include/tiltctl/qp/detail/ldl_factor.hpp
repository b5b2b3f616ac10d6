#pragma once

/// \file
/// LDL' factor of the Gram matrix G_W = M_W M_W' of the working set of the dual active-set
/// solver, with the O(k^2) append / remove updates that keep it current between iterations
/// (Gill, Golub, Murray & Saunders 1974, "Methods for modifying matrix factorizations",
/// method C1 for the rank-one update that a row deletion induces).
///
/// Storage is a fixed-capacity square (capacity = Nv + 1, since a singular working set may
/// momentarily hold one row more than there are variables), column-major so that the inner
/// loops of the triangular solves and of the update run down contiguous columns.

#include <cstddef>
#include <cstring>

#include <Eigen/Core>

#include "tiltctl/core/types.hpp"

namespace tiltctl::qp::detail {

/// L (unit lower triangular, k×k) and D (k) with G_W = L D L'.
/// \tparam Cap capacity in rows (Nv + 1), or Eigen::Dynamic (then sized by resize()).
template <class Scalar, int Cap>
class LdlFactor {
 public:
  using Index = Eigen::Index;
  using VectorK = Vector<Scalar, Cap>;

  /// Design time: sizes the storage for up to `capacity` rows (no-op for fixed Cap).
  void resize(Index capacity) {
    L_.setZero(capacity, capacity);
    D_.setZero(capacity);
    w_.setZero(capacity);
    k_ = 0;
  }

  Index size() const noexcept { return k_; }
  Index capacity() const noexcept { return L_.rows(); }
  void clear() noexcept { k_ = 0; }
  Scalar d(Index i) const noexcept { return D_(i); }
  Scalar l(Index i, Index j) const noexcept { return L_(i, j); }

  /// Appends a row. `g` holds, on entry, the k = size() Gram entries m_W(i)' m_new; `gamma`
  /// is ||m_new||^2. `g` is overwritten (it becomes L^{-1} g). Returns the new pivot D_kk,
  /// which is ~0 when m_new depends linearly on the working set. O(k^2).
  template <class Vec>
  Scalar append(Vec& g, Scalar gamma) noexcept {
    const Index k = k_;
    forward(g, k);
    Scalar dk = gamma;
    for (Index c = 0; c < k; ++c) {
      const Scalar lc = g(c) / D_(c);
      L_(k, c) = lc;
      dk -= lc * g(c);
    }
    D_(k) = dk;
    ++k_;
    return dk;
  }

  /// Drops the last row (always valid: the leading block of an LDL' factor is the factor of
  /// the leading block). O(1).
  void pop_back() noexcept { --k_; }

  /// Removes row/column p. The trailing block receives the rank-one update
  /// L22 D22 L22' + d_p l21 l21' (method C1), then rows/columns shift up-left; the shift of
  /// the trailing block is folded into the update (each updated column is written straight
  /// to its new place). O((k-p)^2).
  /// \pre the trailing pivots are positive (the working set is nonsingular).
  void remove(Index p) noexcept {
    const Index k = k_;
    const Index r = k - p - 1;
    for (Index q = 0; q < r; ++q) w_(q) = L_(p + 1 + q, p);
    Scalar a = D_(p);
    for (Index t = 0; t < r; ++t) {
      const Index tt = p + 1 + t;
      const Scalar wt = w_(t);
      const Scalar dn = D_(tt) + a * wt * wt;
      const Scalar b = wt * a / dn;
      a = D_(tt) * a / dn;
      D_(tt - 1) = dn;
      const Index len = r - t - 1;  // rows below tt
      w_.segment(t + 1, len) -= wt * L_.col(tt).segment(tt + 1, len);
      // Column tt-1 below row tt-1 is no longer needed: it takes the updated column tt.
      L_.col(tt - 1).segment(tt, len) =
          L_.col(tt).segment(tt + 1, len) + b * w_.segment(t + 1, len);
    }
    // Shift rows p+1.. of the leading columns up (columns are contiguous: memmove).
    for (Index c = 0; c < p; ++c) {
      Scalar* col = L_.data() + c * L_.rows();
      std::memmove(col + p, col + p + 1, sizeof(Scalar) * static_cast<std::size_t>(r));
    }
    --k_;
  }

  /// Solves L D L' x = rhs in place (k = size() entries). O(k^2).
  template <class Vec>
  void solve_in_place(Vec& x) const noexcept {
    const Index k = k_;
    forward(x, k);
    x.head(k).array() /= D_.head(k).array();
    back_substitute(x, k);
  }

  /// The null direction of a working set whose last row is dependent on the others:
  /// p with L' p = 0 restricted to the leading block and p_{k-1} = last, i.e.
  /// p_W = -last * L11^{-T} l (then M_W' p = 0 up to D_kk). O(k^2).
  /// (The same as solving L' p = last * e_k.)
  template <class Vec>
  void singular_direction(Vec& p, Scalar last) const noexcept {
    const Index k = k_;
    p.head(k - 1).setZero();
    p(k - 1) = last;
    back_substitute(p, k);
  }

  /// Row-oriented forward substitution L z = rhs for rows from..k-1, where z holds the rhs in
  /// those rows and the solution in rows 0..from-1 (a prefix kept from an earlier call).
  /// A few rows are done row by row; a longer run takes one matrix-vector product for the
  /// known prefix and a blocked triangular solve for the rest.
  template <class Vec>
  void forward_rows(Vec& z, Index from) const noexcept {
    const Index rows = k_ - from;
    if (rows <= 2 || k_ < kBlockedFrom) {
      for (Index i = from; i < k_; ++i) {
        Scalar s = z(i);
        for (Index c = 0; c < i; ++c) s -= L_(i, c) * z(c);
        z(i) = s;
      }
      return;
    }
    if (from > 0) z.segment(from, rows).noalias() -= L_.block(from, 0, rows, from) * z.head(from);
    L_.block(from, from, rows, rows)
        .template triangularView<Eigen::UnitLower>()
        .solveInPlace(z.segment(from, rows));
  }

  /// x = L^{-T} D^{-1} z in place (the second half of solve_in_place). O(k^2).
  template <class Vec>
  void back_solve(Vec& x) const noexcept {
    x.head(k_).array() /= D_.head(k_).array();
    back_substitute(x, k_);
  }

 private:
  /// From this size on, the triangular solves use Eigen's blocked kernels (panels of
  /// matrix-vector products, which load each vector entry once per panel, not once per
  /// column); below it their set-up costs more than it saves.
  static constexpr Index kBlockedFrom = 16;

  /// L z = g in place, column oriented (axpy down contiguous columns).
  template <class Vec>
  void forward(Vec& g, Index k) const noexcept {
    if (k >= kBlockedFrom) {
      L_.topLeftCorner(k, k).template triangularView<Eigen::UnitLower>().solveInPlace(g.head(k));
      return;
    }
    for (Index c = 0; c + 1 < k; ++c) {
      const Index len = k - c - 1;
      g.segment(c + 1, len) -= g(c) * L_.col(c).segment(c + 1, len);
    }
  }

  /// L' x = y in place, row oriented over L' (dot products down contiguous columns of L).
  template <class Vec>
  void back_substitute(Vec& x, Index k) const noexcept {
    if (k >= kBlockedFrom) {
      L_.topLeftCorner(k, k).transpose().template triangularView<Eigen::UnitUpper>().solveInPlace(
          x.head(k));
      return;
    }
    for (Index i = k - 2; i >= 0; --i) {
      const Index len = k - i - 1;
      if (len < 16) {  // short: a plain loop beats the set-up of a vectorised reduction
        const Scalar* l = L_.data() + i * L_.rows() + i + 1;
        Scalar s0 = Scalar(0), s1 = Scalar(0);
        Index q = 0;
        for (; q + 1 < len; q += 2) {
          s0 += l[q] * x(i + 1 + q);
          s1 += l[q + 1] * x(i + 2 + q);
        }
        if (q < len) s0 += l[q] * x(i + 1 + q);
        x(i) -= s0 + s1;
      } else {
        x(i) -= L_.col(i).segment(i + 1, len).dot(x.segment(i + 1, len));
      }
    }
  }

  Matrix<Scalar, Cap, Cap> L_;  ///< (Cap×Cap) unit lower triangular, strict lower part used
  VectorK D_;                   ///< (Cap) pivots
  VectorK w_;                   ///< (Cap) scratch of remove()
  Index k_ = 0;                 ///< rows in the factor
};

}  // namespace tiltctl::qp::detail
