#pragma once

/// \file
/// The solver behind `trim` (dynamics/trim.hpp): the balance residual and its Jacobian in the
/// unknowns x = [f (Nr), s (K actuator positions), roll, pitch (underactuated only)], an SQP
/// on the bundled active-set QP, and the diagnosis of an infeasible trim. Design time.

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/QR>

#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/tilt_coupling.hpp"
#include "tiltctl/dynamics/vehicle.hpp"
#include "tiltctl/dynamics/wrench.hpp"
#include "tiltctl/dynamics/wrench_jacobians.hpp"
#include "tiltctl/qp/active_set_solver.hpp"

namespace tiltctl::detail {

/// R_WB = Rz(yaw) Ry(pitch) Rx(roll).
inline Matrix<double, 3, 3> trim_rotation(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Vector<double, 3>::UnitZ()) *
          Eigen::AngleAxisd(pitch, Vector<double, 3>::UnitY()) *
          Eigen::AngleAxisd(roll, Vector<double, 3>::UnitX()))
      .toRotationMatrix();
}

/// Everything the trim iteration needs, in double.
template <int Nr>
struct TrimProblem {
  const Vehicle<double, Nr>* v = nullptr;
  TiltActuatorMap<double, Nr> map{};
  Matrix<double, 2 * Nr, 2 * Nr> D = Matrix<double, 2 * Nr, 2 * Nr>::Zero();  ///< ∂q/∂s
  int K = 0;                    ///< actuators
  bool free_attitude = false;   ///< roll, pitch are unknowns (underactuated)
  bool fully_actuated = true;   ///< rank [∂w/∂f, ∂w/∂s] = 6
  int rank = 6;                 ///< that rank
  Eigen::Index n = 0;           ///< unknowns
  double roll = 0, pitch = 0, yaw = 0;        ///< [rad] commanded
  Vector<double, 3> c_W = Vector<double, 3>::Zero();    ///< [N] m (a + g e3) − F_ext
  Vector<double, 3> omega = Vector<double, 3>::Zero();  ///< [rad/s] body rate
  Vector<double, 3> M_req = Vector<double, 3>::Zero();  ///< [N m] ω × J ω
  WrenchTerms terms{};
  double tilt_weight = 0, tol = 1e-12, mg = 1, f_ref = 1;
  int max_iterations = 100;
  VectorX<double> lb, ub, centre;  ///< (n) hard bounds; centre of each range
};

/// r = w(x) − w_required (6) and optionally J = ∂r/∂x (6×n).
template <int Nr>
void trim_eval(const TrimProblem<Nr>& P, const VectorX<double>& x, Vector<double, 6>& r,
               MatrixX<double>* J) {
  const Vehicle<double, Nr>& v = *P.v;
  Vector<double, 2 * Nr> s = Vector<double, 2 * Nr>::Zero();
  s.head(P.K) = x.segment(Nr, P.K);
  RotorState<double, Nr> st;
  joint_angles_from_actuators(P.map, s, st.q);
  for (int i = 0; i < Nr; ++i) st.Omega(i) = rotor_speed_for_thrust(v.rotors[static_cast<std::size_t>(i)], x(i));
  const double roll = P.free_attitude ? x(Nr + P.K) : P.roll;
  const double pitch = P.free_attitude ? x(Nr + P.K + 1) : P.pitch;
  const Vector<double, 3> F_req = trim_rotation(roll, pitch, P.yaw).transpose() * P.c_W;
  Vector<double, 6> w;
  rotor_wrench(v, P.terms, st, P.omega, w);
  r.head<3>() = w.head<3>() - P.M_req;
  r.tail<3>() = w.tail<3>() - F_req;
  if (J == nullptr) return;
  WrenchJacobians<double, Nr> WJ;
  wrench_jacobians(v, P.terms, st, P.omega, WJ);
  J->setZero(6, P.n);
  const bool gyro = P.terms.gyroscopic && P.omega.squaredNorm() > 0.0;
  for (int i = 0; i < Nr; ++i) {
    const double kf = v.rotors[static_cast<std::size_t>(i)].coefficients.k_f;
    const double Om = std::abs(st.Omega(i));
    // ∂w/∂f = ∂w/∂Ω · dΩ/df, dΩ/df = 1/(2 k_f |Ω|); the gyroscopic part (∝ Ω) has an infinite
    // slope at f = 0, where only the static column is used.
    if (gyro && Om > 1e-9) {
      J->col(i) = WJ.J_w_Omega.col(i) / (2.0 * kf * Om);
    } else {
      J->col(i) = WJ.J_w_f.col(i);
    }
  }
  const Matrix<double, 6, 2 * Nr> Js = WJ.J_w_q * P.D;
  J->middleCols(Nr, P.K) = Js.leftCols(P.K);
  if (P.free_attitude) {  // ∂F_req/∂φ = F_req × e1, ∂F_req/∂θ = −(Rx(φ)ᵀ e2) × F_req
    J->col(Nr + P.K).template tail<3>() = Vector<double, 3>::UnitX().cross(F_req);
    J->col(Nr + P.K + 1).template tail<3>() =
        Vector<double, 3>(0.0, std::cos(roll), -std::sin(roll)).cross(F_req);
  }
}

enum class TrimSqpEnd { Converged, Stalled };

/// Minimum-norm Gauss–Newton steps in the variables off their bounds (the QP meets the
/// linearised balance only to its own tolerance), kept while they lower the residual.
template <int Nr>
void trim_polish(const TrimProblem<Nr>& P, VectorX<double>& x, const VectorX<double>& lb,
                 const VectorX<double>& ub, double& residual) {
  Vector<double, 6> r;
  MatrixX<double> J(6, P.n);
  for (int k = 0; k < 3; ++k) {
    trim_eval(P, x, r, &J);
    for (Eigen::Index j = 0; j < P.n; ++j) {
      if (x(j) <= lb(j) + 1e-12 || x(j) >= ub(j) - 1e-12) J.col(j).setZero();
    }
    VectorX<double> xt = x + J.completeOrthogonalDecomposition().solve(-r);
    xt = xt.cwiseMax(lb).cwiseMin(ub);
    Vector<double, 6> rt;
    trim_eval(P, xt, rt, nullptr);
    if (!(rt.norm() < residual)) return;
    x = xt;
    residual = rt.norm();
  }
}

/// SQP for min ½ Σ wdiag (x − centre)² s.t. r(x) = 0, lb <= x <= ub. Each step solves the QP
/// on the linearised balance with the Hessian of the Lagrangian (finite differences of Jᵀy,
/// made positive definite by adding ρ JᵀJ, which leaves the QP's minimiser unchanged, or by
/// clipping its eigenvalues), a small proximal term and step caps; when that QP is infeasible
/// a bounded Gauss–Newton step min ||J d + r||² is taken instead.
template <int Nr>
TrimSqpEnd trim_sqp(const TrimProblem<Nr>& P, VectorX<double>& x, const VectorX<double>& lb,
                    const VectorX<double>& ub, const VectorX<double>& wdiag, int& iterations,
                    double& residual) {
  const Eigen::Index n = P.n;
  VectorX<double> scale = VectorX<double>::Ones(n);
  scale.head(Nr).setConstant(P.f_ref);
  VectorX<double> cap = 0.5 * scale;  // [N] f_ref/2, [rad] 0.5 per step
  VectorX<double> prox = VectorX<double>::Constant(n, 1e-4);
  prox.head(Nr).setConstant(1e-8 / (P.f_ref * P.f_ref));
  Vector<double, 6> r, rp, rm;
  MatrixX<double> J(6, n), Jp(6, n), Jm(6, n);
  VectorX<double> y = VectorX<double>::Zero(6), d(n);
  const MatrixX<double> none(0, n);
  const VectorX<double> none_v(0);
  bool last_small = false, last_qp = false;
  int stalls = 0;
  for (int it = 0; it <= P.max_iterations; ++it) {
    x = x.cwiseMax(lb).cwiseMin(ub);
    trim_eval(P, x, r, &J);
    residual = r.norm();
    iterations = it;
    if (!std::isfinite(residual)) return TrimSqpEnd::Stalled;
    if (residual <= P.tol * P.mg && last_small && last_qp) {
      trim_polish(P, x, lb, ub, residual);
      return TrimSqpEnd::Converged;
    }
    if (it == P.max_iterations) break;
    MatrixX<double> H = MatrixX<double>(wdiag.asDiagonal());
    if (y.squaredNorm() > 0.0) {  // ∇²(yᵀ r) by central differences of Jᵀ y
      MatrixX<double> Hy(n, n);
      for (Eigen::Index j = 0; j < n; ++j) {
        const double h = 1e-6 * scale(j);
        VectorX<double> xp = x, xm = x;
        xp(j) += h;
        xm(j) -= h;
        trim_eval(P, xp, rp, &Jp);
        trim_eval(P, xm, rm, &Jm);
        Hy.col(j) = (Jp.transpose() * y - Jm.transpose() * y) / (2.0 * h);
      }
      H += 0.5 * (Hy + Hy.transpose());
    }
    H.diagonal() += prox;
    if (Eigen::LLT<MatrixX<double>>(H).info() != Eigen::Success) {
      bool pd = false;
      const MatrixX<double> JtJ = J.transpose() * J;
      for (double rho = 1e-2 / (P.f_ref * P.f_ref); rho < 1e12 && !pd; rho *= 10.0) {
        MatrixX<double> Ht = H + rho * JtJ;
        if (Eigen::LLT<MatrixX<double>>(Ht).info() == Eigen::Success) {
          H = Ht;
          pd = true;
        }
      }
      if (!pd) {
        Eigen::SelfAdjointEigenSolver<MatrixX<double>> es(H);
        VectorX<double> l = es.eigenvalues().cwiseMax(prox.minCoeff());
        H = es.eigenvectors() * l.asDiagonal() * es.eigenvectors().transpose();
      }
    }
    const VectorX<double> g = wdiag.cwiseProduct(x - P.centre);
    const VectorX<double> lo = (lb - x).cwiseMax(-cap), hi = (ub - x).cwiseMin(cap);
    qp::ActiveSetSolver<double> qp;
    const VectorX<double> rhs = -r;
    bool qp_ok = qp.setup(H, J) == Status::Ok && qp.solve(g, lo, hi, rhs, rhs) == Status::Ok;
    if (qp_ok) {
      d = qp.x();
      y = qp.multipliers_constraints();
    } else {  // the linearised balance cannot be met within the bounds and caps
      MatrixX<double> Hls = J.transpose() * J;
      Hls.diagonal() += 1e-10 * (Hls.diagonal().maxCoeff() + 1.0) * VectorX<double>::Ones(n);
      qp::ActiveSetSolver<double> ls;
      if (ls.setup(Hls, none) != Status::Ok ||
          ls.solve(J.transpose() * r, lo, hi, none_v, none_v) != Status::Ok) {
        return TrimSqpEnd::Stalled;
      }
      d = ls.x();
      y.setZero();
    }
    const double step = d.cwiseQuotient(scale).cwiseAbs().maxCoeff();
    last_small = step <= 1e-9;
    last_qp = qp_ok;
    stalls = (!qp_ok && step <= 1e-12) ? stalls + 1 : 0;
    if (stalls >= 3) return TrimSqpEnd::Stalled;
    x += d;
  }
  return TrimSqpEnd::Stalled;
}

}  // namespace tiltctl::detail
