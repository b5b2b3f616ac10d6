// Linearisation about hover: docs/model.md §4 T10 (against finite differences of the nonlinear
// model with the error-state attitude, gravity entries, Σ[H]× block, controllability).

#include <catch2/catch.hpp>

#include <cmath>

#include <tiltctl/core/controllability.hpp>
#include <tiltctl/dynamics.hpp>

namespace {

/// The nonlinear model f(δx, δu) in the layout of linearize_hover, built from the library's
/// wrench, rigid-body and servo functions (no Jacobians).
template <int Nr>
Eigen::VectorXd lin_test_nonlinear(const tiltctl::Vehicle<double, Nr>& v,
                                   const tiltctl::HoverTrim<double, Nr>& trim,
                                   const Eigen::VectorXd& dx, const Eigen::VectorXd& du) {
  tiltctl::RigidBodyState<double> x;
  x.p_W = dx.segment<3>(0);
  x.v_W = dx.segment<3>(3);
  const Eigen::Matrix3d R_eq = (Eigen::AngleAxisd(trim.pitch, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(trim.roll, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  const Eigen::Vector3d dth = dx.segment<3>(6);
  const Eigen::Matrix3d Exp =
      dth.norm() > 0 ? Eigen::AngleAxisd(dth.norm(), dth.normalized()).toRotationMatrix()
                     : Eigen::Matrix3d::Identity();
  x.q_WB = Eigen::Quaterniond(R_eq * Exp);
  x.omega_B = dx.segment<3>(9);
  tiltctl::RotorState<double, Nr> s;
  Eigen::VectorXd out = Eigen::VectorXd::Zero(dx.size());
  Eigen::Index xi = 12, ui = Nr;
  std::vector<std::pair<Eigen::Index, Eigen::Vector2d>> servo_rows;
  for (int i = 0; i < Nr; ++i) {
    s.Omega(i) = tiltctl::rotor_speed_for_thrust(v.rotors[static_cast<std::size_t>(i)], trim.f(i) + du(i));
    const auto& r = v.rotors[static_cast<std::size_t>(i)];
    for (int j = 0; j < r.num_joints; ++j) {
      const auto& jt = r.joints[static_cast<std::size_t>(j)];
      const double q_cmd = trim.q(i, j) + du(ui++);
      if (jt.servo.kind == tiltctl::ServoKind::None) {
        s.q(i, j) = q_cmd;
        continue;
      }
      tiltctl::TiltServoState<double> ss;
      ss.q = trim.q(i, j) + dx(xi);
      if (jt.servo.kind == tiltctl::ServoKind::SecondOrder) ss.q_dot = dx(xi + 1);
      const Eigen::Vector2d rate = tiltctl::tilt_servo_rate(jt, ss, q_cmd);
      s.q(i, j) = ss.q;
      if (jt.servo.kind == tiltctl::ServoKind::SecondOrder) {
        s.q_dot(i, j) = ss.q_dot;
        out(xi) = rate(0);
        out(xi + 1) = rate(1);
        xi += 2;
      } else {
        s.q_dot(i, j) = rate(0);
        out(xi) = rate(0);
        xi += 1;
      }
    }
  }
  Eigen::Matrix<double, 6, 1> w;
  tiltctl::rotor_wrench(v, tiltctl::WrenchTerms{}, s, x.omega_B, w);
  tiltctl::RigidBodyDerivative<double> d;
  tiltctl::rigid_body_derivatives(v, x, w, d);
  out.segment<3>(0) = d.p_dot;
  out.segment<3>(3) = d.v_dot;
  out.segment<3>(6) = x.omega_B;  // δθ̇ = J_r(δθ)^-1 ω, exact to first order at ω = 0
  out.segment<3>(9) = d.omega_dot;
  return out;
}

template <int Nr>
double lin_test_error(const tiltctl::Vehicle<double, Nr>& v, Eigen::MatrixXd* A_out = nullptr) {
  const auto trim = tiltctl::hover_trim(v);
  REQUIRE(trim.ok());
  const auto lin = tiltctl::linearize_hover(v, trim.value());
  REQUIRE(lin.ok());
  const Eigen::MatrixXd& A = lin.value().A;
  const Eigen::MatrixXd& B = lin.value().B;
  const Eigen::Index nx = A.rows(), nu = B.cols();
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(nx), u0 = Eigen::VectorXd::Zero(nu);
  CHECK(lin_test_nonlinear(v, trim.value(), x0, u0).norm() < 1e-9);  // an equilibrium
  double err = 0.0;
  const double h = 1e-6;
  for (Eigen::Index k = 0; k < nx; ++k) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(nx);
    e(k) = h;
    const Eigen::VectorXd col = (lin_test_nonlinear(v, trim.value(), x0 + e, u0) -
                                 lin_test_nonlinear(v, trim.value(), x0 - e, u0)) / (2 * h);
    err = std::max(err, (A.col(k) - col).cwiseAbs().maxCoeff());
  }
  for (Eigen::Index k = 0; k < nu; ++k) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(nu);
    e(k) = h;
    const Eigen::VectorXd col = (lin_test_nonlinear(v, trim.value(), x0, u0 + e) -
                                 lin_test_nonlinear(v, trim.value(), x0, u0 - e)) / (2 * h);
    err = std::max(err, (B.col(k) - col).cwiseAbs().maxCoeff());
  }
  if (A_out) *A_out = A;
  return err;
}

}  // namespace

TEST_CASE("T10: hover linearisation equals finite differences of the nonlinear model",
          "[dynamics][T10]") {
  double worst = 0.0;
  tiltctl::ExampleVehicleParams<double> p2;
  p2.servo = tiltctl::ServoModel<double>::second_order(5.36, 0.76);
  p2.z = 0.03;
  worst = std::max(worst, lin_test_error(tiltctl::make_dual_axis_quad(p2).value()));
  tiltctl::ExampleVehicleParams<double> p1;
  p1.servo = tiltctl::ServoModel<double>::first_order(0.05);
  worst = std::max(worst, lin_test_error(tiltctl::make_tail_tilt_tricopter(p1).value()));
  worst = std::max(worst, lin_test_error(tiltctl::make_ryll_quad().value()));  // ideal servos
  worst = std::max(worst, lin_test_error(tiltctl::make_fixed_hexa().value()));
  INFO("max |analytic - central difference| = " << worst);
  CHECK(worst < 1e-7);
}

TEST_CASE("T10: gravity entries, the gyroscopic block and controllability", "[dynamics][T10]") {
  const auto quad = tiltctl::make_ryll_quad().value();
  const auto lin = tiltctl::linearize_hover(quad, tiltctl::hover_trim(quad).value()).value();
  const double g = quad.gravity;
  CHECK(lin.A(3, 7) == Approx(g).epsilon(1e-12));   // δv̇x = g δθy
  CHECK(lin.A(4, 6) == Approx(-g).epsilon(1e-12));  // δv̇y = −g δθx
  CHECK(lin.A.block<3, 3>(9, 9).cwiseAbs().maxCoeff() < 1e-15);  // Σ[H]× = 0, balanced quad
  CHECK(tiltctl::numerical_rank(tiltctl::controllability_matrix(lin.A, lin.B)) == 12);
  CHECK(lin.state_names[7] == "theta_y");
  CHECK(lin.input_names[4] == "q_cmd_1_1");

  tiltctl::ExampleVehicleParams<double> p;
  const auto tri = tiltctl::make_tail_tilt_tricopter(p).value();
  const auto lt = tiltctl::linearize_hover(tri, tiltctl::hover_trim(tri).value()).value();
  CHECK(lt.A.block<3, 3>(9, 9).cwiseAbs().maxCoeff() > 1e-4);  // Σ[H]× ≠ 0 for the tri
  // ZOH through core.
  const auto d = tiltctl::c2d_zoh(lin.A, lin.B, 0.02);
  REQUIRE(d.ok());
  CHECK(d.value().A(0, 3) == Approx(0.02).epsilon(1e-12));
}
