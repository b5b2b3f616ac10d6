// solve_dare: residual, agreement with independent references (Octave's dare test values, a
// long Riccati recursion), the existence conditions, the certificate and bad input.

#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include <tiltctl/control/dare.hpp>

#include "tiltctl_test/random.hpp"

using Eigen::MatrixXd;
using tiltctl::Status;

namespace {

// The DARE residual computed here, independently of the library.
double dare_relative_residual(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q,
                              const MatrixXd& R, const MatrixXd& P) {
  const MatrixXd S = R + B.transpose() * P * B;
  const MatrixXd BtPA = B.transpose() * P * A;
  const MatrixXd Res = A.transpose() * P * A - BtPA.transpose() * S.llt().solve(BtPA) + Q - P;
  return Res.norm() / std::max({P.norm(), Q.norm(), (A.transpose() * P * A).norm()});
}

double radius_of(const MatrixXd& M) {
  Eigen::EigenSolver<MatrixXd> es(M, false);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

}  // namespace

TEST_CASE("solve_dare matches Octave's dare test values", "[control][dare]") {
  // Octave control package, dare.m built-in test: a, b, c'c, r = 3.
  MatrixXd A(2, 2), B(2, 1), C(1, 2), R(1, 1);
  A << 0.4, 1.7, 0.9, 3.8;
  B << 0.8, 2.1;
  C << 1, -1;
  R << 3;
  const auto sol = tiltctl::solve_dare(A, B, MatrixXd(C.transpose() * C), R);
  REQUIRE(sol.ok());
  MatrixXd X(2, 2), G(1, 2);
  X << 1.5354, 1.2623, 1.2623, 10.5596;
  G << 0.4092, 1.7283;
  CHECK((sol.value().P - X).cwiseAbs().maxCoeff() < 1e-4);
  CHECK((sol.value().K - G).cwiseAbs().maxCoeff() < 1e-4);
}

TEST_CASE("solve_dare: residual < 1e-10 on random stabilizable systems up to 12x6",
          "[control][dare]") {
  tiltctl_test::Random rnd(20261213);
  int solved = 0;
  double worst = 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    const auto n = static_cast<Eigen::Index>(rnd.integer(1, 12));
    const auto m = static_cast<Eigen::Index>(rnd.integer(1, std::min<int>(6, static_cast<int>(n))));
    const MatrixXd A = rnd.with_spectral_radius(n, rnd.uniform(0.2, 1.6));
    const MatrixXd B = rnd.gaussian(n, m);
    // Q of random rank (at least 1); a random (A, Q) is observable with probability one.
    const MatrixXd Q = rnd.psd(n, rnd.integer(1, static_cast<int>(n)), 0.01, 10.0);
    const MatrixXd R = rnd.spd(m, 0.01, 10.0);
    const auto sol = tiltctl::solve_dare(A, B, Q, R);
    INFO("trial " << trial << " n=" << n << " m=" << m << ": " << sol.message());
    REQUIRE(sol.ok());
    const auto& s = sol.value();
    REQUIRE(s.P.allFinite());
    REQUIRE(s.K.allFinite());
    const double res = dare_relative_residual(A, B, Q, R, s.P);
    worst = std::max(worst, res);
    CHECK(res < 1e-10);
    CHECK(s.residual < 1e-10);
    CHECK((s.P - s.P.transpose()).norm() == 0.0);
    CHECK(radius_of(A - B * s.K) < 1.0);
    CHECK(s.spectral_radius < 1.0);
    // K is the LQR gain of P.
    const MatrixXd K = (R + B.transpose() * s.P * B).llt().solve(B.transpose() * s.P * A);
    CHECK((K - s.K).norm() <= 1e-9 * std::max(1.0, K.norm()));
    ++solved;
  }
  CHECK(solved == 300);
  CHECK(worst < 1e-10);
}

TEST_CASE("solve_dare: Newton refinement polishes hard problems to 1e-10", "[control][dare]") {
  // Strongly unstable systems (spectral radius up to 2.5) leave the doubling result at ~1e-8;
  // the Newton–Kleinman steps must take it to the rounding level.
  tiltctl_test::Random rnd(424242);
  int max_newton = 0, solved = 0;
  for (int trial = 0; trial < 150; ++trial) {
    const auto n = static_cast<Eigen::Index>(rnd.integer(4, 12));
    const auto m = static_cast<Eigen::Index>(rnd.integer(2, std::min<int>(6, static_cast<int>(n))));
    const MatrixXd A = rnd.with_spectral_radius(n, rnd.uniform(1.5, 2.5));
    const MatrixXd B = rnd.gaussian(n, m);
    const MatrixXd Q = rnd.spd(n, 0.01, 10.0), R = rnd.spd(m, 0.01, 10.0);
    const auto sol = tiltctl::solve_dare(A, B, Q, R);
    INFO("trial " << trial << ": " << sol.message());
    REQUIRE(sol.ok());
    CHECK(dare_relative_residual(A, B, Q, R, sol.value().P) < 1e-10);
    max_newton = std::max(max_newton, sol.value().newton_steps);
    ++solved;
  }
  CHECK(solved == 150);
  CHECK(max_newton >= 2);  // the refinement really iterates
}

TEST_CASE("solve_dare agrees with a long Riccati recursion", "[control][dare]") {
  tiltctl_test::Random rnd(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Index n = rnd.integer(2, 6), m = rnd.integer(1, 3);
    const MatrixXd A = rnd.with_spectral_radius(n, rnd.uniform(0.5, 1.3));
    const MatrixXd B = rnd.gaussian(n, m);
    const MatrixXd Q = rnd.spd(n, 0.5, 2.0);
    const MatrixXd R = rnd.spd(m, 0.5, 2.0);
    // Value iteration from P = Q: converges (linearly) to the stabilizing solution.
    MatrixXd P = Q;
    for (int k = 0; k < 20000; ++k) {
      const MatrixXd S = R + B.transpose() * P * B;
      const MatrixXd BtPA = B.transpose() * P * A;
      MatrixXd Pn = A.transpose() * P * A - BtPA.transpose() * S.llt().solve(BtPA) + Q;
      Pn = (0.5 * (Pn + Pn.transpose())).eval();
      const bool done = (Pn - P).norm() <= 1e-15 * Pn.norm();
      P = Pn;
      if (done) break;
    }
    const auto sol = tiltctl::solve_dare(A, B, Q, R);
    REQUIRE(sol.ok());
    CHECK((sol.value().P - P).norm() <= 1e-10 * P.norm());
  }
}

TEST_CASE("solve_dare keeps an uncontrollable stable mode in place", "[control][dare]") {
  // Mode 0.5 is invisible to B; mode 1.2 is unstable but controllable.
  MatrixXd A(3, 3), B(3, 1);
  A << 0.5, 0.0, 0.0,  //
      0.3, 1.2, 0.1,   //
      0.0, 0.4, 0.9;
  B << 0.0, 1.0, 0.5;
  const auto sol = tiltctl::solve_dare(A, B, MatrixXd::Identity(3, 3), MatrixXd::Identity(1, 1));
  REQUIRE(sol.ok());
  Eigen::EigenSolver<MatrixXd> es(A - B * sol.value().K, false);
  double nearest = 1e9;
  for (Eigen::Index i = 0; i < 3; ++i)
    nearest = std::min(nearest, std::abs(es.eigenvalues()(i) - 0.5));
  CHECK(nearest < 1e-12);
  CHECK(sol.value().spectral_radius < 1.0);
  CHECK(dare_relative_residual(A, B, MatrixXd::Identity(3, 3), MatrixXd::Identity(1, 1),
                               sol.value().P) < 1e-12);
}

TEST_CASE("solve_dare refuses an uncontrollable unstable mode", "[control][dare]") {
  MatrixXd A(2, 2), B(2, 1);
  A << 1.03, 0.0, 0.0, 0.5;
  B << 0.0, 1.0;
  const auto sol = tiltctl::solve_dare(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
  REQUIRE_FALSE(sol.ok());
  CHECK(sol.status() == Status::NotStabilizable);
  // No P: a failed fixed-size result carries NaN, never a plausible matrix.
  const auto fixed =
      tiltctl::solve_dare(Eigen::Matrix2d(A), Eigen::Vector2d(B), Eigen::Matrix2d::Identity(),
                          Eigen::Matrix<double, 1, 1>::Identity());
  REQUIRE(fixed.status() == Status::NotStabilizable);
  CHECK(fixed.value().P.array().isNaN().all());
  CHECK(fixed.value().K.array().isNaN().all());
  CHECK(sol.value().P.size() == 0);
  const std::string msg = sol.message();
  CHECK(msg.find("not stabilizable") != std::string::npos);
  CHECK(msg.find("1.03") != std::string::npos);
  // A mode exactly on the unit circle that B cannot move is just as fatal.
  A(0, 0) = 1.0;
  CHECK(tiltctl::solve_dare(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1)).status() ==
        Status::NotStabilizable);
}

TEST_CASE("solve_dare refuses an unobservable mode on the unit circle", "[control][dare]") {
  MatrixXd A(2, 2), B(2, 1), Q(2, 2);
  A << 1.0, 0.0, 0.0, 0.5;
  B << 1.0, 1.0;
  Q << 0.0, 0.0, 0.0, 1.0;  // the integrator x1 is not weighted
  const auto sol = tiltctl::solve_dare(A, B, Q, MatrixXd::Identity(1, 1));
  REQUIRE_FALSE(sol.ok());
  CHECK(sol.status() == Status::NotDetectable);
  CHECK(std::string(sol.message()).find("unit circle") != std::string::npos);
  // A complex pair on the unit circle, unweighted.
  const double c = std::cos(0.3), s = std::sin(0.3);
  MatrixXd Ar(3, 3), Br(3, 1), Qr = MatrixXd::Zero(3, 3);
  Ar << c, -s, 0, s, c, 0, 0, 0, 0.2;
  Br << 1, 0, 1;
  Qr(2, 2) = 1.0;
  CHECK(tiltctl::solve_dare(Ar, Br, Qr, MatrixXd::Identity(1, 1)).status() ==
        Status::NotDetectable);
  // An unweighted *unstable* mode is fine: the stabilizing solution exists (P = R (a^2 - 1)).
  MatrixXd a(1, 1), b(1, 1), q(1, 1), r(1, 1);
  a << 2.0;
  b << 1.0;
  q << 0.0;
  r << 1.0;
  const auto scalar = tiltctl::solve_dare(a, b, q, r);
  REQUIRE(scalar.ok());
  CHECK(scalar.value().P(0, 0) == Approx(3.0).epsilon(1e-14));
  CHECK(scalar.value().K(0, 0) == Approx(1.5).epsilon(1e-14));  // closed loop a - bK = 0.5
}

TEST_CASE("solve_dare: the zero solution and never NaN", "[control][dare]") {
  MatrixXd A(2, 2), B(2, 1);
  A << 0.5, 0.1, 0.0, 0.3;
  B << 1.0, 0.0;
  const auto sol = tiltctl::solve_dare(A, B, MatrixXd::Zero(2, 2), MatrixXd::Identity(1, 1));
  REQUIRE(sol.ok());
  CHECK(sol.value().P.cwiseAbs().maxCoeff() == 0.0);
  CHECK(sol.value().K.cwiseAbs().maxCoeff() == 0.0);
  // Badly scaled weights still give a finite, certified answer or a clear failure.
  for (double scale : {1e-8, 1e8}) {
    const auto s =
        tiltctl::solve_dare(A, B, MatrixXd::Identity(2, 2) * scale, MatrixXd::Identity(1, 1));
    REQUIRE(s.ok());
    CHECK(s.value().P.allFinite());
    CHECK(s.value().residual < 1e-10);
  }
}

TEST_CASE("solve_dare refuses bad input with a message naming the argument", "[control][dare]") {
  const MatrixXd A = MatrixXd::Identity(2, 2) * 0.5, B = MatrixXd::Ones(2, 1);
  const MatrixXd Q = MatrixXd::Identity(2, 2), R = MatrixXd::Identity(1, 1);
  auto expect = [](const auto& result, const char* needle) {
    INFO(result.message());
    CHECK(result.status() == Status::InvalidArgument);
    CHECK(std::string(result.message()).find(needle) != std::string::npos);
  };
  expect(tiltctl::solve_dare(MatrixXd::Ones(2, 3), B, Q, R), "A is 2x3");
  expect(tiltctl::solve_dare(A, MatrixXd::Ones(3, 1), Q, R), "B is 3x1");
  expect(tiltctl::solve_dare(A, B, MatrixXd::Ones(2, 3), R), "Q is 2x3");
  expect(tiltctl::solve_dare(A, B, Q, MatrixXd::Identity(2, 2)), "R is 2x2");
  MatrixXd Rneg = -R;
  expect(tiltctl::solve_dare(A, B, Q, Rneg), "R is not positive definite");
  expect(tiltctl::solve_dare(A, B, Q, MatrixXd::Zero(1, 1)), "R is not positive definite");
  MatrixXd Qneg = Q;
  Qneg(1, 1) = -1;
  expect(tiltctl::solve_dare(A, B, Qneg, R), "Q is not positive semidefinite");
  MatrixXd Qasym = Q;
  Qasym(0, 1) = 0.5;
  expect(tiltctl::solve_dare(A, B, Qasym, R), "Q is not symmetric");
  MatrixXd Anan = A;
  Anan(1, 0) = std::nan("");
  expect(tiltctl::solve_dare(Anan, B, Q, R), "A(1,0) is NaN");
  MatrixXd Binf = B;
  Binf(0, 0) = INFINITY;
  expect(tiltctl::solve_dare(A, Binf, Q, R), "B(0,0) is inf");
}

TEST_CASE("solve_dare works on fixed sizes and float", "[control][dare]") {
  Eigen::Matrix2f A;
  A << 1.0f, 0.02f, 0.0f, 1.0f;
  Eigen::Vector2f B(0.0002f, 0.02f);
  const auto sol = tiltctl::solve_dare(A, B, Eigen::Matrix2f::Identity(),
                                       Eigen::Matrix<float, 1, 1>::Identity());
  static_assert(std::is_same<decltype(sol.value().K), Eigen::Matrix<float, 1, 2>>::value, "");
  REQUIRE(sol.ok());
  // Reference in double.
  const auto ref =
      tiltctl::solve_dare(A.cast<double>(), B.cast<double>(), Eigen::Matrix2d::Identity(),
                          Eigen::Matrix<double, 1, 1>::Identity());
  REQUIRE(ref.ok());
  CHECK((sol.value().P.cast<double>() - ref.value().P).norm() <= 1e-6 * ref.value().P.norm());
  // The returned float P, checked in double here: it solves the DARE to float precision.
  const Eigen::MatrixXd Pf = sol.value().P.cast<double>();
  CHECK(dare_relative_residual(A.cast<double>(), B.cast<double>(), Eigen::MatrixXd::Identity(2, 2),
                               Eigen::MatrixXd::Identity(1, 1), Pf) < 1e-6);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Pf);
  CHECK(es.eigenvalues().minCoeff() > 0.0);
  CHECK(sol.value().residual < 1e-6f);
  CHECK((sol.value().K.cast<double>() - ref.value().K).norm() <= 1e-6 * ref.value().K.norm());
  CHECK(sol.value().spectral_radius < 1.0f);
}
