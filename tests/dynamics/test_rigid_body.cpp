// Rigid-body derivatives and the gyroscopic sign by conservation of angular momentum:
// docs/model.md §4 T4 (and the regression showing the printed thesis eq 3.12 does not conserve).

#include <catch2/catch.hpp>

#include <cmath>
#include <functional>

#include <tiltctl/dynamics.hpp>

namespace {

using RbVehicle = tiltctl::Vehicle<double, 2>;
using RbRotorState = tiltctl::RotorState<double, 2>;

/// Two rotors with two joints each (pivot offset on the second), non-diagonal inertia.
RbVehicle rigid_body_test_vehicle() {
  std::array<tiltctl::RotorSpec<double>, 2> r{};
  tiltctl::RotorCoefficients<double> c;
  c.I_rotor = 6.0e-5;
  r[0] = tiltctl::rotor_from_arm(0.3, 0.25, 0.04, 1, c).value();
  r[1] = tiltctl::rotor_from_arm(3.6, 0.22, -0.02, -1, c).value();
  for (auto& rotor : r) {
    tiltctl::add_tilt_joint(rotor, tiltctl::TiltJoint<double>::about(Eigen::Vector3d::UnitY(), -1, 1));
    tiltctl::add_tilt_joint(rotor, tiltctl::TiltJoint<double>::about(Eigen::Vector3d::UnitX(), -1, 1));
  }
  r[1].joints[0].origin_offset = Eigen::Vector3d(0.01, 0.0, 0.03);
  Eigen::Matrix3d J;
  J << 0.03, 0.002, -0.001, 0.002, 0.025, 0.0015, -0.001, 0.0015, 0.05;
  return tiltctl::make_vehicle(1.5, J, r).value();
}

/// Prescribed rotor motion: tilts and speeds are smooth functions of time.
RbRotorState rigid_body_test_rotors(double t) {
  RbRotorState s;
  const double a[2] = {0.35, 0.25}, w[2] = {1.3, 2.1}, ph[2] = {0.0, 0.4};
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      const double wj = w[j] * (1.0 + 0.3 * i), pj = ph[j] + 0.7 * i;
      s.q(i, j) = a[j] * std::sin(wj * t + pj);
      s.q_dot(i, j) = a[j] * wj * std::cos(wj * t + pj);
    }
    s.Omega(i) = 400.0 + 120.0 * std::sin((0.7 + 0.2 * i) * t);
    s.Omega_dot(i) = 120.0 * (0.7 + 0.2 * i) * std::cos((0.7 + 0.2 * i) * t);
  }
  return s;
}

/// Thesis eq 3.12 as printed: Σ_i ω_p,i × [Σ_k H_k] with a + sign, spin-up dropped.
Eigen::Vector3d rigid_body_test_thesis_gyro(const RbVehicle& v, const RbRotorState& s,
                                            const Eigen::Vector3d& omega) {
  Eigen::Vector3d H = tiltctl::rotor_angular_momentum(v, s), M = Eigen::Vector3d::Zero();
  tiltctl::RotorKinematics<double> k;
  for (int i = 0; i < 2; ++i) {
    tiltctl::rotor_kinematics(v.rotors[static_cast<std::size_t>(i)], s.q(i, 0), s.q(i, 1), k);
    const Eigen::Vector3d omega_p = omega + s.q_dot(i, 0) * k.e_bar[0] + s.q_dot(i, 1) * k.e_bar[1];
    M += omega_p.cross(H);
  }
  return M;
}

using RbTorque = std::function<Eigen::Vector3d(double, const Eigen::Vector3d&)>;

/// Free body (no thrust, no gravity effect on attitude), RK4 on (q_WB, omega_B); returns
/// max_t ||R (J w + Σ H) - L0|| and ||L0||.
std::pair<double, double> rigid_body_test_drift(const RbVehicle& v, const RbTorque& torque,
                                                double dt, double T) {
  tiltctl::RigidBodyState<double> x;
  x.omega_B = Eigen::Vector3d(0.4, -0.3, 0.8);
  x.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  auto L_of = [&](const tiltctl::RigidBodyState<double>& st, double t) {
    return (st.q_WB * (v.J * st.omega_B + tiltctl::rotor_angular_momentum(v, rigid_body_test_rotors(t))))
        .eval();
  };
  auto f = [&](const tiltctl::RigidBodyState<double>& st, double t) {
    Eigen::Matrix<double, 6, 1> w = Eigen::Matrix<double, 6, 1>::Zero();
    w.head<3>() = torque(t, st.omega_B);
    tiltctl::RigidBodyDerivative<double> d;
    tiltctl::rigid_body_derivatives(v, st, w, d);
    return d;
  };
  auto add = [](const tiltctl::RigidBodyState<double>& st, const tiltctl::RigidBodyDerivative<double>& d,
                double h) {
    tiltctl::RigidBodyState<double> o = st;
    o.q_WB.coeffs() += h * Eigen::Vector4d(d.q_dot(1), d.q_dot(2), d.q_dot(3), d.q_dot(0));
    o.omega_B += h * d.omega_dot;
    return o;
  };
  const Eigen::Vector3d L0 = L_of(x, 0.0);
  double drift = 0.0;
  const int steps = static_cast<int>(std::lround(T / dt));
  for (int n = 0; n < steps; ++n) {
    const double t = n * dt;
    const auto k1 = f(x, t);
    const auto k2 = f(add(x, k1, dt / 2), t + dt / 2);
    const auto k3 = f(add(x, k2, dt / 2), t + dt / 2);
    const auto k4 = f(add(x, k3, dt), t + dt);
    tiltctl::RigidBodyDerivative<double> k;
    k.q_dot = (k1.q_dot + 2.0 * k2.q_dot + 2.0 * k3.q_dot + k4.q_dot) / 6.0;
    k.omega_dot = (k1.omega_dot + 2.0 * k2.omega_dot + 2.0 * k3.omega_dot + k4.omega_dot) / 6.0;
    x = add(x, k, dt);
    x.q_WB.normalize();
    drift = std::max(drift, (L_of(x, t + dt) - L0).norm());
  }
  return {drift, L0.norm()};
}

}  // namespace

TEST_CASE("rigid-body derivatives: gravity, rotation of the force, Euler's equation, q dot",
          "[dynamics][rigid_body]") {
  const auto v = tiltctl::make_fixed_hexa().value();
  tiltctl::RigidBodyState<double> x;
  x.v_W = Eigen::Vector3d(1, 2, 3);
  x.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()));
  x.omega_B = Eigen::Vector3d(0.1, -0.2, 0.3);
  Eigen::Matrix<double, 6, 1> w;
  w << 0.01, -0.02, 0.03, 0.0, 0.0, v.mass * v.gravity;
  tiltctl::RigidBodyDerivative<double> d;
  REQUIRE(tiltctl::rigid_body_derivatives(v, x, w, d) == tiltctl::Status::Ok);
  CHECK(d.p_dot == x.v_W);
  const Eigen::Vector3d expected_v =
      x.q_WB.toRotationMatrix() * Eigen::Vector3d(0, 0, v.gravity) - Eigen::Vector3d(0, 0, v.gravity);
  CHECK((d.v_dot - expected_v).norm() < 1e-14);
  const Eigen::Vector3d M = w.head<3>();
  const Eigen::Vector3d expected_wdot =
      v.J.inverse() * (M - x.omega_B.cross(v.J * x.omega_B));
  CHECK((d.omega_dot - expected_wdot).norm() < 1e-14);
  const Eigen::Quaterniond qd =
      x.q_WB * Eigen::Quaterniond(0.0, x.omega_B.x(), x.omega_B.y(), x.omega_B.z());
  CHECK((d.q_dot - 0.5 * Eigen::Vector4d(qd.w(), qd.x(), qd.y(), qd.z())).norm() < 1e-15);
  x.omega_B(1) = std::nan("");
  CHECK(tiltctl::rigid_body_derivatives(v, x, w, d) == tiltctl::Status::InvalidArgument);
}

TEST_CASE("T4: a free body with tilting, spinning rotors conserves angular momentum",
          "[dynamics][T4]") {
  const auto v = rigid_body_test_vehicle();
  const tiltctl::WrenchTerms dyn{false, false, false, true, true};
  const RbTorque corrected = [&](double t, const Eigen::Vector3d& omega) {
    Eigen::Matrix<double, 6, 1> w;
    tiltctl::rotor_wrench(v, dyn, rigid_body_test_rotors(t), omega, w);
    return w.head<3>().eval();
  };
  const auto [drift, L0] = rigid_body_test_drift(v, corrected, 1e-3, 5.0);
  INFO("corrected eq 2.5: max ||dL|| = " << drift << " (||L0|| = " << L0 << ")");
  CHECK(drift < 1e-9);

  const tiltctl::WrenchTerms no_spin_up{false, false, false, true, false};
  const RbTorque without_spin_up = [&](double t, const Eigen::Vector3d& omega) {
    Eigen::Matrix<double, 6, 1> w;
    tiltctl::rotor_wrench(v, no_spin_up, rigid_body_test_rotors(t), omega, w);
    return w.head<3>().eval();
  };
  const double drift_no_spin = rigid_body_test_drift(v, without_spin_up, 1e-3, 5.0).first;
  INFO("without spin-up: max ||dL|| = " << drift_no_spin);
  CHECK(drift_no_spin > 1e-3 * L0);

  // Regression: the printed thesis eq 3.12 (nested sums, + sign, no spin-up) does not conserve.
  const RbTorque thesis = [&](double t, const Eigen::Vector3d& omega) {
    return rigid_body_test_thesis_gyro(v, rigid_body_test_rotors(t), omega);
  };
  const double drift_thesis = rigid_body_test_drift(v, thesis, 1e-3, 5.0).first;
  INFO("printed thesis eq 3.12: max ||dL|| = " << drift_thesis);
  CHECK(drift_thesis > 1e-2 * L0);
}

TEST_CASE("T4: classic quad gyroscopic coupling [-q h, p h, 0], h = I sum(sigma Omega)",
          "[dynamics][T4]") {
  const auto v = tiltctl::make_ryll_quad({}, tiltctl::QuadLayout::X).value();
  tiltctl::RotorState<double, 4> s;
  s.Omega << 420.0, 380.0, 450.0, 360.0;
  const Eigen::Vector3d omega(0.7, -0.4, 0.9);
  Eigen::Matrix<double, 6, 1> w;
  tiltctl::rotor_wrench(v, tiltctl::WrenchTerms{false, false, false, true, false}, s, omega, w);
  double h = 0.0;
  for (int i = 0; i < 4; ++i) {
    h += v.rotors[static_cast<std::size_t>(i)].sigma * v.rotors[0].coefficients.I_rotor * s.Omega(i);
  }
  CHECK(w(0) == Approx(-omega.y() * h).epsilon(1e-14));
  CHECK(w(1) == Approx(omega.x() * h).epsilon(1e-14));
  CHECK(std::abs(w(2)) < 1e-18);
  CHECK(w.tail<3>().isZero());
}
