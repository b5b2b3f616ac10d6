// FRD/NED adapters and the PX4 cross-check: docs/model.md §4 T1 and T8.

#include <catch2/catch.hpp>

#include <array>
#include <random>

#include <tiltctl/dynamics.hpp>

namespace {

/// PX4 ActuatorEffectivenessRotorsTest.AllZeroCase geometry (FRD), CT = 1, KM = ±0.05.
template <class Scalar>
tiltctl::Vehicle<Scalar, 4> frames_px4_quad_x() {
  const Scalar pos[4][2] = {{1, 1}, {-1, -1}, {1, -1}, {-1, 1}};
  const Scalar km[4] = {Scalar(0.05), Scalar(0.05), Scalar(-0.05), Scalar(-0.05)};
  std::array<tiltctl::RotorSpec<Scalar>, 4> rotors{};
  for (std::size_t i = 0; i < 4; ++i) {
    tiltctl::Px4Rotor<Scalar> p;
    p.position_FRD = tiltctl::Vector<Scalar, 3>(pos[i][0], pos[i][1], Scalar(0));
    p.axis_FRD = tiltctl::Vector<Scalar, 3>(Scalar(0), Scalar(0), Scalar(-1));
    p.ct = Scalar(1);
    p.km = km[i];
    rotors[i] = tiltctl::rotor_from_px4(p).value();
  }
  return tiltctl::make_vehicle(Scalar(1), tiltctl::Matrix<Scalar, 3, 3>::Identity().eval(), rotors)
      .value();
}

Eigen::Matrix3d frames_rot(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

}  // namespace

TEMPLATE_TEST_CASE("T1: PX4 quad-X effectiveness in FRD equals PX4's expected matrix",
                   "[dynamics][T1]", float, double) {
  const auto v = frames_px4_quad_x<TestType>();
  tiltctl::Matrix<TestType, 6, 4> B_FLU;
  tiltctl::effectiveness(v, tiltctl::Matrix<TestType, 4, 2>::Zero().eval(), B_FLU);
  // docs/model.md §4 T1, rows Mx, My, Mz, Fx, Fy, Fz.
  const TestType k = TestType(0.05);
  tiltctl::Matrix<TestType, 6, 4> px4_expected, ours_flu;
  px4_expected << -1, 1, 1, -1,  //
      1, -1, 1, -1,              //
      k, k, -k, -k, 0, 0, 0, 0, 0, 0, 0, 0, -1, -1, -1, -1;
  ours_flu << -1, 1, 1, -1,  //
      -1, 1, -1, 1,          //
      -k, -k, k, k, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1;
  const TestType tol = std::is_same<TestType, float>::value ? TestType(1e-6) : TestType(1e-12);
  CHECK((tiltctl::wrench_frd_from_flu(B_FLU) - px4_expected).cwiseAbs().maxCoeff() <= tol);
  CHECK((B_FLU - ours_flu).cwiseAbs().maxCoeff() <= tol);
}

TEST_CASE("T1: PX4 tiltedAxis(theta, dir) = S Rz(-dir) Ry(theta) e3", "[dynamics][T1]") {
  // PX4: tiltedAxis = Dcm(Euler(0, -theta, dir)) (0,0,-1) in FRD, Dcm(Euler(r,p,y)) = Rz Ry Rx.
  // Ours: a rotor at azimuth -dir with one joint about its mount y axis.
  for (double dir : {0.0, 0.4, -1.2, 2.5}) {
    for (double theta : {0.0, 0.3, -0.7}) {
      const Eigen::Vector3d px4 = frames_rot(Eigen::Vector3d::UnitZ(), dir) *
                                  frames_rot(Eigen::Vector3d::UnitY(), -theta) *
                                  Eigen::Vector3d(0, 0, -1);
      auto r = tiltctl::rotor_from_arm(-dir, 0.3, 0.0, 1).value();
      tiltctl::add_tilt_joint(r, tiltctl::TiltJoint<double>::about(Eigen::Vector3d::UnitY(), -1, 1));
      tiltctl::RotorKinematics<double> k;
      tiltctl::rotor_kinematics(r, theta, 0.0, k);
      CHECK((tiltctl::frd_from_flu(k.a) - px4).norm() < 1e-15);
    }
  }
}

TEST_CASE("T1: asymmetric canted quad against PX4's literal ct p x a - ct km a", "[dynamics][T1]") {
  // Wide asymmetric quad (iris-like arm lengths) with canted axes, ct = 6.5 (PX4 default).
  const double P[4][3] = {{0.1515, 0.245, 0.0}, {-0.1515, -0.1875, 0.02}, {0.1515, -0.245, 0.0},
                          {-0.1515, 0.1875, -0.01}};
  const double A[4][3] = {{0.05, -0.1, -1.0}, {-0.08, 0.0, -1.0}, {0.0, 0.12, -1.0}, {0.1, 0.1, -1.0}};
  const double KM[4] = {0.05, 0.05, -0.05, -0.05};
  const double ct = 6.5;
  std::array<tiltctl::RotorSpec<double>, 4> rotors{};
  Eigen::Matrix<double, 6, 4> literal;
  for (std::size_t i = 0; i < 4; ++i) {
    tiltctl::Px4Rotor<double> p;
    p.position_FRD = Eigen::Vector3d(P[i][0], P[i][1], P[i][2]);
    p.axis_FRD = Eigen::Vector3d(A[i][0], A[i][1], A[i][2]);
    p.ct = ct;
    p.km = KM[i];
    rotors[i] = tiltctl::rotor_from_px4(p).value();
    const Eigen::Vector3d a = p.axis_FRD.normalized();
    const auto c = static_cast<Eigen::Index>(i);
    literal.col(c).head<3>() = ct * p.position_FRD.cross(a) - ct * KM[i] * a;
    literal.col(c).tail<3>() = ct * a;
  }
  const auto v = tiltctl::make_vehicle(1.0, Eigen::Matrix3d::Identity().eval(), rotors).value();
  Eigen::Matrix<double, 6, 4> B;
  tiltctl::effectiveness(v, Eigen::Matrix<double, 4, 2>::Zero().eval(), B);
  // Per unit u^2: thrust = ct u^2, so PX4's matrix is ct times ours (per newton).
  CHECK((tiltctl::wrench_frd_from_flu(B) * ct - literal).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("T8: frame adapters round-trip and agree with the rotation matrices", "[dynamics][T8]") {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Matrix3d S = tiltctl::flu_from_frd_matrix<double>();
  const Eigen::Matrix3d P = tiltctl::enu_from_ned_matrix<double>();
  CHECK(S.determinant() == Approx(1.0));
  CHECK(P.determinant() == Approx(1.0));
  for (int k = 0; k < 50; ++k) {
    const Eigen::Vector3d v(u(gen), u(gen), u(gen));
    CHECK((tiltctl::frd_from_flu(tiltctl::flu_from_frd(v)) - v).norm() == 0.0);
    CHECK((tiltctl::ned_from_enu(tiltctl::enu_from_ned(v)) - v).norm() == 0.0);
    CHECK((tiltctl::flu_from_frd(v) - S * v).norm() == 0.0);
    CHECK((tiltctl::enu_from_ned(v) - P * v).norm() == 0.0);
    const Eigen::Quaterniond q_NED_FRD =
        Eigen::Quaterniond(u(gen), u(gen), u(gen), u(gen)).normalized();
    const Eigen::Quaterniond q_ENU_FLU = tiltctl::q_enu_flu_from_ned_frd(q_NED_FRD);
    // v_ENU = R_ENU_FLU v_FLU must equal P (R_NED_FRD (S v_FLU)).
    CHECK((q_ENU_FLU * v - P * (q_NED_FRD * (S * v))).norm() < 1e-14);
    const Eigen::Quaterniond back = tiltctl::q_ned_frd_from_enu_flu(q_ENU_FLU);
    CHECK(std::abs(std::abs(back.dot(q_NED_FRD)) - 1.0) < 1e-14);
  }
  // Level, nose north in NED (identity) is nose north in ENU: R_ENU_FLU x_B = (0, 1, 0).
  const Eigen::Quaterniond level = tiltctl::q_enu_flu_from_ned_frd(Eigen::Quaterniond::Identity());
  CHECK((level * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm() < 1e-15);
  CHECK((level * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm() < 1e-15);
}

TEST_CASE("T8: PX4 rotor import then export is the identity", "[dynamics][T8]") {
  tiltctl::Px4Rotor<double> p;
  p.position_FRD = Eigen::Vector3d(0.2, -0.15, 0.03);
  p.axis_FRD = Eigen::Vector3d(0.1, 0.05, -1.0).normalized();
  p.ct = 6.5;
  p.km = -0.05;
  const auto r = tiltctl::rotor_from_px4(p);
  REQUIRE(r.ok());
  CHECK(r.value().sigma == -1);
  CHECK(r.value().kappa() == Approx(0.05));
  const auto back = tiltctl::px4_from_rotor(r.value());
  CHECK((back.position_FRD - p.position_FRD).norm() < 1e-15);
  CHECK((back.axis_FRD - p.axis_FRD).norm() < 1e-15);
  CHECK(back.ct == p.ct);
  CHECK(back.km == Approx(p.km).epsilon(1e-15));
  p.ct = 0.0;
  CHECK_FALSE(tiltctl::rotor_from_px4(p).ok());
}

TEST_CASE("T8: rotorpy rotor_dir gives sigma = -dir; our wrench equals rotorpy's f_to_TM",
          "[dynamics][T8]") {
  // rotorpy's hummingbird quad-X: rotors at (±d, ±d, 0), directions (1, -1, 1, -1).
  const double d = 0.043;
  const std::array<Eigen::Vector3d, 4> pos{Eigen::Vector3d(d, d, 0), Eigen::Vector3d(-d, d, 0),
                                           Eigen::Vector3d(-d, -d, 0), Eigen::Vector3d(d, -d, 0)};
  const std::array<int, 4> dir{1, -1, 1, -1};
  std::array<tiltctl::RotorSpec<double>, 4> rotors{};
  for (std::size_t i = 0; i < 4; ++i) {
    tiltctl::RotorpyRotor<double> rp;
    rp.position = pos[i];
    rp.rotor_dir = dir[i];
    const auto r = tiltctl::rotor_from_rotorpy(rp);
    REQUIRE(r.ok());
    CHECK(r.value().sigma == -dir[i]);
    const auto back = tiltctl::rotorpy_from_rotor(r.value());
    CHECK(back.rotor_dir == dir[i]);
    CHECK((back.position - pos[i]).norm() == 0.0);
    CHECK(back.k_eta == rp.k_eta);
    CHECK(back.k_m == rp.k_m);
    rotors[i] = r.value();
  }
  const auto v = tiltctl::make_vehicle(0.5, Eigen::Matrix3d(Eigen::Matrix3d::Identity() * 1e-3),
                                       rotors);
  REQUIRE(v.ok());
  tiltctl::RotorState<double, 4> s;
  s.Omega << 1500.0, 1450.0, 1600.0, 1380.0;
  tiltctl::WrenchTerms static_terms;
  static_terms.gyroscopic = static_terms.spin_up = false;
  Eigen::Matrix<double, 6, 1> w;
  REQUIRE(tiltctl::rotor_wrench(v.value(), static_terms, s, Eigen::Vector3d::Zero(), w) ==
          tiltctl::Status::Ok);
  // rotorpy: T = Σ k_eta ω², M = Σ r_i × (k_eta ω² e3) + Σ rotor_dir k_m ω² e3.
  const tiltctl::RotorpyRotor<double> rp;
  Eigen::Vector3d M = Eigen::Vector3d::Zero();
  double T = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    const double w2 = s.Omega(static_cast<Eigen::Index>(i)) * s.Omega(static_cast<Eigen::Index>(i));
    T += rp.k_eta * w2;
    M += pos[i].cross(Eigen::Vector3d(0, 0, rp.k_eta * w2)) + dir[i] * rp.k_m * w2 * Eigen::Vector3d::UnitZ();
  }
  CHECK((w.head<3>() - M).norm() < 1e-14);
  CHECK((w.tail<3>() - Eigen::Vector3d(0, 0, T)).norm() < 1e-12);
  tiltctl::RotorpyRotor<double> bad;
  bad.rotor_dir = 0;
  CHECK_FALSE(tiltctl::rotor_from_rotorpy(bad).ok());
}
