// design_servo_lqt: the thesis LQT gains (§7.3.3 fixed and tilting rotors, §8.5.2 altitude).

#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <string>

#include <tiltctl/control/servo_lqt.hpp>

#include "tiltctl_test/json.hpp"

using Eigen::MatrixXd;

namespace {
struct ThesisLqtCase {
  const char* name;
  double vs_thesis;  // tolerance against the printed digits (thesis_gains.json)
};

tiltctl::Result<tiltctl::ServoGains<double>> design_thesis_lqt(const tiltctl_test::Json& c) {
  return tiltctl::design_servo_lqt(c["A_plant"].matrix(), c["B_plant"].matrix(), c["C"].matrix(),
                                   c["Q"].matrix(), c["R"].matrix(), c["Ts"].number);
}
}  // namespace

TEST_CASE("design_servo_lqt reproduces the thesis LQT gains", "[control][lqt][thesis]") {
  // The tilting-rotor gains of §7.3.3 do not reproduce to their printed digits from any model
  // the thesis states (docs/control.md, "Reproducing the thesis"); 0.025 is the documented gap.
  const ThesisLqtCase cases[] = {{"lqt_fixed_rotor_sec7_3_3", 1e-4},
                                 {"lqt_tilt_rotor_sec7_3_3", 0.025},
                                 {"alt_lqt_sec8_5_2", 1e-4}};
  for (const auto& k : cases) {
    INFO(k.name);
    const auto c = tiltctl_test::thesis_case(k.name);
    const auto g = design_thesis_lqt(c);
    REQUIRE(g.ok());
    const auto& s = g.value();
    CHECK((s.K - c["K_expected_thesis"].matrix()).cwiseAbs().maxCoeff() < k.vs_thesis);
    CHECK((s.K - c["K_reproduced"].matrix()).cwiseAbs().maxCoeff() < 1e-9);
    CHECK((s.K_i - c["K1_reproduced"].matrix()).cwiseAbs().maxCoeff() < 1e-9);
    CHECK((s.K_x - c["Kx_reproduced"].matrix()).cwiseAbs().maxCoeff() < 1e-9);
    CHECK((s.augmented.A - c["Ad"].matrix()).cwiseAbs().maxCoeff() < 1e-14);
    CHECK((s.augmented.B - c["Bd"].matrix()).cwiseAbs().maxCoeff() < 1e-14);
    CHECK(s.augmented.Ts == c["Ts"].number);
    const MatrixXd P = c["P"].matrix();
    CHECK((s.P - P).norm() <= 1e-9 * P.norm());
    // K = [K_i K_x] exactly.
    CHECK(s.K.leftCols(s.K_i.cols()) == s.K_i);
    CHECK(s.K.rightCols(s.K_x.cols()) == s.K_x);
    const Eigen::VectorXcd want = c["eig_closed_loop"].complex_vector();
    for (Eigen::Index i = 0; i < s.closed_loop_poles.size(); ++i) {
      double best = 1e9;
      for (Eigen::Index j = 0; j < want.size(); ++j)
        best = std::min(best, std::abs(s.closed_loop_poles(i) - want(j)));
      CHECK(best < 1e-7);  // poles of a near-defective cluster at 0.99: conditioning ~1e-8
    }
  }
}

TEST_CASE("design_servo_lqt: the printed tilt-rotor gain differs where the report says",
          "[control][lqt][thesis]") {
  // Regression of the documented discrepancy: K_x(f rows, theta4) is 0.0033 here, 0.0233 printed.
  const auto c = tiltctl_test::thesis_case("lqt_tilt_rotor_sec7_3_3");
  const auto g = design_thesis_lqt(c);
  REQUIRE(g.ok());
  const MatrixXd diff = g.value().K - c["K_expected_thesis"].matrix();
  Eigen::Index r = 0, col = 0;
  diff.cwiseAbs().maxCoeff(&r, &col);
  CHECK(col == 4);  // z = [∫e1, ∫e2, th1, th2, th4, ...]: the theta4 column
  CHECK(std::abs(diff(r, col)) == Approx(0.019953326).epsilon(1e-6));
}

TEST_CASE("design_servo_lqt refuses what cannot work", "[control][lqt]") {
  const auto c = tiltctl_test::thesis_case("alt_lqt_sec8_5_2");
  const MatrixXd A = c["A_plant"].matrix(), B = c["B_plant"].matrix(), C = c["C"].matrix();
  const MatrixXd Q = c["Q"].matrix(), R = c["R"].matrix();
  auto expect = [](const auto& r, tiltctl::Status st, const char* needle) {
    INFO(r.message());
    CHECK(r.status() == st);
    CHECK(std::string(r.message()).find(needle) != std::string::npos);
  };
  expect(tiltctl::design_servo_lqt(A, B, C, Q, R, 0.0), tiltctl::Status::InvalidArgument, "Ts");
  expect(tiltctl::design_servo_lqt(A, B, C, Q, R, -0.02), tiltctl::Status::InvalidArgument, "Ts");
  expect(tiltctl::design_servo_lqt(A, B, MatrixXd::Ones(1, 3), Q, R, 0.02),
         tiltctl::Status::InvalidArgument, "Cc is 1x3");
  expect(tiltctl::design_servo_lqt(A, B, C, MatrixXd::Identity(2, 2), R, 0.02),
         tiltctl::Status::InvalidArgument, "Q is 2x2");
  expect(tiltctl::design_servo_lqt(A, B, C, Q, MatrixXd::Identity(2, 2) * -1.0, 0.02),
         tiltctl::Status::InvalidArgument, "R is not positive definite");
  MatrixXd Anan = A, Bnan = B;
  Anan(0, 0) = std::nan("");
  Bnan(1, 1) = INFINITY;
  expect(tiltctl::design_servo_lqt(Anan, B, C, Q, R, 0.02), tiltctl::Status::InvalidArgument,
         "Ac(0,0) is NaN");
  expect(tiltctl::design_servo_lqt(A, Bnan, C, Q, R, 0.02), tiltctl::Status::InvalidArgument,
         "Bc(1,1) is inf");
  // Two tracked outputs, one input: both integrators cannot be held.
  MatrixXd A2 = MatrixXd::Zero(2, 2), B2(2, 1), C2 = MatrixXd::Identity(2, 2);
  A2 << -1, 0, 0, -2;
  B2 << 1, 1;
  expect(tiltctl::design_servo_lqt(A2, B2, C2, MatrixXd::Identity(4, 4), MatrixXd::Identity(1, 1),
                                   0.02),
         tiltctl::Status::NotStabilizable, "at least as many inputs");
  // A differentiating plant (zero at s = 0): its output cannot be held off zero.
  MatrixXd Az(1, 1), Bz(1, 1), Cz(1, 1);
  Az << -1;
  Bz << 1;
  Cz << 0;  // y = 0·x: nothing to integrate from
  expect(tiltctl::design_servo_lqt(Az, Bz, Cz, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1),
                                   0.02),
         tiltctl::Status::NotStabilizable, "not stabilizable");
}

TEST_CASE("design_servo_lqt: fixed sizes and float", "[control][lqt]") {
  const auto c = tiltctl_test::thesis_case("alt_lqt_sec8_5_2");
  const Eigen::Matrix2f A = c["A_plant"].matrix().cast<float>();
  const Eigen::Matrix2f B = c["B_plant"].matrix().cast<float>();
  const Eigen::Matrix<float, 1, 2> C = c["C"].matrix().cast<float>();
  const Eigen::Matrix3f Q = c["Q"].matrix().cast<float>();
  const Eigen::Matrix2f R = c["R"].matrix().cast<float>();
  const auto g = tiltctl::design_servo_lqt(A, B, C, Q, R, 0.02f);
  REQUIRE(g.ok());
  static_assert(
      std::is_same<std::decay_t<decltype(g.value().K)>, Eigen::Matrix<float, 2, 3>>::value,
      "fixed sizes give a fixed-size gain");
  CHECK((g.value().K.cast<double>() - c["K_reproduced"].matrix()).cwiseAbs().maxCoeff() < 1e-4);
}

TEST_CASE("design_servo_lqt: units of x, u and y change K as K' = Tu^-1 K diag(Ty, T)",
          "[control][lqt][trust]") {
  const auto c = tiltctl_test::thesis_case("lqt_fixed_rotor_sec7_3_3");
  const MatrixXd Ac = c["A_plant"].matrix(), Bc = c["B_plant"].matrix(), Cc = c["C"].matrix();
  const MatrixXd Q = c["Q"].matrix(), R = c["R"].matrix();
  const double Ts = c["Ts"].number;
  const auto base = tiltctl::design_servo_lqt(Ac, Bc, Cc, Q, R, Ts);
  REQUIRE(base.ok());
  std::mt19937 gen(77u);
  std::uniform_real_distribution<double> ex(-6.0, 6.0);
  const Eigen::Index nx = Ac.rows(), nu = Bc.cols(), ny = Cc.rows();
  for (int trial = 0; trial < 8; ++trial) {
    Eigen::VectorXd T(nx), Tu(nu), Ty(ny);
    for (Eigen::Index i = 0; i < nx; ++i) T(i) = std::pow(10.0, ex(gen));
    for (Eigen::Index i = 0; i < nu; ++i) Tu(i) = std::pow(10.0, ex(gen));
    for (Eigen::Index i = 0; i < ny; ++i) Ty(i) = std::pow(10.0, ex(gen));
    if (trial == 0) T.setOnes(), Tu.setOnes(), Ty.setOnes(), T(0) = 1e6;
    Eigen::VectorXd Tz(ny + nx);
    Tz << Ty, T;
    const MatrixXd Tix = T.cwiseInverse().asDiagonal();
    const auto s = tiltctl::design_servo_lqt(
        MatrixXd(Tix * Ac * T.asDiagonal()), MatrixXd(Tix * Bc * Tu.asDiagonal()),
        MatrixXd(Ty.cwiseInverse().asDiagonal() * Cc * T.asDiagonal()),
        MatrixXd(Tz.asDiagonal() * Q * Tz.asDiagonal()),
        MatrixXd(Tu.asDiagonal() * R * Tu.asDiagonal()), Ts);
    INFO("trial " << trial << ": " << s.message());
    REQUIRE(s.ok());
    const MatrixXd K0 = Tu.asDiagonal() * s.value().K * Tz.cwiseInverse().asDiagonal();
    CHECK((K0 - base.value().K).norm() <= 1e-8 * base.value().K.norm());
    CHECK((s.value().closed_loop_poles - base.value().closed_loop_poles).cwiseAbs().maxCoeff() <
          1e-8);
  }
}
