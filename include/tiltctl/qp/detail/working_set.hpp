#pragma once

/// \file
/// The working set of the dual active-set solver: which constraints are in it, on which side,
/// their multipliers and shifted bounds, and the LDL' factor of their Gram matrix
/// G_W = C_W H^{-1} C_W', kept current by append / remove updates (ldl_factor.hpp).
///
/// Entry p holds constraint index(p) (i < n: bound i; n + j: row j), sense(p) (+1 upper,
/// -1 lower, 0 equality: free sign), lambda(p) and d(p) (the bound in least-distance
/// variables). position(r) is the entry of constraint r, or -1.

#include <Eigen/Core>

#include "tiltctl/core/types.hpp"
#include "tiltctl/qp/detail/dual_gram.hpp"
#include "tiltctl/qp/detail/ldl_factor.hpp"

namespace tiltctl::qp::detail {

/// \tparam Nv variables, \tparam Nc rows (either may be Eigen::Dynamic).
template <class Scalar, int Nv, int Nc>
struct WorkingSet {
  using Index = Eigen::Index;
  static constexpr int kCap = Nv == Eigen::Dynamic ? Eigen::Dynamic : Nv + 1;
  static constexpr int kRows = tiltctl::detail::add_sizes(Nv, Nc);
  using VecCap = Vector<Scalar, kCap>;
  using IntCap = Eigen::Matrix<Index, kCap, 1>;
  using IntRows = Eigen::Matrix<Index, kRows, 1>;
  using VecRows = Vector<Scalar, kRows>;

  LdlFactor<Scalar, kCap> factor;  ///< LDL' of G_W (capacity n + 1: one dependent row)
  IntCap index;                    ///< (<= n+1) constraint of each entry
  IntCap sense;                    ///< (<= n+1) +1 upper, -1 lower, 0 equality
  VecCap lambda;                   ///< (<= n+1) multipliers: the dual iterate
  VecCap lambda_star;              ///< (<= n+1) stationary point of the working set
  VecCap d;                        ///< (<= n+1) shifted bounds
  VecCap scratch;                  ///< (<= n+1)
  IntRows position;                ///< (n+m) entry of each constraint, -1 when outside
  IntRows excluded;                ///< (n+m) 1: found redundant during this solve
  VecRows gamma;                   ///< (n+m) diagonal of G, ||m_r||^2
  VecCap z;                        ///< L^{-1} (-d), valid for the first z_valid entries
  Index z_valid = 0;
  Index n = 0;

  /// Design time: sizes the storage for n variables and m rows; empty set.
  void resize(const DualGram<Scalar, Nv, Nc>& gram) {
    n = gram.n();
    const Index rows = gram.n() + gram.m();
    factor.resize(n + 1);
    index.setZero(n + 1);
    sense.setZero(n + 1);
    lambda.setZero(n + 1);
    lambda_star.setZero(n + 1);
    d.setZero(n + 1);
    scratch.setZero(n + 1);
    z.setZero(n + 1);
    z_valid = 0;
    position.setConstant(rows, -1);
    excluded.setZero(rows);
    gamma.resize(rows);
    for (Index r = 0; r < rows; ++r) gamma(r) = gram.gram(r, r);
  }

  Index size() const noexcept { return factor.size(); }

  void clear() noexcept {
    for (Index p = 0; p < size(); ++p) position(index(p)) = -1;
    factor.clear();
    z_valid = 0;
  }

  /// The shifted bounds d changed (a new solve): the cached forward substitution is stale.
  void bounds_changed() noexcept { z_valid = 0; }

  /// lambda_star = -G_W^{-1} d, the stationary point of the working set. The forward
  /// substitution z = L^{-1}(-d) is kept between calls (in the manner of DAQP): an appended
  /// entry costs one row of it, a removal at p recomputes the rows from p on; the back
  /// substitution is O(k^2).
  void stationary_point() noexcept {
    const Index k = size();
    for (Index p = z_valid; p < k; ++p) z(p) = -d(p);
    factor.forward_rows(z, z_valid);
    z_valid = k;
    lambda_star.head(k) = z.head(k);
    factor.back_solve(lambda_star);
  }

  /// Appends constraint r on side s with multiplier lam and shifted bound dr. Returns false
  /// when its normal depends linearly on the set (pivot below tol * ||m_r||^2, or n rows are
  /// already in): the factor then holds it as a singular last row. O(k^2).
  bool append(const DualGram<Scalar, Nv, Nc>& gram, Index r, Index s, Scalar lam, Scalar dr,
              Scalar tol) noexcept {
    const Index k = size();
    for (Index p = 0; p < k; ++p) scratch(p) = gram.gram(index(p), r);
    const Scalar dk = factor.append(scratch, gamma(r));
    index(k) = r;
    sense(k) = s;
    lambda(k) = lam;
    d(k) = dr;
    position(r) = k;
    return k < n && dk > tol * gamma(r);
  }

  /// Drops the last entry. O(1).
  void pop_back() noexcept {
    position(index(size() - 1)) = -1;
    factor.pop_back();
    if (z_valid > size()) z_valid = size();
  }

  /// Removes entry p (factor downdate, entries after p shift down). O((k-p)^2 + k).
  void remove(Index p) noexcept {
    position(index(p)) = -1;
    factor.remove(p);
    if (z_valid > p) z_valid = p;
    const Index k = size();
    for (Index q = p; q < k; ++q) {
      index(q) = index(q + 1);
      sense(q) = sense(q + 1);
      lambda(q) = lambda(q + 1);
      d(q) = d(q + 1);
      position(index(q)) = q;
    }
  }

  /// Rebuilds the factor from scratch (the cycling guard). An entry found dependent on the
  /// entries before it leaves the set; its multiplier becomes 0, which keeps the dual iterate
  /// feasible. O(k^3).
  void refactorise(const DualGram<Scalar, Nv, Nc>& gram, Scalar tol) noexcept {
    const Index k = size();
    factor.clear();
    z_valid = 0;
    Index kept = 0;
    for (Index p = 0; p < k; ++p) {
      const Index r = index(p);
      for (Index q = 0; q < kept; ++q) scratch(q) = gram.gram(index(q), r);
      const Scalar dk = factor.append(scratch, gamma(r));
      if (!(kept < n && dk > tol * gamma(r))) {
        factor.pop_back();
        position(r) = -1;
        continue;
      }
      index(kept) = r;
      sense(kept) = sense(p);
      lambda(kept) = lambda(p);
      d(kept) = d(p);
      position(r) = kept;
      ++kept;
    }
  }

  /// True when some pivot is small relative to its row (G_W ill-conditioned).
  bool ill_conditioned() const noexcept {
    for (Index p = 0; p < size(); ++p)
      if (factor.d(p) < Scalar(1e-6) * gamma(index(p))) return true;
    return false;
  }
};

}  // namespace tiltctl::qp::detail
