// design_lqe: the thesis 10-state observer model (§8.2), duality with the Kalman recursion,
// detectable-only models and refusals.

#include <catch2/catch.hpp>

#include <string>

#include <tiltctl/control/lqe.hpp>

#include "tiltctl_test/json.hpp"
#include "tiltctl_test/random.hpp"

using Eigen::MatrixXd;
using Eigen::VectorXd;

TEST_CASE("design_lqe on the thesis observer model (eq 8.16-8.18)", "[control][lqe][thesis]") {
  const auto c = tiltctl_test::thesis_case("observer_model_sec8_2");
  const MatrixXd A = c["Ad"].matrix(), B = c["Bd"].matrix(), C = c["C"].matrix();
  const auto g = tiltctl::design_lqe(A, C, c["Q_obs_assumed"].matrix(), c["R_obs"].matrix());
  REQUIRE(g.ok());
  const auto& o = g.value();
  CHECK((o.L - c["L_obs_predictor_reference"].matrix()).cwiseAbs().maxCoeff() < 1e-8);
  CHECK((o.L_filter - c["L_obs_filter_reference"].matrix()).cwiseAbs().maxCoeff() < 1e-8);
  const MatrixXd Pref = c["P_obs_reference"].matrix();
  CHECK((o.P - Pref).norm() <= 1e-8 * Pref.norm());
  CHECK((o.L - A * o.L_filter).norm() <= 1e-12 * o.L.norm());
  for (Eigen::Index i = 0; i < o.observer_poles.size(); ++i)
    CHECK(std::abs(o.observer_poles(i)) < 1.0);

  // The estimation error of the predictor form converges (noise-free plant, wrong initial guess).
  VectorXd x = VectorXd::Zero(10), xhat = VectorXd::Zero(10);
  x << 0.1, -0.2, 0.05, 0.0, -0.1, 0.3, 0.02, -0.02, 0.1, 0.1;
  const double e0 = (x - xhat).norm();
  for (int k = 0; k < 3000; ++k) {
    const VectorXd u = VectorXd::Constant(4, 0.1 * std::sin(0.01 * k));
    const VectorXd y = C * x;
    xhat = A * xhat + B * u + o.L * (y - C * xhat);
    x = A * x + B * u;
  }
  CHECK((x - xhat).norm() < 1e-6 * e0);
}

TEST_CASE("design_lqe equals the converged Kalman filter recursion", "[control][lqe]") {
  tiltctl_test::Random rnd(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Index n = rnd.integer(2, 7), p = rnd.integer(1, 3);
    const MatrixXd A = rnd.with_spectral_radius(n, rnd.uniform(0.5, 1.2));
    const MatrixXd C = rnd.gaussian(p, n);
    const MatrixXd Qn = rnd.spd(n, 0.1, 1.0), Rn = rnd.spd(p, 0.1, 1.0);
    MatrixXd P = Qn;  // a-priori covariance recursion
    for (int k = 0; k < 20000; ++k) {
      const MatrixXd S = C * P * C.transpose() + Rn;
      MatrixXd Pn =
          A * P * A.transpose() - A * P * C.transpose() * S.llt().solve(C * P * A.transpose()) + Qn;
      Pn = (0.5 * (Pn + Pn.transpose())).eval();
      const bool done = (Pn - P).norm() <= 1e-15 * Pn.norm();
      P = Pn;
      if (done) break;
    }
    const MatrixXd Lf = P * C.transpose() * (C * P * C.transpose() + Rn).inverse();
    const auto g = tiltctl::design_lqe(A, C, Qn, Rn);
    REQUIRE(g.ok());
    CHECK((g.value().P - P).norm() <= 1e-10 * P.norm());
    CHECK((g.value().L_filter - Lf).norm() <= 1e-9 * std::max(1.0, Lf.norm()));
    CHECK((g.value().L - A * Lf).norm() <= 1e-9 * std::max(1.0, Lf.norm()));
  }
}

TEST_CASE("design_lqe works when (A, C) is only detectable", "[control][lqe]") {
  // x1 (pole 0.5) is invisible in y but stable: the observer leaves it to decay by itself.
  MatrixXd A(2, 2), C(1, 2);
  A << 0.5, 0.0, 0.2, 1.05;
  C << 0.0, 1.0;
  const auto g = tiltctl::design_lqe(A, C, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
  REQUIRE(g.ok());
  VectorXd x(2), xhat = VectorXd::Zero(2);
  x << 1.0, -1.0;
  for (int k = 0; k < 200; ++k) {
    xhat = A * xhat + g.value().L * (C * x - C * xhat);
    x = A * x;
  }
  CHECK((x - xhat).norm() < 1e-9);
}

TEST_CASE("design_lqe refuses undetectable models and bad input", "[control][lqe]") {
  MatrixXd A(2, 2), C(1, 2);
  A << 1.05, 0.0, 0.0, 0.5;
  C << 0.0, 1.0;  // the unstable mode is invisible
  auto g = tiltctl::design_lqe(A, C, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
  CHECK(g.status() == tiltctl::Status::NotDetectable);
  CHECK(std::string(g.message()).find("not detectable") != std::string::npos);
  CHECK(std::string(g.message()).find("1.05") != std::string::npos);

  MatrixXd A1(2, 2), C1(1, 2), Qn = MatrixXd::Zero(2, 2);
  A1 << 1.0, 0.0, 0.0, 0.5;
  C1 << 1.0, 1.0;
  Qn(1, 1) = 1.0;  // the integrator gets no process noise
  g = tiltctl::design_lqe(A1, C1, Qn, MatrixXd::Identity(1, 1));
  CHECK(g.status() == tiltctl::Status::NotStabilizable);
  CHECK(std::string(g.message()).find("process noise") != std::string::npos);

  auto expect_invalid = [](const auto& r, const char* needle) {
    INFO(r.message());
    CHECK(r.status() == tiltctl::Status::InvalidArgument);
    CHECK(std::string(r.message()).find(needle) != std::string::npos);
  };
  const MatrixXd I2 = MatrixXd::Identity(2, 2), I1 = MatrixXd::Identity(1, 1);
  expect_invalid(tiltctl::design_lqe(A, MatrixXd::Ones(1, 3), I2, I1), "C is 1x3");
  expect_invalid(tiltctl::design_lqe(A, C, MatrixXd::Identity(3, 3), I1), "Qn is 3x3");
  expect_invalid(tiltctl::design_lqe(A, C, I2, MatrixXd::Zero(1, 1)),
                 "Rn is not positive definite");
  MatrixXd Cnan = C;
  Cnan(0, 1) = std::nan("");
  expect_invalid(tiltctl::design_lqe(A, Cnan, I2, I1), "C(0,1) is NaN");
  MatrixXd Anan = A;
  Anan(1, 0) = std::nan("");
  expect_invalid(tiltctl::design_lqe(Anan, C, I2, I1), "A(1,0) is NaN");
  expect_invalid(tiltctl::design_lqe(A, MatrixXd::Zero(0, 2), I2, MatrixXd::Zero(0, 0)),
                 "C has no rows");
}

TEST_CASE("design_lqe: float instantiation", "[control][lqe]") {
  const auto c = tiltctl_test::thesis_case("observer_model_sec8_2");
  using M10 = Eigen::Matrix<float, 10, 10>;
  const M10 A = c["Ad"].matrix().cast<float>();
  const Eigen::Matrix<float, 6, 10> C = c["C"].matrix().cast<float>();
  const auto g = tiltctl::design_lqe(A, C, M10(c["Q_obs_assumed"].matrix().cast<float>()),
                                     Eigen::Matrix<float, 6, 6>(c["R_obs"].matrix().cast<float>()));
  REQUIRE(g.ok());
  static_assert(
      std::is_same<std::decay_t<decltype(g.value().L)>, Eigen::Matrix<float, 10, 6>>::value, "");
  const MatrixXd Lref = c["L_obs_predictor_reference"].matrix();
  CHECK((g.value().L.cast<double>() - Lref).cwiseAbs().maxCoeff() <
        1e-4 * Lref.cwiseAbs().maxCoeff());
}

TEST_CASE("design_lqe: C = [1e-9, 1] is a unit, not a lost mode; gains follow the units",
          "[control][lqe][trust]") {
  // The unstable mode 1.1 is seen only through 1e-9: with x1 measured in units of 1e-9 the
  // same plant has C = [1, 1].
  MatrixXd A(2, 2), C(1, 2), Qn = MatrixXd::Identity(2, 2), Rn(1, 1);
  A << 1.1, 0.0, 0.0, 0.5;
  C << 1e-9, 1.0;
  Rn << 0.1;
  const auto g = tiltctl::design_lqe(A, C, Qn, Rn);
  INFO(g.message());
  REQUIRE(g.ok());
  CHECK(std::abs(g.value().observer_poles(0)) < 1.0);
  // x = T x' with T = diag(1e-9, 1): A' = T^-1 A T, C' = C T, Qn' = T^-1 Qn T^-1, L' = T^-1 L.
  const Eigen::Vector2d T(1e-9, 1.0);
  const MatrixXd As = T.cwiseInverse().asDiagonal() * A * T.asDiagonal();
  const MatrixXd Cs = C * T.asDiagonal();
  const MatrixXd Qs = T.cwiseInverse().asDiagonal() * Qn * T.cwiseInverse().asDiagonal();
  const auto s = tiltctl::design_lqe(As, Cs, Qs, Rn);
  REQUIRE(s.ok());
  const MatrixXd L0 = T.asDiagonal() * s.value().L;
  CHECK((L0 - g.value().L).norm() <= 1e-8 * g.value().L.norm());
  const MatrixXd P0 = T.asDiagonal() * s.value().P * T.asDiagonal();
  CHECK((P0 - g.value().P).norm() <= 1e-8 * g.value().P.norm());
  // The exact zero really hides the mode.
  C(0, 0) = 0.0;
  CHECK(tiltctl::design_lqe(A, C, Qn, Rn).status() == tiltctl::Status::NotDetectable);

  // Random observers under random units of x and y: same gains, L' = T^-1 L Ty.
  tiltctl_test::Random rnd(1401);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Index n = rnd.integer(2, 7), p = rnd.integer(1, 3);
    const MatrixXd Ar = rnd.with_spectral_radius(n, rnd.uniform(0.5, 1.4));
    const MatrixXd Cr = rnd.gaussian(p, n), Qr = rnd.spd(n, 0.1, 1.0), Rr = rnd.spd(p, 0.1, 1.0);
    const auto base = tiltctl::design_lqe(Ar, Cr, Qr, Rr);
    REQUIRE(base.ok());
    VectorXd Tx(n), Ty(p);
    for (Eigen::Index i = 0; i < n; ++i) Tx(i) = std::pow(10.0, rnd.uniform(-6, 6));
    for (Eigen::Index i = 0; i < p; ++i) Ty(i) = std::pow(10.0, rnd.uniform(-6, 6));
    const MatrixXd Tix = Tx.cwiseInverse().asDiagonal(), Tiy = Ty.cwiseInverse().asDiagonal();
    const auto sc = tiltctl::design_lqe(MatrixXd(Tix * Ar * Tx.asDiagonal()),
                                        MatrixXd(Tiy * Cr * Tx.asDiagonal()),
                                        MatrixXd(Tix * Qr * Tix), MatrixXd(Tiy * Rr * Tiy));
    INFO("trial " << trial << ": " << sc.message());
    REQUIRE(sc.ok());
    const MatrixXd Lb = Tx.asDiagonal() * sc.value().L * Tiy;
    CHECK((Lb - base.value().L).norm() <= 1e-8 * base.value().L.norm());
  }
}
