#pragma once

/// \file
/// Analytic linearisation about a hover trim (docs/model.md §2.10) with an error-state attitude
/// R = R_eq Exp(δθ), the servo states of the tilt joints, thrusts and tilt commands as inputs.
/// Discretise the result with `c2d_zoh` (core). Design time.

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/actuators.hpp"
#include "tiltctl/dynamics/detail/rotation.hpp"
#include "tiltctl/dynamics/hover_trim.hpp"
#include "tiltctl/dynamics/vehicle.hpp"
#include "tiltctl/dynamics/wrench.hpp"
#include "tiltctl/dynamics/wrench_jacobians.hpp"

namespace tiltctl {

/// A continuous linear model δẋ = A δx + B δu about a hover trim.
///
/// States: [δp_W (3), δv_W (3), δθ (3, body error angle), δω_B (3)], then for each tilt joint
/// in rotor order its servo states: [δq, δq̇] (SecondOrder), [δq] (FirstOrder), none (None:
/// the joint angle is an input). Inputs: [δf (Nr thrusts), δq_cmd (one per tilt joint)].
/// Motors are taken as ideal (thrust is the input), so the spin-up torque does not appear.
template <class Scalar>
struct HoverLinearisation {
  MatrixX<Scalar> A;  ///< (nx×nx)
  MatrixX<Scalar> B;  ///< (nx×nu)
  std::vector<std::string> state_names;  ///< nx names ("p_x", ..., "q_2_1", "qdot_2_1")
  std::vector<std::string> input_names;  ///< nu names ("f_1", ..., "q_cmd_2_1")
};

/// Linearises the vehicle about `trim` (thrusts, tilts, roll and pitch; v = ω = 0), with all
/// the wrench terms of `terms` (docs/model.md §2.10):
///   m δv̇ = −R_eq [F_eq]× δθ + R_eq (∂F/∂f δf + ∂F/∂q δq),   δθ̇ = δω,
///   J δω̇ = ∂M/∂f δf + ∂M/∂q δq + Σ[H_i]× δω + Σ [H_i]× ē_ij δq̇_ij.
/// \note Design time; computed in double and rounded to Scalar.
template <class Scalar, int Nr>
Result<HoverLinearisation<Scalar>> linearize_hover(const Vehicle<Scalar, Nr>& vehicle,
                                                   const HoverTrim<Scalar, Nr>& trim,
                                                   const WrenchTerms& terms = WrenchTerms{}) {
  using Out = HoverLinearisation<Scalar>;
  if (!trim.f.allFinite() || !trim.q.allFinite() ||
      !std::isfinite(static_cast<double>(trim.roll)) ||
      !std::isfinite(static_cast<double>(trim.pitch))) {
    return Result<Out>::failure(Status::InvalidArgument,
                                "linearize_hover: the trim has non-finite entries");
  }
  const Vehicle<double, Nr> v = vehicle.template cast<double>();
  // Layout.
  Out out;
  const char* axes = "xyz";
  for (const char* base : {"p_", "v_", "theta_", "omega_"}) {
    for (int a = 0; a < 3; ++a) out.state_names.push_back(std::string(base) + axes[a]);
  }
  std::vector<Eigen::Index> q_state(static_cast<std::size_t>(2 * Nr), -1),
      qd_state(static_cast<std::size_t>(2 * Nr), -1), q_input(static_cast<std::size_t>(2 * Nr), -1);
  for (int i = 0; i < Nr; ++i) out.input_names.push_back(detail::format("f_%d", i + 1));
  for (int i = 0; i < Nr; ++i) {
    const RotorSpec<double>& r = v.rotors[static_cast<std::size_t>(i)];
    for (int j = 0; j < r.num_joints; ++j) {
      const std::size_t c = static_cast<std::size_t>(2 * i + j);
      const ServoKind kind = r.joints[static_cast<std::size_t>(j)].servo.kind;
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

  // Jacobians at the trim (ω = 0, q̇ = 0, Ω̇ = 0).
  RotorState<double, Nr> st;
  for (int i = 0; i < Nr; ++i) {
    st.Omega(i) = rotor_speed_for_thrust(v.rotors[static_cast<std::size_t>(i)],
                                         static_cast<double>(trim.f(i)));
  }
  st.q = trim.q.template cast<double>();
  WrenchJacobians<double, Nr> J;
  wrench_jacobians(v, terms, st, Vector<double, 3>::Zero().eval(), J);
  Vector<double, 6> w_eq;
  rotor_wrench(v, terms, st, Vector<double, 3>::Zero().eval(), w_eq);
  const Matrix<double, 3, 3> R_eq =
      (Eigen::AngleAxisd(static_cast<double>(trim.pitch), Vector<double, 3>::UnitY()) *
       Eigen::AngleAxisd(static_cast<double>(trim.roll), Vector<double, 3>::UnitX()))
          .toRotationMatrix();
  const double m = v.mass;
  const Matrix<double, 3, 3> Jinv = v.J_inv;

  A.block<3, 3>(0, 3).setIdentity();                                       // δṗ = δv
  A.block<3, 3>(3, 6) = -R_eq * detail::skew(Vector<double, 3>(w_eq.template tail<3>())) / m;  // −R[F]×δθ/m
  A.block<3, 3>(6, 9).setIdentity();                                       // δθ̇ = δω
  A.block<3, 3>(9, 9) = Jinv * J.J_w_omega.template topRows<3>();                  // Σ[H]× δω
  B.block(3, 0, 3, Nr) = R_eq * J.J_w_f.template bottomRows<3>() / m;
  B.block(9, 0, 3, Nr) = Jinv * J.J_w_f.template topRows<3>();
  for (int i = 0; i < Nr; ++i) {
    const RotorSpec<double>& r = v.rotors[static_cast<std::size_t>(i)];
    for (int j = 0; j < r.num_joints; ++j) {
      const std::size_t c = static_cast<std::size_t>(2 * i + j);
      const Eigen::Index col = 2 * i + j;
      const Vector<double, 3> dF = J.J_w_q.col(col).template tail<3>(), dM = J.J_w_q.col(col).template head<3>();
      const Vector<double, 3> dMqd = J.J_w_qdot.col(col).template head<3>();
      const Vector<double, 3> accel_q = R_eq * dF / m, alpha_q = Jinv * dM, alpha_qd = Jinv * dMqd;
      const TiltJoint<double>& jt = r.joints[static_cast<std::size_t>(j)];
      const TiltServoLinearModel<double> sm = tilt_servo_linear_model(jt);
      const Eigen::Index u = q_input[c];
      if (jt.servo.kind == ServoKind::None) {  // q is the input; q̇ unmodelled
        B.block<3, 1>(3, u) += accel_q;
        B.block<3, 1>(9, u) += alpha_q;
        continue;
      }
      const Eigen::Index xq = q_state[c];
      A.block<3, 1>(3, xq) += accel_q;
      A.block<3, 1>(9, xq) += alpha_q;
      if (jt.servo.kind == ServoKind::SecondOrder) {
        const Eigen::Index xqd = qd_state[c];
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
