#pragma once

/// \file
/// Analytic linearisation about any trim of `trim` (docs/dynamics.md "Linearisation about a
/// trim"): tilted, accelerating, moving and rotating operating points, with the motor speeds
/// (first-order motor model) and the servo states optionally in the state. The error state is
/// taken about the reference motion of the trim: p_ref(t), v_ref(t) with v̇_ref = a, and
/// R_ref(t) = R_eq Exp(ω_eq t); R = R_ref Exp(δθ), ω = ω_eq + δω. Design time.

#include <string>
#include <vector>

#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/actuators.hpp"
#include "tiltctl/dynamics/detail/rotation.hpp"
#include "tiltctl/dynamics/linearize.hpp"
#include "tiltctl/dynamics/trim.hpp"
#include "tiltctl/dynamics/vehicle.hpp"
#include "tiltctl/dynamics/wrench.hpp"
#include "tiltctl/dynamics/wrench_jacobians.hpp"

namespace tiltctl {

/// What `linearize_trim` puts in the state.
struct TrimLinearisationOptions {
  /// Rotor speeds δΩ_i as states (Ω̇ = (Ω_cmd − Ω)/τ, τ = (τ_up + τ_down)/2, exact when they are
  /// equal; the spin-up torque then appears) and δΩ_cmd as inputs; false: the thrusts δf are
  /// inputs (ideal motors).
  bool motor_states = false;
  /// Servo states of each tilt joint by its model ([δq, δq̇] SecondOrder, [δq] FirstOrder);
  /// false, or ServoKind::None: the joint angle is an input.
  bool servo_states = true;
  WrenchTerms terms = WrenchTerms{};  ///< wrench terms of the model
};

/// δẋ = A δx + B δu at the trim instant (same struct as the hover linearisation).
///
/// States: [δp_W (3), δv_W (3), δθ (3), δω_B (3)], then δΩ_i (Nr, with motor_states), then the
/// servo states of each joint in rotor order. Inputs: [δf_i or δΩ_cmd,i (Nr), δq_cmd (one per
/// tilt joint)]. Names as in `HoverLinearisation` ("Omega_2", "Omega_cmd_2" for the motors).
///   δṗ = δv,   m δv̇ = −R_eq [F_eq]× δθ + R_eq δF,   δθ̇ = −[ω_eq]× δθ + δω,
///   J δω̇ = δM + ([J ω_eq]× − [ω_eq]× J) δω,   δM ⊃ Σ[H_i]× δω (gyroscopic, eq 2.5).
/// With ω_eq ≠ 0 the reference attitude turns, so A and B hold at the trim instant; they are
/// constant in time when R_ref(t) F_eq is (e.g. a spin about the thrust direction). There is
/// no aerodynamic drag model, so the velocity enters only through δṗ = δv. Limits (thrust,
/// tilt, rate) are not in the model: a trim at a limit gives the model of the unclamped side.
/// \return `InvalidArgument` for a non-finite trim. \note Design time; computed in double.
template <class Scalar, int Nr>
Result<HoverLinearisation<Scalar>> linearize_trim(const Vehicle<Scalar, Nr>& vehicle,
                                                  const Trim<Scalar, Nr>& trim,
                                                  const TrimLinearisationOptions& options = {}) {
  using Out = HoverLinearisation<Scalar>;
  using V3 = Vector<double, 3>;
  if (!trim.f.allFinite() || !trim.q.allFinite() || !trim.omega_B.allFinite() ||
      !std::isfinite(static_cast<double>(trim.roll + trim.pitch + trim.yaw))) {
    return Result<Out>::failure(Status::InvalidArgument,
                                "linearize_trim: the trim has non-finite entries");
  }
  const Vehicle<double, Nr> v = vehicle.template cast<double>();
  Out out;
  const char* axes = "xyz";
  for (const char* base : {"p_", "v_", "theta_", "omega_"}) {
    for (int a = 0; a < 3; ++a) out.state_names.push_back(std::string(base) + axes[a]);
  }
  const Eigen::Index x_motor = 12;
  for (int i = 0; i < Nr; ++i) {
    if (options.motor_states) out.state_names.push_back(detail::format("Omega_%d", i + 1));
    out.input_names.push_back(detail::format(options.motor_states ? "Omega_cmd_%d" : "f_%d", i + 1));
  }
  std::vector<Eigen::Index> q_state(2 * Nr, -1), qd_state(2 * Nr, -1), q_input(2 * Nr, -1);
  for (int i = 0; i < Nr; ++i) {
    const RotorSpec<double>& r = v.rotors[static_cast<std::size_t>(i)];
    for (int j = 0; j < r.num_joints; ++j) {
      const std::size_t c = static_cast<std::size_t>(2 * i + j);
      const ServoKind kind =
          options.servo_states ? r.joints[static_cast<std::size_t>(j)].servo.kind : ServoKind::None;
      if (kind != ServoKind::None) {
        q_state[c] = static_cast<Eigen::Index>(out.state_names.size());
        out.state_names.push_back(detail::format("q_%d_%d", i + 1, j + 1));
      }
      if (kind == ServoKind::SecondOrder) {
        qd_state[c] = static_cast<Eigen::Index>(out.state_names.size());
        out.state_names.push_back(detail::format("qdot_%d_%d", i + 1, j + 1));
      }
      q_input[c] = static_cast<Eigen::Index>(out.input_names.size());
      out.input_names.push_back(detail::format("q_cmd_%d_%d", i + 1, j + 1));
    }
  }
  const Eigen::Index nx = static_cast<Eigen::Index>(out.state_names.size());
  const Eigen::Index nu = static_cast<Eigen::Index>(out.input_names.size());
  MatrixX<double> A = MatrixX<double>::Zero(nx, nx), B = MatrixX<double>::Zero(nx, nu);

  // Jacobians at the trim: ω = ω_eq, q̇ = 0, Ω̇ = 0.
  RotorState<double, Nr> st;
  for (int i = 0; i < Nr; ++i) {
    st.Omega(i) = rotor_speed_for_thrust(v.rotors[static_cast<std::size_t>(i)],
                                         static_cast<double>(trim.f(i)));
  }
  st.q = trim.q.template cast<double>();
  const V3 w_eq = trim.omega_B.template cast<double>();
  WrenchJacobians<double, Nr> J;
  wrench_jacobians(v, options.terms, st, w_eq, J);
  Vector<double, 6> w0;
  rotor_wrench(v, options.terms, st, w_eq, w0);
  const Matrix<double, 3, 3> R_eq = trim.R_WB().template cast<double>();
  const double m = v.mass;
  const Matrix<double, 3, 3>& Ji = v.J_inv;
  // Rows: δv̇ = Rf · (force part), δω̇ = Rm · (moment part).
  const auto force_rows = [&](const Vector<double, 6>& dw) -> V3 { return R_eq * dw.tail<3>() / m; };
  const auto moment_rows = [&](const Vector<double, 6>& dw) -> V3 { return Ji * dw.head<3>(); };

  A.block<3, 3>(0, 3).setIdentity();
  A.block<3, 3>(3, 6) = -R_eq * detail::skew(V3(w0.tail<3>())) / m;
  A.block<3, 3>(6, 6) = -detail::skew(w_eq);
  A.block<3, 3>(6, 9).setIdentity();
  A.block<3, 3>(9, 9) = Ji * (J.J_w_omega.template topRows<3>() + detail::skew(V3(v.J * w_eq)) -
                              detail::skew(w_eq) * v.J);
  for (int i = 0; i < Nr; ++i) {
    const RotorSpec<double>& r = v.rotors[static_cast<std::size_t>(i)];
    const Vector<double, 6> dW = J.J_w_Omega.col(i), dWd = J.J_w_Omega_dot.col(i);
    if (options.motor_states) {
      const double tau = 0.5 * (r.coefficients.tau_up + r.coefficients.tau_down);
      const Eigen::Index xo = x_motor + i;
      A.block<3, 1>(3, xo) = force_rows(dW);
      A.block<3, 1>(9, xo) = moment_rows(dW) - moment_rows(dWd) / tau;  // spin-up: Ω̇ = (u − Ω)/τ
      A(xo, xo) = -1.0 / tau;
      B(xo, i) = 1.0 / tau;
      B.block<3, 1>(9, i) = moment_rows(dWd) / tau;
    } else {
      const double Om = std::abs(st.Omega(i));
      // ∂w/∂f = ∂w/∂Ω / (2 k_f |Ω|); at f = 0 (infinite slope of the gyroscopic part) the
      // static column.
      const Vector<double, 6> dwdf =
          Om > 0.0 ? Vector<double, 6>(dW / (2.0 * r.coefficients.k_f * Om))
                   : Vector<double, 6>(J.J_w_f.col(i));
      B.block<3, 1>(3, i) = force_rows(dwdf);
      B.block<3, 1>(9, i) = moment_rows(dwdf);
    }
    for (int j = 0; j < r.num_joints; ++j) {
      const std::size_t c = static_cast<std::size_t>(2 * i + j);
      const Eigen::Index col = 2 * i + j;
      const Vector<double, 6> dq = J.J_w_q.col(col), dqd = J.J_w_qdot.col(col);
      const V3 accel_q = force_rows(dq), alpha_q = moment_rows(dq), alpha_qd = moment_rows(dqd);
      const TiltJoint<double>& jt = r.joints[static_cast<std::size_t>(j)];
      const Eigen::Index u = q_input[c];
      if (q_state[c] < 0) {  // the angle is an input; its rate is not modelled
        B.block<3, 1>(3, u) += accel_q;
        B.block<3, 1>(9, u) += alpha_q;
        continue;
      }
      const TiltServoLinearModel<double> sm = tilt_servo_linear_model(jt);
      const Eigen::Index xq = q_state[c];
      A.block<3, 1>(3, xq) += accel_q;
      A.block<3, 1>(9, xq) += alpha_q;
      if (qd_state[c] >= 0) {
        const Eigen::Index xqd = qd_state[c];
        A.block<3, 1>(3, xqd) += force_rows(dqd);
        A.block<3, 1>(9, xqd) += alpha_qd;
        A(xq, xqd) = 1.0;
        A(xqd, xq) = sm.A(1, 0);
        A(xqd, xqd) = sm.A(1, 1);
        B(xqd, u) = sm.B(1);
      } else {  // FirstOrder: q̇ = (q_cmd − q)/τ enters the gyroscopic torque
        A(xq, xq) = sm.A(0, 0);
        B(xq, u) = sm.B(0);
        A.block<3, 1>(9, xq) += alpha_qd * sm.A(0, 0);
        B.block<3, 1>(9, u) += alpha_qd * sm.B(0);
      }
    }
  }
  out.A = A.template cast<Scalar>();
  out.B = B.template cast<Scalar>();
  return out;
}

}  // namespace tiltctl
