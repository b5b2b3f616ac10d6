#pragma once
// Seeded random linear systems for the design-time (bm_design) and run-time-law (bm_control)
// benchmarks: Gaussian entries, A scaled to a given spectral radius.

#include <random>

#include <Eigen/Dense>

namespace tiltctl_bench {

struct RandomSystem {
  Eigen::MatrixXd A;  ///< (n×n), spectral radius `radius`
  Eigen::MatrixXd B;  ///< (n×m)
  Eigen::MatrixXd C;  ///< (p×n)
};

/// A, then B, then C drawn from N(0, 1) with std::mt19937(seed); A scaled to spectral radius
/// `radius` (1.1 for a discrete system with unstable modes to move; for a continuous one, the
/// largest eigenvalue magnitude in rad/s).
inline RandomSystem random_system(Eigen::Index n, Eigen::Index m, Eigen::Index p, double radius,
                                  unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  auto gaussian = [&](Eigen::Index r, Eigen::Index c) {
    Eigen::MatrixXd M(r, c);
    for (Eigen::Index j = 0; j < c; ++j)
      for (Eigen::Index i = 0; i < r; ++i) M(i, j) = N(gen);
    return M;
  };
  RandomSystem s;
  s.A = gaussian(n, n);
  Eigen::EigenSolver<Eigen::MatrixXd> es(s.A, false);
  s.A *= radius / es.eigenvalues().cwiseAbs().maxCoeff();
  s.B = gaussian(n, m);
  s.C = gaussian(p, n);
  return s;
}

}  // namespace tiltctl_bench
