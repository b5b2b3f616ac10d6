// The fixed-size RK4 integrator allocates nothing.

#include <catch2/catch.hpp>

#include <tiltctl/sim/rk4.hpp>

#include "tiltctl_test/no_allocation.hpp"

TEMPLATE_TEST_CASE("rk4_sample does not allocate", "[runtime][sim]", float, double) {
  using S = TestType;
  const Eigen::Matrix<S, 6, 6> A = Eigen::Matrix<S, 6, 6>::Identity() * S(-0.5);
  auto f = [&](S, const Eigen::Matrix<S, 6, 1>& x, Eigen::Matrix<S, 6, 1>& xd) noexcept {
    xd.noalias() = A * x;
  };
  Eigen::Matrix<S, 6, 1> x = Eigen::Matrix<S, 6, 1>::Ones();
  int steps = 0;
  tiltctl_test::NoAllocationScope guard;
  for (int k = 0; k < 10; ++k) steps += tiltctl::sim::rk4_sample(f, S(0), S(0.02), 5, x);
  REQUIRE(guard.release() == 0);
  CHECK(steps == 50);
  CHECK(x(0) < S(1));
}
