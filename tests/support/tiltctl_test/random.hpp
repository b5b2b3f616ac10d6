#pragma once

// Seeded random matrices for property tests.

#include <random>

#include <Eigen/Core>
#include <Eigen/QR>

namespace tiltctl_test {

class Random {
 public:
  explicit Random(unsigned seed) : gen_(seed) {}
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(gen_);
  }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(gen_); }
  Eigen::MatrixXd gaussian(Eigen::Index r, Eigen::Index c) {
    std::normal_distribution<double> n(0.0, 1.0);
    Eigen::MatrixXd M(r, c);
    for (Eigen::Index j = 0; j < c; ++j)
      for (Eigen::Index i = 0; i < r; ++i) M(i, j) = n(gen_);
    return M;
  }
  /// Random orthogonal n×n matrix.
  Eigen::MatrixXd orthogonal(Eigen::Index n) {
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(gaussian(n, n));
    return qr.householderQ() * Eigen::MatrixXd::Identity(n, n);
  }
  /// Symmetric positive semidefinite n×n of rank r with eigenvalues in [lo, hi].
  Eigen::MatrixXd psd(Eigen::Index n, Eigen::Index r, double lo = 0.1, double hi = 10.0) {
    const Eigen::MatrixXd U = orthogonal(n);
    Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
    for (Eigen::Index i = 0; i < r; ++i) d(i) = uniform(lo, hi);
    Eigen::MatrixXd M = U * d.asDiagonal() * U.transpose();
    return 0.5 * (M + M.transpose());
  }
  Eigen::MatrixXd spd(Eigen::Index n, double lo = 0.1, double hi = 10.0) {
    return psd(n, n, lo, hi);
  }
  /// Random square matrix scaled to spectral radius rho.
  Eigen::MatrixXd with_spectral_radius(Eigen::Index n, double rho);

 private:
  std::mt19937 gen_;
};

}  // namespace tiltctl_test

#include <Eigen/Eigenvalues>

inline Eigen::MatrixXd tiltctl_test::Random::with_spectral_radius(Eigen::Index n, double rho) {
  Eigen::MatrixXd A = gaussian(n, n);
  Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  const double r = es.eigenvalues().cwiseAbs().maxCoeff();
  return r > 0 ? Eigen::MatrixXd(A * (rho / r)) : A;
}
