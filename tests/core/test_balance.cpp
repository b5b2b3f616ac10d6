// Diagonal balancing and the PBH tests under a change of units: x = T x', u = Tu u', y = Ty y'
// with T, Tu, Ty diagonal over 1e-6..1e6 must not change which modes are lost.

#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <random>
#include <vector>

#include <tiltctl/core/controllability.hpp>
#include <tiltctl/core/detail/balance.hpp>

namespace balance_test {
using Eigen::MatrixXd;
using Eigen::VectorXd;
using tiltctl::TimeDomain;

MatrixXd gaussian(std::mt19937& gen, Eigen::Index r, Eigen::Index c) {
  std::normal_distribution<double> nd(0.0, 1.0);
  MatrixXd M(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) M(i, j) = nd(gen);
  return M;
}

MatrixXd orthogonal(std::mt19937& gen, Eigen::Index n) {
  Eigen::HouseholderQR<MatrixXd> qr(gaussian(gen, n, n));
  return qr.householderQ() * MatrixXd::Identity(n, n);
}

// Units 10^U(-6, 6) per coordinate (not powers of two: the rescaled data is rounded).
VectorXd random_units(std::mt19937& gen, Eigen::Index n) {
  std::uniform_real_distribution<double> ex(-6.0, 6.0);
  VectorXd t(n);
  for (Eigen::Index i = 0; i < n; ++i) t(i) = std::pow(10.0, ex(gen));
  return t;
}

// One state at 1e6 or 1e-6 (the case), or all states random.
VectorXd units_case(std::mt19937& gen, Eigen::Index n, int k) {
  if (k == 0) return VectorXd::Ones(n);
  if (k == 1 || k == 2) {
    VectorXd t = VectorXd::Ones(n);
    t(static_cast<Eigen::Index>(gen() % static_cast<unsigned>(n))) = k == 1 ? 1e6 : 1e-6;
    return t;
  }
  return random_units(gen, n);
}

struct Pair {
  MatrixXd A, B;
};

// (A, B) = V [A11 A12; 0 A22] V', V [B1; 0]: the n2 modes of A22 are uncontrollable.
Pair uncontrollable_pair(std::mt19937& gen, Eigen::Index n1, Eigen::Index m, const MatrixXd& A22) {
  const Eigen::Index n2 = A22.rows(), n = n1 + n2;
  MatrixXd At = MatrixXd::Zero(n, n), Bt = MatrixXd::Zero(n, m);
  At.topLeftCorner(n1, n1) = 0.6 * gaussian(gen, n1, n1);
  At.topRightCorner(n1, n2) = gaussian(gen, n1, n2);
  At.bottomRightCorner(n2, n2) = A22;
  Bt.topRows(n1) = gaussian(gen, n1, m);
  const MatrixXd V = orthogonal(gen, n);
  return {V * At * V.transpose(), V * Bt};
}

std::vector<std::complex<double>> lost(const MatrixXd& A, const MatrixXd& B, TimeDomain d) {
  std::vector<std::complex<double>> out;
  for (const auto& l : tiltctl::unstabilizable_modes(A, B, d)) out.push_back(l.eigenvalue);
  return out;
}

bool same_set(const std::vector<std::complex<double>>& a,
              const std::vector<std::complex<double>>& b) {
  if (a.size() != b.size()) return false;
  for (const auto& x : a) {
    bool found = false;
    for (const auto& y : b) found = found || std::abs(x - y) <= 1e-6 * std::max(1.0, std::abs(x));
    if (!found) return false;
  }
  return true;
}
}  // namespace balance_test

using namespace balance_test;

TEST_CASE("balancing factors are powers of two and balance the issue's 1e6 state",
          "[core][balance]") {
  // Double integrator at 50 Hz, and the same with the position in micro-units.
  MatrixXd A(2, 2), B(2, 1);
  A << 1.0, 0.02, 0.0, 1.0;
  B << 0.0002, 0.02;
  const Eigen::Vector2d T(1e-6, 1.0);
  const MatrixXd As = T.cwiseInverse().asDiagonal() * A * T.asDiagonal();
  const MatrixXd Bs = T.cwiseInverse().asDiagonal() * B;
  const auto bal = tiltctl::detail::balance_pair<double>(A, B);
  const auto bals = tiltctl::detail::balance_pair<double>(As, Bs);
  for (Eigen::Index i = 0; i < 2; ++i) {
    int e = 0;
    CHECK(std::frexp(bals.d(i), &e) == 0.5);  // exactly 2^(e-1)
  }
  const MatrixXd Ab = bal.d.cwiseInverse().asDiagonal() * A * bal.d.asDiagonal();
  const MatrixXd Abs = bals.d.cwiseInverse().asDiagonal() * As * bals.d.asDiagonal();
  CHECK(Abs.diagonal() == As.diagonal());  // a similarity: exact on the diagonal
  // Both end at the same balanced matrix up to the powers-of-two rounding of the units.
  CHECK(std::abs(Abs(0, 1)) / std::abs(Ab(0, 1)) < 4.0);
  CHECK(std::abs(Abs(0, 1)) / std::abs(Ab(0, 1)) > 0.25);
  const MatrixXd G = B * B.transpose(), H = MatrixXd::Identity(2, 2);
  const MatrixXd Gs = Bs * Bs.transpose(), Hs = T.asDiagonal() * H * T.asDiagonal();
  const auto sb = tiltctl::detail::balance_symplectic<double>(A, G, H);
  const auto sbs = tiltctl::detail::balance_symplectic<double>(As, Gs, Hs);
  // x' = T^-1 x: balancing x' needs D' = T^-1 D, so the factors' ratio moves by T1/T0 = 1e6.
  const double ratio = (sbs.d(0) / sbs.d(1)) / (sb.d(0) / sb.d(1));
  CHECK(ratio > 0.25e6);
  CHECK(ratio < 4e6);
  const double pair_ratio = (bals.d(0) / bals.d(1)) / (bal.d(0) / bal.d(1));
  CHECK(pair_ratio > 0.25e6);
  CHECK(pair_ratio < 4e6);
}

TEST_CASE("PBH: controllable and uncontrollable pairs keep their answer under any units",
          "[core][balance][controllability]") {
  std::mt19937 gen(140u);
  std::uniform_int_distribution<int> size(2, 12), inputs(1, 3);
  int controllable = 0, uncontrollable = 0;
  for (int trial = 0; trial < 120; ++trial) {
    const Eigen::Index n = size(gen), m = std::min<Eigen::Index>(inputs(gen), n);
    Pair p;
    std::vector<std::complex<double>> expected;
    if (trial % 2 == 0) {
      p = {gaussian(gen, n, n) / std::sqrt(double(n)) * 1.2, gaussian(gen, n, m)};
    } else {
      // Hidden unstable mode: real 1.3, or the pair 0.8 +- 0.9i (|lambda| = 1.2).
      MatrixXd A22(trial % 4 == 1 ? 1 : 2, trial % 4 == 1 ? 1 : 2);
      if (A22.rows() == 1) {
        A22 << 1.3;
        expected = {{1.3, 0.0}};
      } else {
        A22 << 0.8, 0.9, -0.9, 0.8;
        expected = {{0.8, 0.9}};
      }
      p = uncontrollable_pair(gen, std::max<Eigen::Index>(1, n - A22.rows()), m, A22);
    }
    const Eigen::Index nn = p.A.rows();
    const auto ref = lost(p.A, p.B, TimeDomain::Discrete);
    INFO("trial " << trial << " n=" << nn << " m=" << m);
    REQUIRE(same_set(ref, expected));
    (expected.empty() ? controllable : uncontrollable) += 1;
    for (int k = 1; k < 6; ++k) {
      const VectorXd T = units_case(gen, nn, k), Tu = random_units(gen, m);
      const MatrixXd As = T.cwiseInverse().asDiagonal() * p.A * T.asDiagonal();
      const MatrixXd Bs = T.cwiseInverse().asDiagonal() * p.B * Tu.asDiagonal();
      INFO("units case " << k << ", T range " << T.minCoeff() << ".." << T.maxCoeff());
      CHECK(same_set(lost(As, Bs, TimeDomain::Discrete), expected));
      // Duality: the same data read as an observer problem (A', C = B') with y scaled too.
      const MatrixXd Cs = Tu.asDiagonal() * p.B.transpose() * T.cwiseInverse().asDiagonal();
      const MatrixXd Ao = T.asDiagonal() * p.A.transpose() * T.cwiseInverse().asDiagonal();
      CHECK(tiltctl::is_detectable(Ao, Cs, TimeDomain::Discrete) == expected.empty());
    }
  }
  CHECK(controllable == 60);
  CHECK(uncontrollable == 60);
}

TEST_CASE("PBH: an output seen through a 1e-9 coefficient is detected", "[core][balance]") {
  MatrixXd A(2, 2), C(1, 2);
  A << 1.1, 0.0, 0.0, 0.5;
  C << 1e-9, 1.0;
  CHECK(tiltctl::is_detectable(A, C, TimeDomain::Discrete));
  CHECK(tiltctl::is_observable(A, C));
  // Only an exact zero hides the mode.
  C(0, 0) = 0.0;
  CHECK_FALSE(tiltctl::is_detectable(A, C, TimeDomain::Discrete));
}
