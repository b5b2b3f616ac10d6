// Linearisation about general trims (tilted, accelerating, moving, rotating; motor and servo
// states) against central differences of the nonlinear error-state model, built from the
// library's wrench, rigid-body, motor and servo functions (no Jacobians).

#include <catch2/catch.hpp>

#include <cmath>

#include <Eigen/Geometry>

#include <tiltctl/dynamics.hpp>
#include <tiltctl/dynamics/linearize_trim.hpp>

namespace {

Eigen::Matrix3d lt_skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d S;
  S << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return S;
}

/// J_r(θ)^-1 of SO(3): θ̇ = J_r^-1(θ) ω_E for R = R_ref Exp(θ), ω_E = ω − Exp(θ)ᵀ ω_ref.
Eigen::Matrix3d lt_jr_inv(const Eigen::Vector3d& th) {
  const double a = th.norm();
  const Eigen::Matrix3d S = lt_skew(th);
  if (a < 1e-8) return Eigen::Matrix3d::Identity() + 0.5 * S;
  return Eigen::Matrix3d::Identity() + 0.5 * S +
         (1.0 / (a * a) - (1.0 + std::cos(a)) / (2.0 * a * std::sin(a))) * S * S;
}

/// The nonlinear error-state derivative in the layout of linearize_trim.
template <int Nr>
Eigen::VectorXd lt_nonlinear(const tiltctl::Vehicle<double, Nr>& v,
                             const tiltctl::Trim<double, Nr>& t,
                             const tiltctl::TrimLinearisationOptions& o, const Eigen::VectorXd& dx,
                             const Eigen::VectorXd& du) {
  const Eigen::Vector3d dth = dx.segment<3>(6);
  const Eigen::Matrix3d E = dth.norm() > 0 ? Eigen::AngleAxisd(dth.norm(), dth.normalized()).toRotationMatrix()
                                           : Eigen::Matrix3d::Identity();
  tiltctl::RigidBodyState<double> x;
  x.p_W = dx.segment<3>(0);
  x.v_W = t.velocity_W + dx.segment<3>(3);
  x.q_WB = Eigen::Quaterniond(t.R_WB() * E);
  x.omega_B = t.omega_B + dx.segment<3>(9);
  Eigen::VectorXd out = Eigen::VectorXd::Zero(dx.size());
  tiltctl::RotorState<double, Nr> s;
  Eigen::Index xi = 12, ui = Nr;
  for (int i = 0; i < Nr; ++i) {
    const auto& r = v.rotors[static_cast<std::size_t>(i)];
    if (o.motor_states) {
      const double Om = t.Omega(i) + dx(xi);
      const double cmd = t.Omega(i) + du(i);
      s.Omega(i) = Om;
      s.Omega_dot(i) = tiltctl::motor_speed_rate(r, Om, cmd);
      out(xi++) = s.Omega_dot(i);
    } else {
      s.Omega(i) = tiltctl::rotor_speed_for_thrust(r, t.f(i) + du(i));
    }
  }
  for (int i = 0; i < Nr; ++i) {
    const auto& r = v.rotors[static_cast<std::size_t>(i)];
    for (int j = 0; j < r.num_joints; ++j) {
      const auto& jt = r.joints[static_cast<std::size_t>(j)];
      const double q_cmd = t.q(i, j) + du(ui++);
      if (!o.servo_states || jt.servo.kind == tiltctl::ServoKind::None) {
        s.q(i, j) = q_cmd;
        continue;
      }
      tiltctl::TiltServoState<double> ss;
      ss.q = t.q(i, j) + dx(xi);
      if (jt.servo.kind == tiltctl::ServoKind::SecondOrder) ss.q_dot = dx(xi + 1);
      const Eigen::Vector2d rate = tiltctl::tilt_servo_rate(jt, ss, q_cmd);
      s.q(i, j) = ss.q;
      s.q_dot(i, j) = rate(0);
      out(xi) = rate(0);
      if (jt.servo.kind == tiltctl::ServoKind::SecondOrder) {
        out(xi + 1) = rate(1);
        xi += 2;
      } else {
        xi += 1;
      }
    }
  }
  Eigen::Matrix<double, 6, 1> w;
  tiltctl::rotor_wrench(v, o.terms, s, x.omega_B, w);
  w.tail<3>() += (t.R_WB() * E).transpose() * t.force_ext_W;
  tiltctl::RigidBodyDerivative<double> d;
  tiltctl::rigid_body_derivatives(v, x, w, d);
  out.segment<3>(0) = x.v_W - t.velocity_W;
  out.segment<3>(3) = d.v_dot - t.accel_W;
  out.segment<3>(6) = lt_jr_inv(dth) * (x.omega_B - E.transpose() * t.omega_B);
  out.segment<3>(9) = d.omega_dot;
  return out;
}

/// max |analytic − central difference| over A and B (entries scaled by max(1, |entry|)).
template <int Nr>
double lt_error(const tiltctl::Vehicle<double, Nr>& v, const tiltctl::Trim<double, Nr>& t,
                const tiltctl::TrimLinearisationOptions& o, double* f0_norm) {
  const auto lin = tiltctl::linearize_trim(v, t, o);
  REQUIRE(lin.ok());
  const Eigen::MatrixXd& A = lin.value().A;
  const Eigen::MatrixXd& B = lin.value().B;
  const Eigen::Index nx = A.rows(), nu = B.cols();
  REQUIRE(static_cast<std::size_t>(nx) == lin.value().state_names.size());
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(nx), u0 = Eigen::VectorXd::Zero(nu);
  *f0_norm = lt_nonlinear(v, t, o, x0, u0).norm();  // the trim is an (instantaneous) balance
  double err = 0.0;
  for (Eigen::Index k = 0; k < nx + nu; ++k) {
    Eigen::VectorXd ex = x0, eu = u0;
    const double h = 1e-6;
    if (k < nx) ex(k) = h; else eu(k - nx) = h;
    const Eigen::VectorXd col =
        (lt_nonlinear(v, t, o, x0 + ex, u0 + eu) - lt_nonlinear(v, t, o, x0 - ex, u0 - eu)) / (2 * h);
    const Eigen::VectorXd an = k < nx ? Eigen::VectorXd(A.col(k)) : Eigen::VectorXd(B.col(k - nx));
    err = std::max(err, ((an - col).array() / col.array().abs().max(1.0)).abs().maxCoeff());
  }
  return err;
}

}  // namespace

TEST_CASE("linearize_trim: finite differences at tilted, moving, rotating trims",
          "[dynamics][linearize_trim]") {
  tiltctl::ExampleVehicleParams<double> p;
  p.servo = tiltctl::ServoModel<double>::second_order(5.36, 0.76);
  p.z = 0.02;
  p.coefficients.tau_down = p.coefficients.tau_up;
  const auto ryll = tiltctl::make_ryll_quad(p).value();
  tiltctl::TrimTarget turn = tiltctl::TrimTarget::attitude(0.14, -0.09, 1.0);
  turn.accel_W << 0.8, 0.4, -0.2;
  turn.omega_B << 0.3, -0.2, 1.5;
  turn.velocity_W << 3.0, 1.0, 0.0;
  turn.force_ext_W << 0.5, -0.3, 0.1;
  const auto t = tiltctl::trim(ryll, turn).value();
  REQUIRE(t.q.cwiseAbs().maxCoeff() < 0.55);  // inside the limits: the clamps are inactive
  double worst = 0.0, f0 = 0.0;
  for (bool motors : {false, true}) {
    for (bool servos : {false, true}) {
      tiltctl::TrimLinearisationOptions o;
      o.motor_states = motors;
      o.servo_states = servos;
      const double e = lt_error(ryll, t, o, &f0);
      CHECK(f0 < 1e-9);
      worst = std::max(worst, e);
    }
  }
  // A tilted hover of the dual-axis quad with first-order servos, and the underactuated hexa
  // accelerating sideways while yawing.
  tiltctl::ExampleVehicleParams<double> p1;
  p1.servo = tiltctl::ServoModel<double>::first_order(0.05);
  const auto dual = tiltctl::make_dual_axis_quad(p1).value();
  tiltctl::TrimTarget tilt = tiltctl::TrimTarget::attitude(0.2, 0.15, -0.4);
  tilt.omega_B << 0.0, 0.0, 0.8;
  const auto td = tiltctl::trim(dual, tilt).value();
  tiltctl::TrimLinearisationOptions om;
  om.motor_states = true;
  worst = std::max(worst, lt_error(dual, td, om, &f0));
  CHECK(f0 < 1e-9);
  const auto hexa = tiltctl::make_fixed_hexa().value();
  tiltctl::TrimTarget side;
  side.accel_W << 1.5, -0.7, 0.0;
  side.omega_B << 0.05, 0.1, 0.6;
  const auto th = tiltctl::trim(hexa, side).value();
  worst = std::max(worst, lt_error(hexa, th, tiltctl::TrimLinearisationOptions{}, &f0));
  CHECK(f0 < 1e-9);
  INFO("max relative |analytic - central difference| = " << worst);
  CHECK(worst < 1e-6);
}

TEST_CASE("linearize_trim: at a level hover it equals linearize_hover", "[dynamics][linearize_trim]") {
  tiltctl::ExampleVehicleParams<double> p;
  p.servo = tiltctl::ServoModel<double>::second_order(5.36, 0.76);
  const auto v = tiltctl::make_ryll_quad(p).value();
  const auto lh = tiltctl::linearize_hover(v, tiltctl::hover_trim(v).value()).value();
  const auto lt = tiltctl::linearize_trim(v, tiltctl::trim(v, tiltctl::TrimTarget{}).value()).value();
  REQUIRE(lh.A.rows() == lt.A.rows());
  CHECK((lh.A - lt.A).cwiseAbs().maxCoeff() < 1e-9);
  CHECK((lh.B - lt.B).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(lh.state_names == lt.state_names);
  CHECK(lh.input_names == lt.input_names);
  // The motor states add Nr states; the model stays controllable.
  tiltctl::TrimLinearisationOptions o;
  o.motor_states = true;
  const auto lm = tiltctl::linearize_trim(v, tiltctl::trim(v, tiltctl::TrimTarget::attitude(0.2, 0.0)).value(), o).value();
  CHECK(lm.A.rows() == 12 + 4 + 8);
  CHECK(lm.state_names[12] == "Omega_1");
  CHECK(lm.input_names[0] == "Omega_cmd_1");
  CHECK(lm.A(12, 12) == Approx(-1.0 / v.rotors[0].coefficients.tau_up));  // motor pole
  CHECK(lm.B(12, 0) == Approx(1.0 / v.rotors[0].coefficients.tau_up));
}
