// A downstream user's program: designs an LQR for a double integrator with the installed
// package and checks that the closed loop is stable.
#include <cstdio>

#include <tiltctl/tiltctl.hpp>

int main() {
  Eigen::Matrix2d A;
  A << 1.0, 0.02, 0.0, 1.0;
  Eigen::Vector2d B(0.0002, 0.02);
  const auto gains = tiltctl::design_lqr(A, B, Eigen::Matrix2d::Identity(),
                                         Eigen::Matrix<double, 1, 1>::Identity());
  if (!gains.ok()) {
    std::printf("design_lqr failed: %s\n", gains.message());
    return 1;
  }
  std::printf("tiltctl %s: K = [%g %g]\n", tiltctl::version_string(), gains.value().K(0, 0),
              gains.value().K(0, 1));
  return 0;
}
