// RK4: exact where Simpson's rule is exact, fourth-order convergence, agreement with the
// matrix exponential on a linear system, and refusal of non-finite steps.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include <unsupported/Eigen/MatrixFunctions>

#include <tiltctl/sim/rk4.hpp>

TEST_CASE("RK4 integrates a time-only cubic right-hand side exactly", "[sim]") {
  // ẋ = 4 t³ − 3 t² + 1: RK4 reduces to Simpson's rule, exact for cubics.
  auto f = [](double t, const Eigen::Matrix<double, 1, 1>&, Eigen::Matrix<double, 1, 1>& xd) noexcept {
    xd(0) = 4 * t * t * t - 3 * t * t + 1;
  };
  Eigen::Matrix<double, 1, 1> x(0.5);
  REQUIRE(tiltctl::sim::rk4_sample(f, 0.2, 1.3, 3, x) == 3);
  auto F = [](double t) { return t * t * t * t - t * t * t + t; };
  CHECK(x(0) == Approx(0.5 + F(1.5) - F(0.2)).epsilon(1e-14));
}

TEST_CASE("RK4 converges with order four on the harmonic oscillator", "[sim]") {
  auto f = [](double, const Eigen::Vector2d& x, Eigen::Vector2d& xd) noexcept {
    xd << x(1), -x(0);
  };
  auto error = [&](int steps) {
    Eigen::Vector2d x(1.0, 0.0);
    tiltctl::sim::rk4_sample(f, 0.0, 2.0, steps, x);
    return (x - Eigen::Vector2d(std::cos(2.0), -std::sin(2.0))).norm();
  };
  const double e1 = error(20), e2 = error(40), e3 = error(80);
  CHECK(e1 / e2 > 14.0);
  CHECK(e1 / e2 < 18.0);
  CHECK(e2 / e3 > 14.0);
  CHECK(e2 / e3 < 18.0);
}

TEMPLATE_TEST_CASE("RK4 over a sample equals the matrix exponential of a linear system", "[sim]",
                   float, double) {
  using S = TestType;
  Eigen::Matrix4d A;
  A << 0, 1, 0, 0,  //
      -37.0321, -2.6471, 0, 0,  //
      0, 0, 0, 1,  //
      -11.009, 0, 0, -0.862;  // thesis eq 8.2, θ4 and θ1 channels
  const Eigen::Vector4d x0(0.1, -0.2, 0.05, 0.3);
  const double Ts = 0.02;
  const Eigen::Vector4d exact = (A * Ts).exp() * x0;
  const Eigen::Matrix<S, 4, 4> As = A.cast<S>();
  auto f = [&](S, const Eigen::Matrix<S, 4, 1>& x, Eigen::Matrix<S, 4, 1>& xd) noexcept {
    xd.noalias() = As * x;
  };
  Eigen::Matrix<S, 4, 1> x = x0.cast<S>();
  REQUIRE(tiltctl::sim::rk4_sample(f, S(0), S(Ts), 4, x) == 4);
  const double tol = std::is_same<S, float>::value ? 1e-6 : 1e-10;
  CHECK((x.template cast<double>() - exact).cwiseAbs().maxCoeff() < tol);
}

TEST_CASE("RK4 refuses non-finite steps and keeps the last good state", "[sim]") {
  int calls = 0;
  auto blows_up = [&](double t, const Eigen::Vector2d& x, Eigen::Vector2d& xd) noexcept {
    ++calls;
    xd = t < 0.5 ? Eigen::Vector2d(x(1), -x(0))
                 : Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  };
  Eigen::Vector2d x(1.0, 0.0);
  const int taken = tiltctl::sim::rk4_sample(blows_up, 0.0, 1.0, 10, x);
  CHECK(taken == 4);  // the step from t = 0.4 evaluates f at t = 0.45 and 0.5
  CHECK(x.allFinite());
  Eigen::Vector2d x4(1.0, 0.0);
  tiltctl::sim::rk4_sample(blows_up, 0.0, 0.4, 4, x4);
  CHECK((x - x4).norm() == 0.0);
  CHECK_FALSE(tiltctl::sim::rk4_step(blows_up, 0.0, std::numeric_limits<double>::infinity(), x));
  CHECK(tiltctl::sim::rk4_sample(blows_up, 0.0, 1.0, 0, x) == 0);
  CHECK(calls > 0);
}
