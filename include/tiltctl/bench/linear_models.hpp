#pragma once

/// \file
/// The linear models of the TRBC bench, built from a parameter set: the full model 5.40–5.42
/// (B_TB rebuilt from eq 8.1, as the printed 5.42 is missing), its attitude and altitude parts
/// (§7.2, eq 8.24), the decoupled lateral model 8.2, the MPC prediction models 8.10 (no tilt
/// dynamics) and 8.14 (tilt servos 8.13 included), both with the inner attitude loop closed,
/// and the 10-state observer model 8.16. State orders follow the thesis equation of each one.

#include <string>

#include "tiltctl/bench/parameters.hpp"
#include "tiltctl/core/c2d.hpp"
#include "tiltctl/core/state_space.hpp"
#include "tiltctl/dynamics/servo_model.hpp"

namespace tiltctl::bench {

/// Indices of χ = [θ1 θ2 θ4 θ̇1 θ̇2 θ̇4] (eq 5.38) and of υ = [f1 f2 α1 α2] (eq 5.39).
enum BenchState : int { kTheta1 = 0, kTheta2, kTheta4, kTheta1Dot, kTheta2Dot, kTheta4Dot };
enum BenchInput : int { kF1 = 0, kF2, kAlpha1, kAlpha2 };

/// Eq 5.40: χ̇ = A_TB χ + B_TB υ, y = χ (C_TB = I: every state is measured). 6 states,
/// 4 inputs (perturbations about hover).
template <class Scalar>
ContinuousModel<Scalar> bench_linear_model(const BenchParameters<Scalar>& p) {
  ContinuousModel<Scalar> m;
  m.A = MatrixX<Scalar>::Zero(6, 6);
  m.B = MatrixX<Scalar>::Zero(6, 4);
  m.A(kTheta1, kTheta1Dot) = m.A(kTheta2, kTheta2Dot) = m.A(kTheta4, kTheta4Dot) = Scalar(1);
  m.A(kTheta1Dot, kTheta4) = -p.a41;
  m.A(kTheta1Dot, kTheta1Dot) = -p.mu1;
  m.A(kTheta2Dot, kTheta4) = p.a42;
  m.A(kTheta2Dot, kTheta2Dot) = -p.mu2;
  m.A(kTheta4Dot, kTheta4) = -p.c;
  m.A(kTheta4Dot, kTheta4Dot) = -p.mu4;
  m.B(kTheta1Dot, kAlpha1) = p.e_tilt[0];
  m.B(kTheta1Dot, kAlpha2) = -p.e_tilt[1];
  m.B(kTheta2Dot, kF1) = m.B(kTheta2Dot, kF2) = p.b2;
  m.B(kTheta4Dot, kF1) = p.L[0];
  m.B(kTheta4Dot, kF2) = -p.L[1];
  m.C = MatrixX<Scalar>::Identity(6, 6);
  m.D = MatrixX<Scalar>::Zero(6, 4);
  return m;
}

/// The LQT design plant of §7.3.3: eq 5.40 with inputs [f1 f2] (fixed rotors) or [f1 f2 α1 α2]
/// (tilting rotors) and tracked outputs y = [θ1 θ2].
template <class Scalar>
ContinuousModel<Scalar> lqt_design_model(const BenchParameters<Scalar>& p, bool tilting) {
  ContinuousModel<Scalar> m = bench_linear_model(p);
  const Eigen::Index nu = tilting ? 4 : 2;
  m.B = m.B.leftCols(nu).eval();
  m.C = MatrixX<Scalar>::Zero(2, 6);
  m.C(0, kTheta1) = m.C(1, kTheta2) = Scalar(1);
  m.D = MatrixX<Scalar>::Zero(2, nu);
  return m;
}

/// The attitude model of §7.2.2 (eq 7.15's plant): x = [θ4 θ̇4], u = [f1 f2], y = θ4.
template <class Scalar>
ContinuousModel<Scalar> attitude_model(const BenchParameters<Scalar>& p) {
  ContinuousModel<Scalar> m;
  m.A = MatrixX<Scalar>(2, 2);
  m.A << Scalar(0), Scalar(1), -p.c, -p.mu4;
  m.B = MatrixX<Scalar>(2, 2);
  m.B << Scalar(0), Scalar(0), p.L[0], -p.L[1];
  m.C = MatrixX<Scalar>(1, 2);
  m.C << Scalar(1), Scalar(0);
  m.D = MatrixX<Scalar>::Zero(1, 2);
  return m;
}

/// The altitude model of §8.5.2 (eq 8.24): x = [θ2 θ̇2], u = [f1 f2], y = θ2.
template <class Scalar>
ContinuousModel<Scalar> altitude_model(const BenchParameters<Scalar>& p) {
  ContinuousModel<Scalar> m;
  m.A = MatrixX<Scalar>(2, 2);
  m.A << Scalar(0), Scalar(1), Scalar(0), -p.mu2;
  m.B = MatrixX<Scalar>(2, 2);
  m.B << Scalar(0), Scalar(0), p.b2, p.b2;
  m.C = MatrixX<Scalar>(1, 2);
  m.C << Scalar(1), Scalar(0);
  m.D = MatrixX<Scalar>::Zero(1, 2);
  return m;
}

/// Eq 8.2, the lateral–attitude part of 8.1: χ = [θ4 θ̇4 θ1 θ̇1], υ = [f1 f2 α1 α2].
template <class Scalar>
ContinuousModel<Scalar> decoupled_model(const BenchParameters<Scalar>& p) {
  ContinuousModel<Scalar> m;
  m.A = MatrixX<Scalar>::Zero(4, 4);
  m.A(0, 1) = m.A(2, 3) = Scalar(1);
  m.A(1, 0) = -p.c;
  m.A(1, 1) = -p.mu4;
  m.A(3, 0) = -p.a41;
  m.A(3, 3) = -p.mu1;
  m.B = MatrixX<Scalar>::Zero(4, 4);
  m.B(1, kF1) = p.L[0];
  m.B(1, kF2) = -p.L[1];
  m.B(3, kAlpha1) = p.e_tilt[0];
  m.B(3, kAlpha2) = -p.e_tilt[1];
  m.C = MatrixX<Scalar>::Identity(4, 4);
  m.D = MatrixX<Scalar>::Zero(4, 4);
  return m;
}

/// Eq 8.16: x = [θ4 θ̇4 θ1 θ̇1 θ2 θ̇2 αef1 αef2 α̇ef1 α̇ef2], u = [f1 f2 α1 α2] (α = the servo
/// commands), y = the six joint states (C = [I6 0]; the printed 8.17 is garbled). The tilt
/// effectiveness acts through the effective tilts of the servo model 8.13.
template <class Scalar>
ContinuousModel<Scalar> observer_model(const BenchParameters<Scalar>& p) {
  ContinuousModel<Scalar> m;
  m.A = MatrixX<Scalar>::Zero(10, 10);
  m.B = MatrixX<Scalar>::Zero(10, 4);
  m.A.topLeftCorner(4, 4) = decoupled_model(p).A;
  m.A(4, 5) = Scalar(1);
  m.A(5, 5) = -p.mu2;
  m.A(3, 6) = p.e_tilt[0];
  m.A(3, 7) = -p.e_tilt[1];
  for (int i = 0; i < 2; ++i) {
    // The servo's (A, B) in [αef_i, α̇ef_i], spread over 8.16's order [αef1 αef2 α̇ef1 α̇ef2].
    const auto s = servo_linear_model(p.servo[static_cast<std::size_t>(i)]);
    const int q = 6 + i, qd = 8 + i;
    m.A(q, q) = s.A(0, 0);
    m.A(q, qd) = s.A(0, 1);
    m.A(qd, q) = s.A(1, 0);
    m.A(qd, qd) = s.A(1, 1);
    m.B(q, 2 + i) = s.B(0);
    m.B(qd, 2 + i) = s.B(1);
  }
  m.B(1, kF1) = p.L[0];
  m.B(1, kF2) = -p.L[1];
  m.B(5, kF1) = m.B(5, kF2) = p.b2;
  m.C = MatrixX<Scalar>::Zero(6, 10);
  m.C.leftCols(6).setIdentity();
  m.D = MatrixX<Scalar>::Zero(6, 4);
  return m;
}

/// A lateral MPC prediction model with the inner attitude loop υ1 = −K̄ χ1 closed: the
/// discrete x(k+1) = A x(k) + B [α1 α2](k), tracked outputs y = [θ1 θ̇1] (eq 8.12).
template <class Scalar>
struct LateralModel {
  DiscreteModel<Scalar> model;  ///< (n×n, n×2) with n = 4 (eq 8.10) or 8 (eq 8.14)
  MatrixX<Scalar> C;            ///< (2×n) y = [θ1 θ̇1]
};

namespace detail {

// ZOH of a continuous model whose inputs are [f1 f2 α1 α2] and whose first two states are
// χ1 = [θ4 θ̇4]; then A ← Ad − Bd_f K̄ on χ1's columns, B ← Bd_α (eqs 8.9–8.10, 8.14).
template <class Scalar>
Result<LateralModel<Scalar>> close_inner_loop(
    const ContinuousModel<Scalar>& c, const tiltctl::detail::NonDeduced<MatrixX<Scalar>>& K_bar,
    Scalar Ts) {
  using Out = Result<LateralModel<Scalar>>;
  if (K_bar.rows() != 2 || K_bar.cols() != 2 || !K_bar.allFinite())
    return Out::failure(Status::InvalidArgument,
                        "lateral model: the inner-loop gain K_bar must be a finite 2x2 matrix "
                        "(u = [f1 f2] from x = [theta4 theta4_dot], eq 8.6)");
  const auto d = c2d_zoh(c.A, c.B, Ts);
  if (!d.ok()) return Out::failure(d.status(), std::string("lateral model: ") + d.message());
  const Eigen::Index n = c.A.rows();
  LateralModel<Scalar> out;
  out.model.A = d.value().A;
  out.model.A.leftCols(2) -= d.value().B.leftCols(2) * K_bar;
  out.model.B = d.value().B.rightCols(2);
  out.model.Ts = Ts;
  out.C = MatrixX<Scalar>::Zero(2, n);
  out.C(0, 2) = out.C(1, 3) = Scalar(1);
  return Out(std::move(out));
}

}  // namespace detail

/// Eq 8.10: the lateral model of §8.5.1, without tilt dynamics: x = [θ4 θ̇4 θ1 θ̇1].
/// \return `InvalidArgument` for a K̄ that is not 2×2 and finite, or Ts ≤ 0. Design time.
template <class Scalar>
Result<LateralModel<Scalar>> lateral_model_without_tilt_dynamics(
    const BenchParameters<Scalar>& p, const tiltctl::detail::NonDeduced<MatrixX<Scalar>>& K_bar,
    Scalar Ts) {
  return detail::close_inner_loop(decoupled_model(p), K_bar, Ts);
}

/// Eq 8.14: the lateral model of §8.5.2, the tilt servos 8.13 included:
/// x = [θ4 θ̇4 θ1 θ̇1 αef1 α̇ef1 αef2 α̇ef2], u = [αcm1 αcm2] (8.13's state order, typo fixed).
/// \return `InvalidArgument` for a K̄ that is not 2×2 and finite, or Ts ≤ 0. Design time.
template <class Scalar>
Result<LateralModel<Scalar>> lateral_model_with_tilt_dynamics(
    const BenchParameters<Scalar>& p, const tiltctl::detail::NonDeduced<MatrixX<Scalar>>& K_bar,
    Scalar Ts) {
  const ContinuousModel<Scalar> d = decoupled_model(p);
  ContinuousModel<Scalar> c;
  c.A = MatrixX<Scalar>::Zero(8, 8);
  c.B = MatrixX<Scalar>::Zero(8, 4);
  c.A.topLeftCorner(4, 4) = d.A;
  c.B.topLeftCorner(4, 2) = d.B.leftCols(2);
  for (int i = 0; i < 2; ++i) {
    const auto s = servo_linear_model(p.servo[static_cast<std::size_t>(i)]);
    const int a = 4 + 2 * i;    // αef_i, α̇ef_i
    c.A(3, a) = d.B(3, 2 + i);  // the tilt effectiveness acts through αef_i
    c.A.template block<2, 2>(a, a) = s.A;
    c.B.template block<2, 1>(a, 2 + i) = s.B;
  }
  return detail::close_inner_loop(c, K_bar, Ts);
}

}  // namespace tiltctl::bench
