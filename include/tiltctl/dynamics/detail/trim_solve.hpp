#pragma once

/// \file
/// Set-up, seed and diagnosis of `trim` (dynamics/trim.hpp) around the SQP of
/// detail/trim_solver.hpp: full actuation from the rank of the wrench map, the bounds, the
/// least-squares seed, and the relaxed solves that name the binding limit. Design time.

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/QR>
#include <Eigen/SVD>

#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/detail/trim_solver.hpp"
#include "tiltctl/dynamics/tilt_coupling.hpp"
#include "tiltctl/dynamics/wrench.hpp"

namespace tiltctl::detail {

/// What `solve_trim` found.
template <int Nr>
struct TrimOutcome {
  Status status = Status::Ok;
  std::string message;  ///< failure message, or the note of a returned trim
  bool feasible = true;
  Vector<double, Nr> f = Vector<double, Nr>::Zero(), Omega = Vector<double, Nr>::Zero();
  Matrix<double, Nr, 2> q = Matrix<double, Nr, 2>::Zero();
  Vector<double, 2 * Nr> s = Vector<double, 2 * Nr>::Zero();
  double roll = 0, pitch = 0, residual = 0;
  int iterations = 0;
};

/// "rotor i, tilt joint j" for an actuator that drives one joint, else "tilt actuator k".
template <int Nr>
std::string trim_actuator_name(const TrimProblem<Nr>& P, int k, int* slot_out) {
  int count = 0, slot = -1;
  for (int c = 0; c < 2 * Nr; ++c) {
    if (P.map.actuator_of_slot[static_cast<std::size_t>(c)] == k) {
      ++count;
      slot = c;
    }
  }
  *slot_out = count == 1 ? slot : -1;
  if (count == 1) return format("rotor %d, tilt joint %d", slot / 2 + 1, slot % 2 + 1);
  return format("tilt actuator %d (drives %d joints)", k, count);
}

/// Position of actuator k expressed as the reader knows it: the joint angle [rad] for a
/// dedicated actuator, the actuator position for a shared one.
template <int Nr>
double trim_actuator_value(const TrimProblem<Nr>& P, int slot, double s) {
  return slot < 0 ? s : P.map.gain(slot) * s + P.map.bias(slot);
}


/// Fills the problem for a commanded attitude / acceleration (see trim.hpp), decides full
/// actuation from the rank of [∂w/∂f, ∂w/∂s] at f = f_ref and centred tilts, and sets the
/// bounds: k_f ω_min² <= f <= k_f ω_max², s_min <= s <= s_max, |pitch| <= π/2.
template <int Nr>
void init_trim_problem(TrimProblem<Nr>& P) {
  const Vehicle<double, Nr>& v = *P.v;
  P.K = P.map.num_actuators;
  P.D = tilt_coupling_jacobian(P.map);
  P.mg = v.mass * v.gravity;
  P.f_ref = std::max(P.c_W.norm(), 1e-3 * v.mass * 9.81) / Nr;
  P.M_req = P.omega.cross(v.J * P.omega);
  const double inf = std::numeric_limits<double>::infinity();
  // Rank at a generic point (every rotor at f_ref: tilt columns scale with f).
  P.free_attitude = false;
  P.n = Nr + P.K;
  P.centre = VectorX<double>::Zero(P.n);
  for (int k = 0; k < P.K; ++k) P.centre(Nr + k) = 0.5 * (P.map.s_min(k) + P.map.s_max(k));
  {
    Vector<double, 6> r;
    MatrixX<double> J(6, P.n);
    VectorX<double> x = P.centre;
    x.head(Nr).setConstant(P.f_ref);
    trim_eval(P, x, r, &J);
    Eigen::JacobiSVD<MatrixX<double>> svd(J);
    const VectorX<double> sv = svd.singularValues();
    P.rank = 0;
    for (Eigen::Index i = 0; i < sv.size(); ++i) P.rank += sv(i) > 1e-9 * sv(0) ? 1 : 0;
  }
  P.fully_actuated = P.rank == 6;
  P.free_attitude = !P.fully_actuated;
  P.n = Nr + P.K + (P.free_attitude ? 2 : 0);
  P.lb = VectorX<double>::Constant(P.n, -inf);
  P.ub = VectorX<double>::Constant(P.n, inf);
  for (int i = 0; i < Nr; ++i) {
    const RotorCoefficients<double>& c = v.rotors[static_cast<std::size_t>(i)].coefficients;
    P.lb(i) = c.k_f * c.omega_min * c.omega_min;
    P.ub(i) = c.k_f * c.omega_max * c.omega_max;
  }
  for (int k = 0; k < P.K; ++k) {
    P.lb(Nr + k) = P.map.s_min(k);
    P.ub(Nr + k) = P.map.s_max(k);
  }
  const VectorX<double> c = P.centre;
  P.centre = VectorX<double>::Zero(P.n);
  P.centre.head(Nr + P.K) = c;
  if (P.free_attitude) {
    P.lb(Nr + P.K + 1) = -0.5 * 3.14159265358979323846;
    P.ub(Nr + P.K + 1) = 0.5 * 3.14159265358979323846;
  }
}

/// Seed: centred tilts; for an underactuated vehicle the attitude whose body z is along c_W
/// (yaw kept); least-squares thrusts at that point, kept at least f_ref / 20 (the tilt columns
/// vanish with the thrust) and inside the bounds.
template <int Nr>
VectorX<double> trim_seed(const TrimProblem<Nr>& P) {
  VectorX<double> x = P.centre;
  if (P.free_attitude) {
    const Vector<double, 3> t = trim_rotation(0.0, 0.0, P.yaw).transpose() * P.c_W.normalized();
    x(Nr + P.K) = -std::asin(std::max(-1.0, std::min(1.0, t.y())));
    x(Nr + P.K + 1) = std::atan2(t.x(), t.z());
  }
  x.head(Nr).setZero();
  Vector<double, 6> r;
  MatrixX<double> J(6, P.n);
  trim_eval(P, x, r, &J);
  const VectorX<double> f = J.leftCols(Nr).completeOrthogonalDecomposition().solve(-r);
  x.head(Nr) = f.cwiseMax(0.05 * P.f_ref);
  return x.cwiseMax(P.lb).cwiseMin(P.ub);
}

/// Solution x of problem P as an outcome.
template <int Nr>
TrimOutcome<Nr> trim_outcome(const TrimProblem<Nr>& P, const VectorX<double>& x, double residual,
                             int iterations) {
  TrimOutcome<Nr> o;
  o.f = x.head(Nr);
  for (int i = 0; i < Nr; ++i) o.Omega(i) = rotor_speed_for_thrust(P.v->rotors[static_cast<std::size_t>(i)], o.f(i));
  o.s.head(P.K) = x.segment(Nr, P.K);
  joint_angles_from_actuators(P.map, o.s, o.q);
  o.roll = P.free_attitude ? x(Nr + P.K) : P.roll;
  o.pitch = P.free_attitude ? x(Nr + P.K + 1) : P.pitch;
  o.residual = residual;
  o.iterations = iterations;
  if (P.free_attitude) {
    o.message = format("underactuated (rank %d of 6): roll and pitch follow the thrust direction; "
                       "the trim needs roll %.6g rad, pitch %.6g rad (commanded %.6g, %.6g; yaw "
                       "%.6g rad held)",
                       P.rank, o.roll, o.pitch, P.roll, P.pitch, P.yaw);
  }
  return o;
}

/// Runs the SQP; when no trim within the limits is found, solves twice more to name the
/// binding limit: with the thrust limits dropped (which thrust leaves its range, tilts held
/// within theirs) and with the tilt limits dropped (the smallest tilts that would do, thrusts
/// within range).
template <int Nr>
TrimOutcome<Nr> solve_trim(const TrimProblem<Nr>& P, bool allow_violation) {
  VectorX<double> w = VectorX<double>::Zero(P.n);
  w.head(Nr).setConstant(1.0 / (P.f_ref * P.f_ref));
  w.segment(Nr, P.K).setConstant(P.tilt_weight);
  const VectorX<double> seed = trim_seed(P);
  VectorX<double> x = seed;
  int it = 0;
  double res = 0;
  if (trim_sqp(P, x, P.lb, P.ub, w, it, res) == TrimSqpEnd::Converged) {
    return trim_outcome(P, x, res, it);
  }
  const double inf = std::numeric_limits<double>::infinity();
  // (a) thrust limits dropped.
  VectorX<double> lb = P.lb, ub = P.ub, xa = seed;
  lb.head(Nr).setConstant(-inf);
  ub.head(Nr).setConstant(inf);
  int ita = 0;
  double resa = 0;
  const bool a_ok = trim_sqp(P, xa, lb, ub, w, ita, resa) == TrimSqpEnd::Converged;
  std::string msg_a;
  if (a_ok) {
    int worst = -1;
    double viol = 1e-9 * P.f_ref;
    for (int i = 0; i < Nr; ++i) {
      const double e = std::max(P.lb(i) - xa(i), xa(i) - P.ub(i));
      if (e > viol) {
        viol = e;
        worst = i;
      }
    }
    if (worst < 0) return trim_outcome(P, xa, resa, ita);  // within the limits after all
    const bool low = xa(worst) < P.lb(worst);
    const RotorCoefficients<double>& c = P.v->rotors[static_cast<std::size_t>(worst)].coefficients;
    msg_a = format("thrust of rotor %d would be %.4g N, %s its %s %.4g N (speed %g rad/s),",
                   worst + 1, xa(worst), low ? "below" : "above", low ? "minimum" : "maximum",
                   low ? P.lb(worst) : P.ub(worst), low ? c.omega_min : c.omega_max);
    std::string held;
    for (int k = 0; k < P.K; ++k) {
      const double sk = xa(Nr + k);
      if (sk <= P.lb(Nr + k) + 1e-9 || sk >= P.ub(Nr + k) - 1e-9) {
        int slot = -1;
        const std::string who = trim_actuator_name(P, k, &slot);
        held += format("%s%s at its limit %.4g%s", held.empty() ? "" : ", ", who.c_str(),
                       trim_actuator_value(P, slot, sk), slot < 0 ? "" : " rad");
      }
    }
    if (!held.empty()) msg_a += " with " + held;
  }
  // (b) tilt limits dropped; the smallest tilts from the centres that balance.
  VectorX<double> xb = seed, wb = w;
  lb = P.lb;
  ub = P.ub;
  lb.segment(Nr, P.K).setConstant(-inf);
  ub.segment(Nr, P.K).setConstant(inf);
  wb.head(Nr) *= 1e-4;
  wb.segment(Nr, P.K).setConstant(1.0);
  int itb = 0;
  double resb = 0;
  std::string msg_b;
  if (P.K > 0 && trim_sqp(P, xb, lb, ub, wb, itb, resb) == TrimSqpEnd::Converged) {
    int worst = -1;
    double viol = 1e-9;
    for (int k = 0; k < P.K; ++k) {
      const double e = std::max(P.lb(Nr + k) - xb(Nr + k), xb(Nr + k) - P.ub(Nr + k));
      if (e > viol) {
        viol = e;
        worst = k;
      }
    }
    if (worst >= 0) {
      int slot = -1;
      const std::string who = trim_actuator_name(P, worst, &slot);
      const double sk = xb(Nr + worst);
      const double lim = sk < P.lb(Nr + worst) ? P.lb(Nr + worst) : P.ub(Nr + worst);
      const char* unit = slot < 0 ? "" : " rad";
      msg_b = format("%s would need %.4g%s, beyond its limit %.4g%s", who.c_str(),
                     trim_actuator_value(P, slot, sk), unit, trim_actuator_value(P, slot, lim),
                     unit);
    }
  }
  TrimOutcome<Nr> o;
  if (a_ok && allow_violation) {
    o = trim_outcome(P, xa, resa, ita);
    o.feasible = false;
  }
  if (!msg_a.empty() || !msg_b.empty()) {
    o.message = "no trim within the limits: " + msg_a;
    if (!msg_b.empty()) {
      o.message += (msg_a.empty() ? "" : "; with the thrusts in range, ") + msg_b;
    }
  } else {
    o.message = format("no trim found: the rotors cannot produce the required wrench (residual "
                       "%.3g N after %d iterations, even with the thrust or tilt limits dropped)",
                       res, it);
  }
  if (!o.feasible) {
    if (P.free_attitude) o.message += "; " + trim_outcome(P, xa, resa, ita).message;
    return o;
  }
  o.status = Status::Infeasible;
  return o;
}

}  // namespace tiltctl::detail
