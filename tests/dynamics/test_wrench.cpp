// Rotor wrench and effectiveness: docs/model.md §4 T3 (symmetries), T5 (printed eq 3.9 vs the
// corrected rows) and the closed-form equilibria of T2 checked on the wrench.

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include <tiltctl/dynamics.hpp>

namespace {

constexpr double wrench_test_pi = 3.141592653589793;

template <int Nr>
tiltctl::RotorState<double, Nr> wrench_test_random_state(std::mt19937& gen) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  tiltctl::RotorState<double, Nr> s;
  for (int i = 0; i < Nr; ++i) {
    s.Omega(i) = 400.0 + 150.0 * u(gen);
    s.Omega_dot(i) = 300.0 * u(gen);
    for (int j = 0; j < 2; ++j) {
      s.q(i, j) = 0.5 * u(gen);
      s.q_dot(i, j) = 2.0 * u(gen);
    }
  }
  return s;
}

Eigen::Matrix<double, 6, 6> wrench_test_blockdiag(const Eigen::Matrix3d& Q) {
  Eigen::Matrix<double, 6, 6> D = Eigen::Matrix<double, 6, 6>::Zero();
  D.topLeftCorner<3, 3>() = Q;
  D.bottomRightCorner<3, 3>() = Q;
  return D;
}

/// Thesis eq 3.9 as printed, per newton of thrust (rows 2 and 3 are wrong, §2.11).
Eigen::Vector3d wrench_test_printed_3_9(double g, double al, double be, double L, double z) {
  const double sg = std::sin(g), cg = std::cos(g), sa = std::sin(al), ca = std::cos(al);
  const double sb = std::sin(be), cb = std::cos(be);
  return Eigen::Vector3d(L * sg * ca * cb - z * (sg * sa * cb - cg * sb),
                         -L * cg * ca * cb + z * (cg * sa * cb - sg * sb),
                         L * cg * (sg * sa * cb - cg * sb) - L * sg * (cg * sa * cb - sg * sb));
}

/// docs/model.md §2.3, the corrected closed-form rows.
Eigen::Vector3d wrench_test_corrected_3_9(double g, double al, double be, double L, double z) {
  const double sg = std::sin(g), cg = std::cos(g), sa = std::sin(al), ca = std::cos(al);
  const double sb = std::sin(be), cb = std::cos(be);
  return Eigen::Vector3d(L * sg * ca * cb - z * (sg * sa * cb - cg * sb),
                         -L * cg * ca * cb + z * (cg * sa * cb + sg * sb), -L * sb);
}

/// A thesis-form rotor with the chain Rz(g) Ry(al) Rx(be) (joints e2 then e1).
tiltctl::RotorSpec<double> wrench_test_thesis_rotor(double g, double L, double z, int sigma) {
  auto r = tiltctl::rotor_from_arm(g, L, z, sigma).value();
  tiltctl::add_tilt_joint(r, tiltctl::TiltJoint<double>::about(Eigen::Vector3d::UnitY(), -1, 1));
  tiltctl::add_tilt_joint(r, tiltctl::TiltJoint<double>::about(Eigen::Vector3d::UnitX(), -1, 1));
  return r;
}

}  // namespace

TEST_CASE("the wrench is the sum of its switchable terms and B f is its static part",
          "[dynamics][wrench]") {
  std::mt19937 gen(11);
  const auto v = tiltctl::make_dual_axis_quad().value();
  const auto s = wrench_test_random_state<4>(gen);
  const Eigen::Vector3d omega(0.3, -0.4, 0.2);
  Eigen::Matrix<double, 6, 1> all, sum = Eigen::Matrix<double, 6, 1>::Zero(), part;
  REQUIRE(tiltctl::rotor_wrench(v, tiltctl::WrenchTerms{}, s, omega, all) == tiltctl::Status::Ok);
  for (int t = 0; t < 5; ++t) {
    tiltctl::WrenchTerms only{t == 0, t == 1, t == 2, t == 3, t == 4};
    tiltctl::rotor_wrench(v, only, s, omega, part);
    sum += part;
  }
  CHECK((all - sum).cwiseAbs().maxCoeff() < 1e-14);

  Eigen::Matrix<double, 6, 4> B;
  tiltctl::effectiveness(v, s.q, B);
  Eigen::Vector4d f;
  for (int i = 0; i < 4; ++i) f(i) = tiltctl::rotor_thrust(v.rotors[static_cast<std::size_t>(i)], s.Omega(i));
  tiltctl::rotor_wrench(v, tiltctl::WrenchTerms::static_only(), s, omega, part);
  CHECK((B * f - part).cwiseAbs().maxCoeff() < 1e-14);
  CHECK(tiltctl::rotor_speed_for_thrust(v.rotors[0], f(0)) == Approx(s.Omega(0)).epsilon(1e-14));

  auto bad = s;
  bad.q(2, 1) = std::nan("");
  CHECK(tiltctl::rotor_wrench(v, tiltctl::WrenchTerms{}, bad, omega, part) ==
        tiltctl::Status::InvalidArgument);
  CHECK(part.isZero());
}

TEST_CASE("T3: rotating the geometry by 2*2pi/n and relabelling rotates the wrench",
          "[dynamics][T3]") {
  std::mt19937 gen(3);
  const Eigen::Vector3d omega(0.2, -0.5, 0.7);
  {  // Ryll quad, X layout: rotor i+2 is rotor i turned by pi about z (same sigma).
    const auto v = tiltctl::make_ryll_quad({}, tiltctl::QuadLayout::X).value();
    const auto s = wrench_test_random_state<4>(gen);
    auto s2 = s;
    for (int i = 0; i < 4; ++i) {
      const int k = (i + 2) % 4;
      s2.Omega(k) = s.Omega(i);
      s2.Omega_dot(k) = s.Omega_dot(i);
      s2.q.row(k) = s.q.row(i);
      s2.q_dot.row(k) = s.q_dot.row(i);
    }
    const Eigen::Matrix3d Q = Eigen::AngleAxisd(wrench_test_pi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    Eigen::Matrix<double, 6, 1> w, w2;
    tiltctl::rotor_wrench(v, tiltctl::WrenchTerms{}, s, omega, w);
    tiltctl::rotor_wrench(v, tiltctl::WrenchTerms{}, s2, (Q * omega).eval(), w2);
    CHECK((w2 - wrench_test_blockdiag(Q) * w).cwiseAbs().maxCoeff() < 1e-13);
  }
  {  // Fixed hexa: rotor i+2 is rotor i turned by 120 degrees.
    const auto v = tiltctl::make_fixed_hexa().value();
    const auto s = wrench_test_random_state<6>(gen);
    auto s2 = s;
    for (int i = 0; i < 6; ++i) {
      s2.Omega((i + 2) % 6) = s.Omega(i);
      s2.Omega_dot((i + 2) % 6) = s.Omega_dot(i);
    }
    const Eigen::Matrix3d Q =
        Eigen::AngleAxisd(2.0 * wrench_test_pi / 3.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    Eigen::Matrix<double, 6, 1> w, w2;
    tiltctl::rotor_wrench(v, tiltctl::WrenchTerms{}, s, omega, w);
    tiltctl::rotor_wrench(v, tiltctl::WrenchTerms{}, s2, (Q * omega).eval(), w2);
    CHECK((w2 - wrench_test_blockdiag(Q) * w).cwiseAbs().maxCoeff() < 1e-13);
  }
}

TEST_CASE("T3: mirroring y -> -y with sigma -> -sigma gives F' = P F, M' = -P M",
          "[dynamics][T3]") {
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Matrix3d P = Eigen::Vector3d(1, -1, 1).asDiagonal();
  std::array<tiltctl::RotorSpec<double>, 5> rotors{}, mirrored{};
  for (std::size_t i = 0; i < 5; ++i) {
    const Eigen::Vector3d p(u(gen), u(gen), 0.2 * u(gen));
    const Eigen::Vector3d a(0.3 * u(gen), 0.3 * u(gen), 1.0);
    const int sigma = i % 2 == 0 ? 1 : -1;
    rotors[i] = tiltctl::rotor_from_axis(p, a, sigma).value();
    mirrored[i] = tiltctl::rotor_from_axis((P * p).eval(), (P * a).eval(), -sigma).value();
  }
  const Eigen::Matrix3d J = Eigen::Vector3d(0.03, 0.03, 0.05).asDiagonal();
  const auto v = tiltctl::make_vehicle(1.5, J, rotors).value();
  const auto vm = tiltctl::make_vehicle(1.5, J, mirrored).value();
  tiltctl::RotorState<double, 5> s;
  for (int i = 0; i < 5; ++i) {
    s.Omega(i) = 400.0 + 100.0 * u(gen);
    s.Omega_dot(i) = 200.0 * u(gen);
  }
  const Eigen::Vector3d omega(0.3, -0.2, 0.6);
  Eigen::Matrix<double, 6, 1> w, wm;
  tiltctl::rotor_wrench(v, tiltctl::WrenchTerms{}, s, omega, w);
  // omega is an axial vector: it mirrors as -P omega.
  tiltctl::rotor_wrench(vm, tiltctl::WrenchTerms{}, s, (-P * omega).eval(), wm);
  CHECK((wm.tail<3>() - P * w.tail<3>()).cwiseAbs().maxCoeff() < 1e-14);
  CHECK((wm.head<3>() + P * w.head<3>()).cwiseAbs().maxCoeff() < 1e-14);
}

TEST_CASE("T3: equal thrusts with sum(sigma) = 0 give Mz = 0; rotor order does not matter",
          "[dynamics][T3]") {
  tiltctl::RotorState<double, 4> s4;
  s4.Omega.setConstant(450.0);
  Eigen::Matrix<double, 6, 1> w;
  tiltctl::rotor_wrench(tiltctl::make_ryll_quad({}, tiltctl::QuadLayout::X).value(),
                        tiltctl::WrenchTerms{}, s4, Eigen::Vector3d::Zero().eval(), w);
  CHECK(std::abs(w(2)) < 1e-15);
  CHECK(w.head<3>().cwiseAbs().maxCoeff() < 1e-15);
  tiltctl::RotorState<double, 6> s6;
  s6.Omega.setConstant(450.0);
  Eigen::Matrix<double, 6, 1> w6;
  tiltctl::rotor_wrench(tiltctl::make_fixed_hexa().value(), tiltctl::WrenchTerms{}, s6,
                        Eigen::Vector3d::Zero().eval(), w6);
  CHECK(std::abs(w6(2)) < 1e-15);

  std::mt19937 gen(9);
  const auto v = tiltctl::make_dual_axis_quad().value();
  const auto s = wrench_test_random_state<4>(gen);
  const int perm[4] = {2, 0, 3, 1};
  auto rotors = v.rotors;
  auto sp = s;
  for (int i = 0; i < 4; ++i) {
    rotors[static_cast<std::size_t>(i)] = v.rotors[static_cast<std::size_t>(perm[i])];
    sp.Omega(i) = s.Omega(perm[i]);
    sp.Omega_dot(i) = s.Omega_dot(perm[i]);
    sp.q.row(i) = s.q.row(perm[i]);
    sp.q_dot.row(i) = s.q_dot.row(perm[i]);
  }
  const auto vp = tiltctl::make_vehicle(v.mass, v.J, rotors).value();
  const Eigen::Vector3d omega(0.1, 0.2, -0.3);
  Eigen::Matrix<double, 6, 1> a, b;
  tiltctl::rotor_wrench(v, tiltctl::WrenchTerms{}, s, omega, a);
  tiltctl::rotor_wrench(vp, tiltctl::WrenchTerms{}, sp, omega, b);
  CHECK((a - b).cwiseAbs().maxCoeff() < 1e-14);
}

TEST_CASE("T5: corrected eq 3.9 rows equal d x F; printed rows 2-3 differ as the errata say",
          "[dynamics][T5]") {
  std::mt19937 gen(2022);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double max_corrected = 0.0, max_row1 = 0.0, max_row2 = 0.0, max_row3 = 0.0;
  tiltctl::RotorKinematics<double> k;
  for (int n = 0; n < 1000; ++n) {
    const double g = wrench_test_pi * u(gen), al = u(gen), be = u(gen);
    const double L = 0.1 + 0.4 * std::abs(u(gen)), z = 0.2 * u(gen);
    const auto r = wrench_test_thesis_rotor(g, L, z, 1);
    tiltctl::rotor_kinematics(r, al, be, k);
    const Eigen::Vector3d lib = k.d.cross(k.a);  // library thrust moment per newton
    const Eigen::Vector3d corr = wrench_test_corrected_3_9(g, al, be, L, z);
    const Eigen::Vector3d printed = wrench_test_printed_3_9(g, al, be, L, z);
    max_corrected = std::max(max_corrected, (lib - corr).cwiseAbs().maxCoeff());
    // Errata §2.11: row 1 correct; row 2 has -sg sb instead of +sg sb; row 3 = -L sb cos 2g.
    max_row1 = std::max(max_row1, std::abs(printed(0) - lib(0)));
    max_row2 = std::max(max_row2, std::abs((printed(1) - lib(1)) -
                                           (-2.0 * z * std::sin(g) * std::sin(be))));
    max_row3 = std::max(max_row3, std::abs(printed(2) - (-L * std::sin(be) * std::cos(2.0 * g))));
  }
  INFO("max |corrected - d x a| = " << max_corrected);
  CHECK(max_corrected < 4e-16);
  CHECK(max_row1 < 4e-16);
  CHECK(max_row2 < 4e-16);
  CHECK(max_row3 < 4e-16);

  // Quad X with beta = 10 deg, f = 3 N, L = 0.25: printed sum M = 0, correct Mz = -nLf sin b.
  const double beta = 10.0 * wrench_test_pi / 180.0, f = 3.0, L = 0.25;
  const auto v = tiltctl::make_ryll_quad({}, tiltctl::QuadLayout::X).value();
  tiltctl::RotorState<double, 4> s;
  s.q.col(0).setConstant(beta);
  Eigen::Matrix<double, 6, 4> B;
  tiltctl::WrenchTerms moment_only{false, true, false, false, false};
  tiltctl::effectiveness(v, s.q, B, moment_only);
  const Eigen::Matrix<double, 6, 1> w = B * Eigen::Vector4d::Constant(f);
  Eigen::Vector3d printed_sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i) {
    printed_sum += f * wrench_test_printed_3_9((2.0 * i + 1.0) * wrench_test_pi / 4.0, 0.0, beta, L, 0.0);
  }
  CHECK(printed_sum.cwiseAbs().maxCoeff() < 1e-15);
  CHECK(w(2) == Approx(-0.5209).margin(5e-5));  // docs/model.md §4 T5
  CHECK(std::abs(w(0)) < 1e-15);
  CHECK(std::abs(w(1)) < 1e-15);
}

TEST_CASE("T2 (wrench side): closed-form equilibria give zero residual", "[dynamics][T2]") {
  {  // Quad X and hexa: f = m g / n.
    const auto q = tiltctl::make_ryll_quad({}, tiltctl::QuadLayout::X).value();
    Eigen::Matrix<double, 6, 4> B;
    tiltctl::effectiveness(q, Eigen::Matrix<double, 4, 2>::Zero().eval(), B);
    Eigen::Matrix<double, 6, 1> target = Eigen::Matrix<double, 6, 1>::Zero();
    target(5) = q.mass * q.gravity;
    CHECK((B * Eigen::Vector4d::Constant(q.mass * q.gravity / 4.0) - target).norm() < 1e-14);
    const auto h = tiltctl::make_fixed_hexa().value();
    Eigen::Matrix<double, 6, 6> B6;
    tiltctl::effectiveness(h, Eigen::Matrix<double, 6, 2>::Zero().eval(), B6);
    target(5) = h.mass * h.gravity;
    CHECK((B6 * Eigen::Matrix<double, 6, 1>::Constant(h.mass * h.gravity / 6.0) - target).norm() <
          1e-14);
  }
  {  // Ryll quad, all beta = 7 deg, f = 3 N, L = 0.25: F = (0,0,4f cb), M = (0,0,-0.365608).
    const double beta = 7.0 * wrench_test_pi / 180.0, f = 3.0;
    for (auto layout : {tiltctl::QuadLayout::Plus, tiltctl::QuadLayout::X}) {
      const auto v = tiltctl::make_ryll_quad({}, layout).value();
      Eigen::Matrix<double, 6, 4> B;
      tiltctl::effectiveness(v, (Eigen::Matrix<double, 4, 2>() << Eigen::Vector4d::Constant(beta),
                                 Eigen::Vector4d::Zero()).finished(), B);
      const Eigen::Matrix<double, 6, 1> w = B * Eigen::Vector4d::Constant(f);
      CHECK(w(2) == Approx(-0.365608).margin(5e-7));
      CHECK(w(2) == Approx(-4.0 * 0.25 * f * std::sin(beta)).epsilon(1e-14));
      CHECK(w(5) == Approx(4.0 * f * std::cos(beta)).epsilon(1e-14));
      CHECK(w.head<2>().cwiseAbs().maxCoeff() < 1e-15);
      CHECK(w.segment<2>(3).cwiseAbs().maxCoeff() < 1e-15);
    }
  }
  {  // Tri (z = 0), m = 1.5, L = 0.3, kappa = 0.016: the closed form of §4 T2.
    tiltctl::ExampleVehicleParams<double> p;
    p.mass = 1.5;
    p.arm_length = 0.3;
    p.coefficients.k_m = 0.016 * p.coefficients.k_f;
    const auto v = tiltctl::make_tail_tilt_tricopter(p).value();
    const double sigma2 = v.rotors[1].sigma, kappa = 0.016, L = 0.3, mg = 1.5 * v.gravity;
    const double b2 = std::atan(-sigma2 * kappa / L);
    const double cb = std::cos(b2), sb = std::sin(b2);
    const double phi = std::atan(cb * sb / (2.0 + cb * cb));  // f2 = f1 cb
    const double f1 = mg * std::cos(phi) / (2.0 + cb * cb);
    const Eigen::Vector3d f(f1, f1 * cb, f1);
    CHECK(b2 * 180.0 / wrench_test_pi == Approx(-3.0529).margin(5e-5));
    CHECK(phi * 180.0 / wrench_test_pi == Approx(-1.0166).margin(5e-5));
    CHECK(f(0) == Approx(4.9089).margin(5e-5));
    CHECK(f(1) == Approx(4.9019).margin(5e-5));
    Eigen::Matrix<double, 3, 2> q = Eigen::Matrix<double, 3, 2>::Zero();
    q(1, 0) = b2;
    Eigen::Matrix<double, 6, 3> B;
    tiltctl::effectiveness(v, q, B);
    Eigen::Matrix<double, 6, 1> target = Eigen::Matrix<double, 6, 1>::Zero();
    const Eigen::Matrix3d R = Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitX()).toRotationMatrix();
    target.tail<3>() = mg * R.transpose() * Eigen::Vector3d::UnitZ();
    CHECK((B * f - target).cwiseAbs().maxCoeff() < 1e-12);
  }
}
