// The five example vehicles, and the thesis bi-copter reduced to the test bench's
// Frame P (thesis eqs 5.35, 5.36; docs/model.md §2.11, test T5).

#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include <Eigen/SVD>

#include <tiltctl/dynamics.hpp>

namespace {

bool example_test_contains(const char* haystack, const char* needle) {
  return std::string(haystack).find(needle) != std::string::npos;
}

}  // namespace

TEST_CASE("the five example vehicles build and have the documented structure", "[dynamics]") {
  const auto bi = tiltctl::make_thesis_bicopter();
  REQUIRE(bi.ok());
  CHECK(bi.value().num_tilt_joints() == 2);
  CHECK(bi.value().rotors[0].sigma == 1);
  CHECK(bi.value().rotors[1].sigma == -1);
  CHECK(bi.value().rotors[0].joints[0].q_min == 0.0);
  CHECK(bi.value().rotors[0].joints[0].q_max == Approx(35.0 * 3.141592653589793 / 180.0));
  CHECK(bi.value().rotors[0].joints[0].servo.kind == tiltctl::ServoKind::SecondOrder);
  CHECK(bi.value().rotors[0].position.y() == Approx(0.25));

  const auto ryll = tiltctl::make_ryll_quad();
  REQUIRE(ryll.ok());
  CHECK(ryll.value().num_tilt_joints() == 4);
  CHECK(ryll.value().rotors[1].position.isApprox(Eigen::Vector3d(0, 0.25, 0), 1e-12));

  const auto dual = tiltctl::make_dual_axis_quad();
  REQUIRE(dual.ok());
  CHECK(dual.value().num_tilt_joints() == 8);

  const auto tri = tiltctl::make_tail_tilt_tricopter();
  REQUIRE(tri.ok());
  CHECK(tri.value().num_tilt_joints() == 1);
  CHECK(tri.value().rotors[1].num_joints == 1);
  CHECK(tri.value().rotors[1].position.isApprox(Eigen::Vector3d(-0.25, 0, 0), 1e-12));

  const auto hexa = tiltctl::make_fixed_hexa();
  REQUIRE(hexa.ok());
  CHECK(hexa.value().num_tilt_joints() == 0);
  int sigma_sum = 0;
  for (const auto& r : hexa.value().rotors) sigma_sum += r.sigma;
  CHECK(sigma_sum == 0);

  tiltctl::ExampleVehicleParams<double> p;
  p.mass = -1.0;
  const auto bad = tiltctl::make_fixed_hexa(p);
  CHECK_FALSE(bad.ok());
  CHECK(example_test_contains(bad.message(), "make_fixed_hexa: mass = -1"));
}

TEST_CASE("T5: the bi-copter in Frame P reproduces thesis eqs 5.35 and 5.36 with the errata "
          "mapping",
          "[dynamics][T5]") {
  // docs/model.md §2.11: with the ch. III model, a right-handed Frame P reproduces both equations
  // only if x_P = +z_B (up), y_P = −y_B, z_P = x_B, and the thesis α is minus our joint angle.
  const auto v = tiltctl::make_thesis_bicopter();
  REQUIRE(v.ok());
  const double L = v.value().rotors[0].position.norm();
  Eigen::Matrix3d R_PB;
  R_PB << 0, 0, 1,  //
      0, -1, 0,     //
      1, 0, 0;
  REQUIRE(R_PB.determinant() == Approx(1.0));
  tiltctl::WrenchTerms thrust_only;  // the thesis neglects the fan torque and gyroscopic terms
  thrust_only.drag_torque = thrust_only.gyroscopic = thrust_only.spin_up = false;

  double err_errata = 0.0, err_literal_down = 0.0, err_same_sign = 0.0;
  for (int k = 0; k < 200; ++k) {
    const double q1 = -0.6 + 1.2 * ((k * 37) % 200) / 199.0;
    const double q2 = -0.6 + 1.2 * ((k * 91 + 13) % 200) / 199.0;
    const double f1 = 1.0 + 0.01 * k, f2 = 3.0 - 0.007 * k;
    Eigen::Matrix<double, 2, 2> q = Eigen::Matrix<double, 2, 2>::Zero();
    q(0, 0) = q1;
    q(1, 0) = q2;
    Eigen::Matrix<double, 6, 2> B;
    tiltctl::effectiveness(v.value(), q, B, thrust_only);
    const Eigen::Matrix<double, 6, 1> w = B * Eigen::Vector2d(f1, f2);
    const Eigen::Vector3d M_P = R_PB * w.head<3>(), F_P = R_PB * w.tail<3>();

    auto thesis = [&](double a1, double a2) {  // eqs 5.35 (F) and 5.36 (M), L1 = L2 = L
      Eigen::Matrix<double, 6, 1> t;
      t << 0.0, 0.0, f1 * std::cos(a1) * L - f2 * std::cos(a2) * L,  //
          f1 * std::cos(a1) + f2 * std::cos(a2), f1 * std::sin(a1) - f2 * std::sin(a2), 0.0;
      return t;
    };
    Eigen::Matrix<double, 6, 1> ours;
    ours << M_P, F_P;
    err_errata = std::max(err_errata, (ours - thesis(-q1, -q2)).cwiseAbs().maxCoeff());
    err_same_sign = std::max(err_same_sign, (ours - thesis(q1, q2)).cwiseAbs().maxCoeff());
    // "x_P points down" taken literally: x_P = −z_B (and y_P = y_B for a right-handed P).
    Eigen::Matrix3d R_down;
    R_down << 0, 0, -1,  //
        0, 1, 0,         //
        1, 0, 0;
    Eigen::Matrix<double, 6, 1> down;
    down << R_down * w.head<3>(), R_down * w.tail<3>();
    err_literal_down = std::max(err_literal_down, (down - thesis(q1, q2)).cwiseAbs().maxCoeff());
  }
  CHECK(err_errata < 1e-14);
  CHECK(err_same_sign > 0.1);
  CHECK(err_literal_down > 1.0);
}

namespace {

template <int Nr>
int example_test_rank(const tiltctl::Matrix<double, 6, Nr>& A) {
  return static_cast<int>(Eigen::JacobiSVD<tiltctl::Matrix<double, 6, Nr>>(A).rank());
}

// The hover Jacobian [∂w/∂f, ∂w/∂β] (6 × 2Nr) by central differences of the effectiveness,
// at zero tilt and thrust f0 per rotor (one joint per rotor).
template <int Nr>
tiltctl::Matrix<double, 6, 2 * Nr> example_test_hover_jacobian(
    const tiltctl::Vehicle<double, Nr>& v, double f0) {
  tiltctl::Matrix<double, 6, 2 * Nr> A;
  tiltctl::Matrix<double, 6, Nr> B0, Bp, Bm;
  tiltctl::Matrix<double, Nr, 2> q = tiltctl::Matrix<double, Nr, 2>::Zero();
  tiltctl::effectiveness(v, q, B0);
  A.template leftCols<Nr>() = B0;
  const double h = 1e-6;
  for (int i = 0; i < Nr; ++i) {
    q(i, 0) = h;
    tiltctl::effectiveness(v, q, Bp);
    q(i, 0) = -h;
    tiltctl::effectiveness(v, q, Bm);
    q(i, 0) = 0.0;
    A.col(Nr + i) = f0 * (Bp.col(i) - Bm.col(i)) / (2 * h);
  }
  return A;
}

}  // namespace

TEST_CASE("the octocopters: structure, rank and hover trim by closed form", "[dynamics]") {
  const auto fixed = tiltctl::make_fixed_octo();
  const auto tilt = tiltctl::make_tilt_octo();
  REQUIRE(fixed.ok());
  REQUIRE(tilt.ok());
  const auto& F = fixed.value();
  const auto& T = tilt.value();
  CHECK(F.num_tilt_joints() == 0);
  CHECK(T.num_tilt_joints() == 8);
  const double pi = 3.141592653589793;
  int sigma_sum = 0;
  for (int i = 0; i < 8; ++i) {
    const auto& r = F.rotors[static_cast<std::size_t>(i)];
    const double g = pi / 8 + i * pi / 4;
    CHECK((r.position - Eigen::Vector3d(0.25 * std::cos(g), 0.25 * std::sin(g), 0)).norm() <
          1e-15);
    CHECK(r.axis0() == Eigen::Vector3d::UnitZ());
    CHECK(r.sigma == (i % 2 == 0 ? 1 : -1));
    CHECK(T.rotors[static_cast<std::size_t>(i)].joints[0].axis == Eigen::Vector3d::UnitX());
    CHECK(T.rotors[static_cast<std::size_t>(i)].joints[0].q_max == 0.6);
    sigma_sum += r.sigma;
  }
  CHECK(sigma_sum == 0);

  // Rank: the flat octo makes roll, pitch, yaw and collective only; tilting adds the lateral
  // forces (the hover Jacobian in thrusts and tilts has full rank).
  tiltctl::Matrix<double, 6, 8> B;
  tiltctl::effectiveness(F, tiltctl::Matrix<double, 8, 2>::Zero().eval(), B);
  CHECK(example_test_rank<8>(B) == 4);
  CHECK(B.row(3).isZero(0.0));
  CHECK(B.row(4).isZero(0.0));
  const double mg = T.mass * T.gravity;
  CHECK(example_test_rank<16>(example_test_hover_jacobian(T, mg / 8)) == 6);
  CHECK(example_test_rank<16>(example_test_hover_jacobian(F, mg / 8)) == 4);  // nothing tilts

  // Level hover: f = m g / 8 each (the ring is symmetric and the spins alternate).
  const tiltctl::Vector<double, 8> f_level = tiltctl::Vector<double, 8>::Constant(mg / 8);
  tiltctl::Vector<double, 6> hover;
  hover << 0, 0, 0, 0, 0, mg;
  CHECK((B * f_level - hover).cwiseAbs().maxCoeff() < 1e-12);

  // The tilt octo hovers level at a roll angle φ, where gravity in B is m g (0, sin φ, cos φ):
  // tilting rotor i by β_i sends f sin β_i along −τ_i (τ_i = (−sin γ_i, cos γ_i, 0)); with
  // f_i sin β_i = −(m g sin φ / 4) cos γ_i and f_i cos β_i = m g cos φ / 8 the tangential
  // forces sum to m g sin φ along y (Σ cos² γ_i = 4), their yaw moments cancel (Σ cos γ_i = 0),
  // and so do the drag torques of the alternating spins (Σ σ_i cos γ_i τ_i = 0).
  const double phi = 10.0 * pi / 180.0;
  tiltctl::Matrix<double, 8, 2> q = tiltctl::Matrix<double, 8, 2>::Zero();
  tiltctl::Vector<double, 8> f;
  for (int i = 0; i < 8; ++i) {
    const double g = pi / 8 + i * pi / 4;
    const double lateral = -(mg * std::sin(phi) / 4) * std::cos(g);
    const double vertical = mg * std::cos(phi) / 8;
    q(i, 0) = std::atan2(lateral, vertical);
    f(i) = std::hypot(lateral, vertical);
    CHECK(std::abs(q(i, 0)) <= T.rotors[static_cast<std::size_t>(i)].joints[0].q_max);
  }
  tiltctl::Matrix<double, 6, 8> Bq;
  tiltctl::effectiveness(T, q, Bq);
  tiltctl::Vector<double, 6> gravity_B;
  gravity_B << 0, 0, 0, 0, mg * std::sin(phi), mg * std::cos(phi);
  CHECK((Bq * f - gravity_B).cwiseAbs().maxCoeff() < 1e-12);
  // Without the alternating spins the drag torques would not cancel: the closed form relies
  // on them (all σ = +1 leaves a roll/pitch moment).
  auto same_spin = T;
  for (auto& r : same_spin.rotors) r.sigma = 1;
  tiltctl::effectiveness(same_spin, q, Bq);
  CHECK((Bq * f - gravity_B).head<2>().cwiseAbs().maxCoeff() > 1e-3);
}
