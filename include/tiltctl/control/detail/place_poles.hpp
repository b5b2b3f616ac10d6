#pragma once

/// \file
/// Helpers of pole placement that do not depend on the method: sorting a requested spectrum
/// into real poles and conjugate pairs, counting repetitions, the PBH controllability test,
/// and the optimal matching of a computed spectrum to a requested one (the verification step).
/// Not part of the public API.

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"

namespace tiltctl::detail {

/// One block of the closed-loop spectrum in real form: a real pole (size 1) or a conjugate pair
/// lambda, conj(lambda) with Im(lambda) > 0 (size 2, realised as the 2x2 block
/// [[re, im], [-im, re]]).
template <class Scalar>
struct PlacePoleBlock {
  std::complex<Scalar> lambda;   ///< the pole (Im > 0 for a pair)
  int size = 1;                  ///< 1 (real) or 2 (pair)
  int occurrence = 0;            ///< how many equal blocks come before this one (0-based)
  Eigen::Index first_index = 0;  ///< index in the caller's poles vector (for messages)
};

/// Relative tolerance under which two poles count as equal, a pole as real and two poles as a
/// conjugate pair: sqrt(eps) relative to max(1, |lambda|). Poles that close give nearly
/// parallel eigenvector subspaces anyway, so treating them as repeated is the honest answer.
/// `eps` is the machine epsilon of the caller's scalar type (float input computed in double
/// is still only float-accurate data).
template <class Scalar>
Scalar place_cluster_tolerance(Scalar eps) {
  return std::sqrt(eps);
}

template <class Scalar>
Scalar place_pole_scale(const std::complex<Scalar>& z) {
  return std::max(Scalar(1), std::abs(z));
}

/// Checks that every pole is finite and that the non-real ones come in conjugate pairs, and
/// sorts them into real poles first, then pairs (the real-form eigenvector matrix is laid out
/// in that order). Returns an empty string or the reason, naming `name` and the index.
template <class Scalar>
std::string place_group_poles(const char* name, const ComplexVectorX<Scalar>& poles,
                              std::vector<PlacePoleBlock<Scalar>>& blocks, Scalar eps) {
  blocks.clear();
  const Scalar tol = place_cluster_tolerance(eps);
  const Eigen::Index n = poles.size();
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto re = static_cast<double>(poles(i).real());
    const auto im = static_cast<double>(poles(i).imag());
    if (!std::isfinite(re) || !std::isfinite(im)) {
      return format("%s(%ld) = %g%+gi is not finite; every pole must be a finite number", name,
                    static_cast<long>(i), re, im);
    }
  }
  std::vector<bool> used(static_cast<std::size_t>(n), false);
  std::vector<PlacePoleBlock<Scalar>> pairs;
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    if (used[ui]) continue;
    const std::complex<Scalar> p = poles(i);
    const Scalar scale = place_pole_scale(p);
    if (std::abs(p.imag()) <= tol * scale) {
      used[ui] = true;
      blocks.push_back({std::complex<Scalar>(p.real(), Scalar(0)), 1, 0, i});
      continue;
    }
    // Look for the partner: the unused pole closest to conj(p).
    Eigen::Index best = -1;
    Scalar best_dist = std::numeric_limits<Scalar>::infinity();
    for (Eigen::Index j = i + 1; j < n; ++j) {
      if (used[static_cast<std::size_t>(j)]) continue;
      const Scalar d = std::abs(poles(j) - std::conj(p));
      if (d < best_dist) {
        best_dist = d;
        best = j;
      }
    }
    if (best < 0 || best_dist > tol * scale) {
      return format(
          "%s(%ld) = %g%+gi has no complex-conjugate partner %g%+gi in %s; complex poles must "
          "come in conjugate pairs so that the gain is real",
          name, static_cast<long>(i), static_cast<double>(p.real()), static_cast<double>(p.imag()),
          static_cast<double>(p.real()), static_cast<double>(-p.imag()), name);
    }
    used[ui] = true;
    used[static_cast<std::size_t>(best)] = true;
    // The pair is realised exactly conjugate: average the two given values.
    const std::complex<Scalar> q = poles(best);
    const Scalar re = (p.real() + q.real()) / Scalar(2);
    const Scalar im = (std::abs(p.imag()) + std::abs(q.imag())) / Scalar(2);
    pairs.push_back({std::complex<Scalar>(re, im), 2, 0, i});
  }
  blocks.insert(blocks.end(), pairs.begin(), pairs.end());
  // Occurrence numbers: repeated poles must start from different eigenvector candidates.
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    int occ = 0;
    for (std::size_t j = 0; j < k; ++j) {
      if (blocks[j].size == blocks[k].size && std::abs(blocks[j].lambda - blocks[k].lambda) <=
                                                  tol * place_pole_scale(blocks[k].lambda)) {
        ++occ;
      }
    }
    blocks[k].occurrence = occ;
  }
  return {};
}

/// Largest multiplicity among the blocks (a pair counts once for lambda and once for its
/// conjugate, which are different eigenvalues), and the block that has it.
template <class Scalar>
int place_max_multiplicity(const std::vector<PlacePoleBlock<Scalar>>& blocks, std::size_t* which) {
  int best = 0;
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    if (blocks[k].occurrence + 1 > best) {
      best = blocks[k].occurrence + 1;
      if (which != nullptr) *which = k;
    }
  }
  return best;
}

/// Numerical rank of M: singular values above max(rows, cols) * eps * sigma_max * 100.
template <class Scalar>
Eigen::Index place_numerical_rank(const MatrixX<Scalar>& M, Scalar eps,
                                  Scalar* sigma_min_over_max = nullptr) {
  if (M.size() == 0) {
    if (sigma_min_over_max != nullptr) *sigma_min_over_max = Scalar(0);
    return 0;
  }
  Eigen::JacobiSVD<MatrixX<Scalar>> svd(M);
  const auto& s = svd.singularValues();
  const Scalar smax = s(0);
  const Scalar tol = Scalar(100) * static_cast<Scalar>(std::max(M.rows(), M.cols())) * eps * smax;
  Eigen::Index r = 0;
  for (Eigen::Index i = 0; i < s.size(); ++i) {
    if (s(i) > tol) ++r;
  }
  if (sigma_min_over_max != nullptr) {
    *sigma_min_over_max = smax > Scalar(0) ? s(s.size() - 1) / smax : Scalar(0);
  }
  return r;
}

/// Optimal (bottleneck) matching of `computed` to `requested`: the assignment that minimises
/// the largest relative mismatch |mu_i - lambda_j| / max(1, |lambda_j|), found by bisection over
/// the sorted costs with Kuhn's augmenting-path bipartite matching at each threshold
/// (O(n^3 log n), n is small here). Returns that largest mismatch; `worst_index` receives the
/// requested pole it belongs to. Both vectors must have the same size.
template <class Scalar>
Scalar place_matched_pole_error(const ComplexVectorX<Scalar>& computed,
                                const ComplexVectorX<Scalar>& requested,
                                Eigen::Index* worst_index = nullptr) {
  const Eigen::Index n = requested.size();
  if (n == 0 || computed.size() != n) {
    return n == 0 ? Scalar(0) : std::numeric_limits<Scalar>::infinity();
  }
  const auto un = static_cast<std::size_t>(n);
  MatrixX<Scalar> cost(n, n);  // cost(i, j): computed i against requested j
  std::vector<Scalar> values;
  values.reserve(un * un);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      cost(i, j) = std::abs(computed(i) - requested(j)) / place_pole_scale(requested(j));
      values.push_back(cost(i, j));
    }
  }
  std::sort(values.begin(), values.end());
  std::vector<long> match_of_requested(un, -1);
  std::vector<char> seen(un, 0);
  // Kuhn's algorithm: can every computed pole be matched using only edges with cost <= t?
  auto try_match = [&](auto&& self, Eigen::Index i, Scalar t) -> bool {
    for (Eigen::Index j = 0; j < n; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      if (cost(i, j) > t || seen[uj] != 0) continue;
      seen[uj] = 1;
      if (match_of_requested[uj] < 0 || self(self, match_of_requested[uj], t)) {
        match_of_requested[uj] = static_cast<long>(i);
        return true;
      }
    }
    return false;
  };
  auto perfect = [&](Scalar t) -> bool {
    std::fill(match_of_requested.begin(), match_of_requested.end(), -1);
    for (Eigen::Index i = 0; i < n; ++i) {
      std::fill(seen.begin(), seen.end(), 0);
      if (!try_match(try_match, i, t)) return false;
    }
    return true;
  };
  std::size_t lo = 0;
  std::size_t hi = values.size() - 1;  // the largest cost always admits a perfect matching
  while (lo < hi) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (perfect(values[mid])) {
      hi = mid;
    } else {
      lo = mid + 1;
    }
  }
  const Scalar t = values[lo];
  perfect(t);
  Scalar worst = Scalar(0);
  for (std::size_t j = 0; j < un; ++j) {
    const Scalar c = cost(match_of_requested[j], static_cast<Eigen::Index>(j));
    if (c >= worst) {
      worst = c;
      if (worst_index != nullptr) *worst_index = static_cast<Eigen::Index>(j);
    }
  }
  return worst;
}

/// Eigenvalues of a real square matrix as a complex vector (empty on failure, with ok = false).
template <class Scalar>
ComplexVectorX<Scalar> place_eigenvalues(const MatrixX<Scalar>& M, bool* ok) {
  if (M.rows() == 0) {
    *ok = true;
    return ComplexVectorX<Scalar>(0);
  }
  Eigen::EigenSolver<MatrixX<Scalar>> es(M, false);
  *ok = es.info() == Eigen::Success;
  return *ok ? ComplexVectorX<Scalar>(es.eigenvalues()) : ComplexVectorX<Scalar>(0);
}

/// Expands the grouped blocks back into the full requested spectrum (pairs as lambda, conj).
template <class Scalar>
ComplexVectorX<Scalar> place_spectrum(const std::vector<PlacePoleBlock<Scalar>>& blocks,
                                      Eigen::Index n) {
  ComplexVectorX<Scalar> out(n);
  Eigen::Index k = 0;
  for (const auto& b : blocks) {
    out(k++) = b.lambda;
    if (b.size == 2) out(k++) = std::conj(b.lambda);
  }
  return out;
}

}  // namespace tiltctl::detail
