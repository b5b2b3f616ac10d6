// Analytic wrench Jacobians against central differences, and the hover actuation ranks:
// docs/model.md §4 T6.

#include <catch2/catch.hpp>

#include <random>

#include <Eigen/SVD>

#include <tiltctl/dynamics.hpp>

namespace {

template <int Nr>
tiltctl::RotorState<double, Nr> jac_test_state(std::mt19937& gen) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  tiltctl::RotorState<double, Nr> s;
  for (int i = 0; i < Nr; ++i) {
    s.Omega(i) = 420.0 + 150.0 * u(gen);
    s.Omega_dot(i) = 300.0 * u(gen);
    for (int j = 0; j < 2; ++j) {
      s.q(i, j) = 0.5 * u(gen);
      s.q_dot(i, j) = 2.0 * u(gen);
    }
  }
  return s;
}

/// max |analytic - central difference| over every Jacobian block.
template <int Nr>
double jac_test_error(const tiltctl::Vehicle<double, Nr>& v, const tiltctl::RotorState<double, Nr>& s,
                      const Eigen::Vector3d& omega) {
  using W = Eigen::Matrix<double, 6, 1>;
  const tiltctl::WrenchTerms terms{};
  tiltctl::WrenchJacobians<double, Nr> J;
  REQUIRE(tiltctl::wrench_jacobians(v, terms, s, omega, J) == tiltctl::Status::Ok);
  double err = 0.0;
  auto fd = [&](auto perturb, double h) {
    auto sp = s, sm = s;
    Eigen::Vector3d op = omega, om = omega;
    perturb(sp, op, h);
    perturb(sm, om, -h);
    W wp, wm;
    tiltctl::rotor_wrench(v, terms, sp, op, wp);
    tiltctl::rotor_wrench(v, terms, sm, om, wm);
    return ((wp - wm) / (2.0 * h)).eval();
  };
  for (int i = 0; i < Nr; ++i) {
    const W dO = fd([i](auto& st, auto&, double h) { st.Omega(i) += h; }, 1e-3);
    err = std::max(err, (J.J_w_Omega.col(i) - dO).cwiseAbs().maxCoeff());
    const W dOd = fd([i](auto& st, auto&, double h) { st.Omega_dot(i) += h; }, 1e-2);
    err = std::max(err, (J.J_w_Omega_dot.col(i) - dOd).cwiseAbs().maxCoeff());
    for (int j = 0; j < v.rotors[static_cast<std::size_t>(i)].num_joints; ++j) {
      const W dq = fd([i, j](auto& st, auto&, double h) { st.q(i, j) += h; }, 1e-6);
      err = std::max(err, (J.J_w_q.col(2 * i + j) - dq).cwiseAbs().maxCoeff());
      const W dqd = fd([i, j](auto& st, auto&, double h) { st.q_dot(i, j) += h; }, 1e-4);
      err = std::max(err, (J.J_w_qdot.col(2 * i + j) - dqd).cwiseAbs().maxCoeff());
    }
  }
  for (int a = 0; a < 3; ++a) {
    const W dw = fd([a](auto&, auto& o, double h) { o(a) += h; }, 1e-4);
    err = std::max(err, (J.J_w_omega.col(a) - dw).cwiseAbs().maxCoeff());
  }
  // ∂w/∂f: the static wrench is B f, so compare with the chain rule dΩ/df = 1/(2 k_f Ω).
  tiltctl::WrenchJacobians<double, Nr> Js;
  tiltctl::wrench_jacobians(v, tiltctl::WrenchTerms::static_only(), s, omega, Js);
  for (int i = 0; i < Nr; ++i) {
    const double kf = v.rotors[static_cast<std::size_t>(i)].coefficients.k_f;
    err = std::max(err, (Js.J_w_f.col(i) - Js.J_w_Omega.col(i) / (2.0 * kf * s.Omega(i)))
                            .cwiseAbs()
                            .maxCoeff());
  }
  Eigen::Matrix<double, 6, Nr> B;
  tiltctl::effectiveness(v, s.q, B);
  err = std::max(err, (B - J.J_w_f).cwiseAbs().maxCoeff());
  return err;
}

/// Hover actuation matrix [∂w/∂f, ∂w/∂q (present joints)] at f = m g / Nr, q = 0.
template <int Nr>
Eigen::MatrixXd jac_test_hover_matrix(const tiltctl::Vehicle<double, Nr>& v) {
  tiltctl::RotorState<double, Nr> s;
  for (int i = 0; i < Nr; ++i) {
    s.Omega(i) = tiltctl::rotor_speed_for_thrust(v.rotors[static_cast<std::size_t>(i)],
                                                 v.mass * v.gravity / Nr);
  }
  tiltctl::WrenchJacobians<double, Nr> J;
  tiltctl::wrench_jacobians(v, tiltctl::WrenchTerms::static_only(), s,
                            Eigen::Vector3d::Zero().eval(), J);
  Eigen::MatrixXd M(6, Nr + v.num_tilt_joints());
  M.leftCols(Nr) = J.J_w_f;
  Eigen::Index c = Nr;
  for (int i = 0; i < Nr; ++i) {
    for (int j = 0; j < v.rotors[static_cast<std::size_t>(i)].num_joints; ++j) M.col(c++) = J.J_w_q.col(2 * i + j);
  }
  return M;
}

Eigen::Index jac_test_rank(const Eigen::MatrixXd& M) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(M);
  const auto& sv = svd.singularValues();
  Eigen::Index r = 0;
  for (Eigen::Index k = 0; k < sv.size(); ++k) r += sv(k) > 1e-9 * sv(0) ? 1 : 0;
  return r;
}

}  // namespace

TEST_CASE("T6: analytic wrench Jacobians equal central differences", "[dynamics][T6]") {
  std::mt19937 gen(6);
  const Eigen::Vector3d omega(0.4, -0.7, 0.5);
  double worst = 0.0;
  worst = std::max(worst, jac_test_error(tiltctl::make_thesis_bicopter().value(), jac_test_state<2>(gen), omega));
  worst = std::max(worst, jac_test_error(tiltctl::make_ryll_quad().value(), jac_test_state<4>(gen), omega));
  worst = std::max(worst, jac_test_error(tiltctl::make_dual_axis_quad().value(), jac_test_state<4>(gen), omega));
  worst = std::max(worst, jac_test_error(tiltctl::make_tail_tilt_tricopter().value(), jac_test_state<3>(gen), omega));
  worst = std::max(worst, jac_test_error(tiltctl::make_fixed_hexa().value(), jac_test_state<6>(gen), omega));
  // Dual-axis gimbal with pivot offsets (the axes do not meet the thrust line).
  tiltctl::ExampleVehicleParams<double> p;
  p.z = 0.05;
  auto dual = tiltctl::make_dual_axis_quad(p).value();
  auto rotors = dual.rotors;
  for (auto& r : rotors) {
    r.joints[0].origin_offset = Eigen::Vector3d(0.02, -0.01, 0.03);
    r.joints[1].origin_offset = Eigen::Vector3d(-0.01, 0.015, 0.04);
  }
  const auto offset = tiltctl::make_vehicle(dual.mass, dual.J, rotors).value();
  worst = std::max(worst, jac_test_error(offset, jac_test_state<4>(gen), omega));
  INFO("max |analytic - central difference| = " << worst);
  CHECK(worst < 1e-7);
}

TEST_CASE("T6: hover ranks of the actuation matrix", "[dynamics][T6]") {
  // Bicopter with alpha (about mount y): Fx row zero, rank 4.
  const auto bi_a = jac_test_hover_matrix(tiltctl::make_thesis_bicopter().value());
  CHECK(jac_test_rank(bi_a) == 4);
  CHECK(bi_a.row(3).cwiseAbs().maxCoeff() < 1e-14);  // cos(pi/2) != 0 in floating point
  // Bicopter with beta (about the arm, mount x), z = 0: Fy and My rows zero, rank 4.
  auto p = tiltctl::thesis_bicopter_params<double>();
  std::array<tiltctl::RotorSpec<double>, 2> r{};
  r[0] = tiltctl::rotor_from_arm(3.141592653589793 / 2, 0.25, 0.0, 1).value();
  r[1] = tiltctl::rotor_from_arm(3 * 3.141592653589793 / 2, 0.25, 0.0, -1).value();
  for (auto& rotor : r) tiltctl::add_tilt_joint(rotor, tiltctl::TiltJoint<double>::about(Eigen::Vector3d::UnitX(), -0.6, 0.6));
  const auto bi_b = jac_test_hover_matrix(
      tiltctl::make_vehicle(p.mass, Eigen::Matrix3d(p.inertia_diag.asDiagonal()), r).value());
  CHECK(jac_test_rank(bi_b) == 4);
  CHECK(bi_b.row(4).cwiseAbs().maxCoeff() < 1e-14);
  CHECK(bi_b.row(1).cwiseAbs().maxCoeff() < 1e-14);
  CHECK(jac_test_rank(jac_test_hover_matrix(tiltctl::make_ryll_quad({}, tiltctl::QuadLayout::X).value())
                          .leftCols(4)) == 4);  // quad X, fixed
  CHECK(jac_test_rank(jac_test_hover_matrix(tiltctl::make_ryll_quad().value())) == 6);
  CHECK(jac_test_rank(jac_test_hover_matrix(tiltctl::make_ryll_quad({}, tiltctl::QuadLayout::X).value())) == 6);
  CHECK(jac_test_rank(jac_test_hover_matrix(tiltctl::make_dual_axis_quad().value())) == 6);
  const auto tri = jac_test_hover_matrix(tiltctl::make_tail_tilt_tricopter().value());
  CHECK(jac_test_rank(tri) == 4);
  CHECK(tri.row(3).cwiseAbs().maxCoeff() < 1e-14);
  CHECK(jac_test_rank(jac_test_hover_matrix(tiltctl::make_fixed_hexa().value())) == 4);
}

TEMPLATE_TEST_CASE("float wrench and Jacobians agree with double", "[dynamics][T6]", float,
                   double) {
  std::mt19937 gen(42);
  const auto vd = tiltctl::make_dual_axis_quad<double>().value();
  const auto v = vd.template cast<TestType>();
  const auto sd = jac_test_state<4>(gen);
  tiltctl::RotorState<TestType, 4> s;
  s.Omega = sd.Omega.template cast<TestType>();
  s.Omega_dot = sd.Omega_dot.template cast<TestType>();
  s.q = sd.q.template cast<TestType>();
  s.q_dot = sd.q_dot.template cast<TestType>();
  const Eigen::Vector3d od(0.4, -0.7, 0.5);
  const tiltctl::Vector<TestType, 3> o = od.cast<TestType>();
  tiltctl::WrenchJacobians<double, 4> Jd;
  tiltctl::WrenchJacobians<TestType, 4> J;
  tiltctl::wrench_jacobians(vd, tiltctl::WrenchTerms{}, sd, od, Jd);
  REQUIRE(tiltctl::wrench_jacobians(v, tiltctl::WrenchTerms{}, s, o, J) == tiltctl::Status::Ok);
  Eigen::Matrix<double, 6, 1> wd;
  tiltctl::Vector<TestType, 6> w;
  tiltctl::rotor_wrench(vd, tiltctl::WrenchTerms{}, sd, od, wd);
  tiltctl::rotor_wrench(v, tiltctl::WrenchTerms{}, s, o, w);
  const double tol = std::is_same<TestType, float>::value ? 1e-5 : 1e-15;
  auto rel = [](const auto& a, const auto& b) {
    return (a.template cast<double>() - b).cwiseAbs().maxCoeff() / std::max(1e-12, b.cwiseAbs().maxCoeff());
  };
  CHECK(rel(w, wd) < tol);
  CHECK(rel(J.J_w_f, Jd.J_w_f) < tol);
  CHECK(rel(J.J_w_Omega, Jd.J_w_Omega) < tol);
  CHECK(rel(J.J_w_q, Jd.J_w_q) < tol);
  CHECK(rel(J.J_w_qdot, Jd.J_w_qdot) < tol);
  CHECK(rel(J.J_w_omega, Jd.J_w_omega) < tol);
}
