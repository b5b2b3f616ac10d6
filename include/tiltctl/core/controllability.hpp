#pragma once

/// \file
/// Controllability and observability: Kalman matrices, numerical ranks, and the
/// Popov–Belevitch–Hautus (PBH) eigenvalue tests for stabilizability and detectability.

#include <cmath>
#include <complex>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "tiltctl/core/c2d.hpp"
#include "tiltctl/core/detail/balance.hpp"
#include "tiltctl/core/types.hpp"

namespace tiltctl {

/// Time domain of a model: decides which eigenvalues are "unstable" in the PBH tests.
enum class TimeDomain : std::uint8_t {
  Continuous,  ///< unstable: Re(lambda) >= 0; marginal: Re(lambda) = 0
  Discrete,    ///< unstable: |lambda| >= 1;   marginal: |lambda| = 1
};

/// Tolerances of the rank tests.
template <class Scalar>
struct RankTolerance {
  /// Relative tolerance of the PBH test: a mode is lost when the smallest singular value of
  /// [A - lambda I, B] of the balanced pair (docs/control.md; B's columns at unit norm) is
  /// below `pbh * max(1, ||A||)`, A balanced.
  Scalar pbh = Scalar(100) * std::pow(Eigen::NumTraits<Scalar>::epsilon(), Scalar(2) / Scalar(3));
  /// A mode counts as "on the boundary" (unit circle / imaginary axis) within this distance.
  Scalar boundary = std::sqrt(Eigen::NumTraits<Scalar>::epsilon());
};

/// Kalman controllability matrix [B, AB, ..., A^(n-1) B]   (n×(n·m)).
template <class DerivedA, class DerivedB>
MatrixX<typename DerivedA::Scalar> controllability_matrix(const Eigen::MatrixBase<DerivedA>& A,
                                                          const Eigen::MatrixBase<DerivedB>& B) {
  const Eigen::Index n = A.rows(), m = B.cols();
  MatrixX<typename DerivedA::Scalar> Co(n, n * m);
  if (n == 0 || m == 0) return Co;
  Co.leftCols(m) = B;
  for (Eigen::Index k = 1; k < n; ++k) Co.middleCols(k * m, m) = A * Co.middleCols((k - 1) * m, m);
  return Co;
}

/// Kalman observability matrix [C; CA; ...; C A^(n-1)]   ((n·p)×n).
template <class DerivedA, class DerivedC>
MatrixX<typename DerivedA::Scalar> observability_matrix(const Eigen::MatrixBase<DerivedA>& A,
                                                        const Eigen::MatrixBase<DerivedC>& C) {
  return controllability_matrix(A.transpose(), C.transpose()).transpose();
}

/// Numerical rank: singular values above `rel_tol * sigma_max` (default n·eps·sigma_max).
template <class Derived>
Eigen::Index numerical_rank(const Eigen::MatrixBase<Derived>& M,
                            typename Derived::Scalar rel_tol = typename Derived::Scalar(-1)) {
  using Scalar = typename Derived::Scalar;
  if (M.size() == 0) return 0;
  Eigen::JacobiSVD<MatrixX<Scalar>> svd(M);
  const auto& s = svd.singularValues();
  if (rel_tol < Scalar(0)) {
    rel_tol = Scalar(std::max(M.rows(), M.cols())) * Eigen::NumTraits<Scalar>::epsilon();
  }
  Eigen::Index r = 0;
  for (Eigen::Index i = 0; i < s.size(); ++i) r += (s(i) > rel_tol * s(0)) ? 1 : 0;
  return r;
}

/// One eigenvalue of A that a PBH test found uncontrollable (or unobservable).
template <class Scalar>
struct LostMode {
  std::complex<Scalar> eigenvalue;  ///< the mode
  Scalar sigma_min;                 ///< smallest singular value of the PBH matrix (scaled)
};

namespace detail {
/// Computed eigenvalues of a defective (Jordan) block of size k scatter by ~eps^(1/k) around the
/// true one, which puts the PBH matrix at each of them ~1e-8 away from singular; their mean is
/// accurate to ~eps. Eigenvalues closer than this radius are tested at their mean as well.
template <class W>
W cluster_radius(W scale) {
  return W(10) * std::pow(Eigen::NumTraits<W>::epsilon(), W(0.25)) * scale;
}

/// The eigenvalues themselves plus the mean of every cluster of nearby eigenvalues.
template <class W, class Eigenvalues>
std::vector<std::complex<W>> pbh_candidates(const Eigenvalues& ev, W scale) {
  std::vector<std::complex<W>> out(ev.data(), ev.data() + ev.size());
  const W r = cluster_radius<W>(scale);
  for (Eigen::Index i = 0; i < ev.size(); ++i) {
    std::complex<W> sum(0, 0);
    int count = 0;
    for (Eigen::Index j = 0; j < ev.size(); ++j) {
      if (std::abs(ev(j) - ev(i)) <= r) {
        sum += ev(j);
        ++count;
      }
    }
    if (count < 2) continue;
    const std::complex<W> mean = sum / W(count);
    bool seen = false;
    for (const auto& c : out)
      seen = seen || std::abs(c - mean) <= W(8) * Eigen::NumTraits<W>::epsilon() * scale;
    if (!seen) out.push_back(mean);
  }
  return out;
}
}  // namespace detail

/// PBH test: the eigenvalues lambda of A, for which `select(lambda)` holds, whose
/// [A - lambda I, B] loses rank (i.e. that the input cannot move).
/// \param select predicate on std::complex<Scalar>: which modes matter
template <class Scalar, class Select>
std::vector<LostMode<Scalar>> uncontrollable_modes(const MatrixX<Scalar>& A,
                                                   const MatrixX<Scalar>& B, Select select,
                                                   const RankTolerance<Scalar>& tol = {}) {
  using W = detail::DesignScalar<Scalar>;
  using Complex = std::complex<W>;
  std::vector<LostMode<Scalar>> lost;
  const Eigen::Index n = A.rows();
  if (n == 0) return lost;
  // Balance first (a diagonal similarity by powers of two, exact): the rank of
  // [A - lambda I, B] does not depend on the units of x and u, the conditioning of its
  // numerical test does (a state in units x1e6 makes A's entries 1e6 apart; Bd of a 50 Hz
  // model has entries of 1e-6 next to ones in Ad).
  const MatrixX<W> A0 = A.template cast<W>();
  MatrixX<W> B0 = B.template cast<W>();
  for (Eigen::Index j = 0; j < B0.cols(); ++j) {  // exactly, so that B's units cannot matter
    const W c = B0.col(j).cwiseAbs().sum();
    if (c > W(0)) B0.col(j) /= c;
  }
  const detail::Balance<W> bal = detail::balance_pair<W>(A0, B0);
  const MatrixX<W> Aw = bal.d.cwiseInverse().asDiagonal() * A0 * bal.d.asDiagonal();
  const MatrixX<W> Bb = bal.d.cwiseInverse().asDiagonal() * B0 * bal.e.asDiagonal();
  // Then B's columns at unit 2-norm (rank-neutral), the scale the tolerance refers to.
  MatrixX<W> Bs(n, B.cols());
  Eigen::Index kept = 0;
  for (Eigen::Index j = 0; j < B.cols(); ++j) {
    const W nj = Bb.col(j).norm();
    if (nj > W(0)) Bs.col(kept++) = Bb.col(j) / nj;
  }
  Bs.conservativeResize(n, kept);
  const W scale = std::max(W(1), Aw.norm());
  Eigen::EigenSolver<MatrixX<W>> es(Aw, false);
  const std::vector<Complex> candidates = detail::pbh_candidates<W>(es.eigenvalues(), scale);
  for (const Complex& lambda : candidates) {
    const std::complex<Scalar> l(static_cast<Scalar>(lambda.real()),
                                 static_cast<Scalar>(lambda.imag()));
    // Conjugate partners give the same answer; test each pair once.
    if (lambda.imag() < W(0) || !select(l)) continue;
    Eigen::Matrix<Complex, Eigen::Dynamic, Eigen::Dynamic> P(n, n + kept);
    P.leftCols(n) = Aw.template cast<Complex>();
    P.leftCols(n).diagonal().array() -= lambda;
    P.rightCols(kept) = Bs.template cast<Complex>();
    Eigen::JacobiSVD<Eigen::Matrix<Complex, Eigen::Dynamic, Eigen::Dynamic>> svd(P);
    const W smin = svd.singularValues()(n - 1);
    if (smin > W(tol.pbh) * scale) continue;
    // One report per mode: a cluster mean and its members name the same mode.
    bool known = false;
    for (const auto& m : lost) {
      known = known || std::abs(std::complex<W>(W(m.eigenvalue.real()), W(m.eigenvalue.imag())) -
                                lambda) <= detail::cluster_radius<W>(scale);
    }
    if (!known) lost.push_back({l, static_cast<Scalar>(smin / scale)});
  }
  return lost;
}

/// Modes of A that are unstable in `domain` (|lambda| >= 1, or Re >= 0) and cannot be moved
/// by B. Empty when (A, B) is stabilizable.
template <class DerivedA, class DerivedB>
std::vector<LostMode<typename DerivedA::Scalar>> unstabilizable_modes(
    const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedB>& B, TimeDomain domain,
    const RankTolerance<typename DerivedA::Scalar>& tol = {}) {
  using Scalar = typename DerivedA::Scalar;
  const Scalar margin = tol.boundary;
  auto unstable = [domain, margin](std::complex<Scalar> l) {
    return domain == TimeDomain::Discrete ? std::abs(l) >= Scalar(1) - margin : l.real() >= -margin;
  };
  return uncontrollable_modes<Scalar>(detail::to_dynamic(A), detail::to_dynamic(B), unstable, tol);
}

/// Modes of A that are unstable in `domain` and invisible to C. Empty when (A, C) is
/// detectable.
template <class DerivedA, class DerivedC>
std::vector<LostMode<typename DerivedA::Scalar>> undetectable_modes(
    const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedC>& C, TimeDomain domain,
    const RankTolerance<typename DerivedA::Scalar>& tol = {}) {
  return unstabilizable_modes(A.transpose(), C.transpose(), domain, tol);
}

/// True when every unstable mode of A can be moved by B (PBH).
template <class DerivedA, class DerivedB>
bool is_stabilizable(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedB>& B,
                     TimeDomain domain) {
  return unstabilizable_modes(A, B, domain).empty();
}

/// True when every unstable mode of A shows in y = C x (PBH).
template <class DerivedA, class DerivedC>
bool is_detectable(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedC>& C,
                   TimeDomain domain) {
  return undetectable_modes(A, C, domain).empty();
}

/// True when every mode of A can be moved by B (PBH over all eigenvalues).
template <class DerivedA, class DerivedB>
bool is_controllable(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedB>& B) {
  using Scalar = typename DerivedA::Scalar;
  return uncontrollable_modes<Scalar>(detail::to_dynamic(A), detail::to_dynamic(B),
                                      [](std::complex<Scalar>) { return true; })
      .empty();
}

/// True when every mode of A shows in y = C x (PBH over all eigenvalues).
template <class DerivedA, class DerivedC>
bool is_observable(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedC>& C) {
  return is_controllable(A.transpose(), C.transpose());
}

}  // namespace tiltctl
