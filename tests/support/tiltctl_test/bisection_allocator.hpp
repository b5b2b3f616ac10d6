#pragma once

/// \file
/// The allocator tiltctl had before include/tiltctl/allocation (kept for the tests only, as the
/// reference of what the prioritised allocator fixes): the virtual-force form, w = Σ [[d_i]× −
/// σ_i κ_i I ; I] u_i with d_i at zero tilt (pivot offsets ignored) and one-joint axes
/// perpendicular to the thrust; its pseudo-inverse; then, when a limit is hit, scale factors
/// on yaw, lateral force, roll/pitch and vertical force shrunk in turn by bisection, which
/// assumes that feasibility is monotone in each factor (it is not when omega_min > 0).

#include <algorithm>
#include <cmath>

#include <Eigen/QR>

#include "tiltctl/core/result.hpp"
#include "tiltctl/core/status.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/detail/rotation.hpp"
#include "tiltctl/dynamics/vehicle.hpp"
#include "tiltctl/dynamics/wrench.hpp"

namespace tiltctl {
namespace bisection_reference {

/// The design product of `make_allocator`.
/// Virtual inputs: rotor i owns rows 3 i .. 3 i + dim_i − 1 of u (dim_i = 1, 2 or 3 for 0, 1
/// or 2 joints); unused rows of the pseudo-inverse are zero.
template <class Scalar, int Nr>
struct Allocator {
  static constexpr int Nv = 3 * Nr;  ///< virtual-input slots
  Vehicle<Scalar, Nr> vehicle{};     ///< the vehicle allocated for
  std::array<Matrix<Scalar, 3, 3>, static_cast<std::size_t>(Nr)> basis{};  ///< columns: a0, ē×a0, ...
  std::array<int, static_cast<std::size_t>(Nr)> dim{};                   ///< 1, 2 or 3
  Matrix<Scalar, 6, Nv> A_v = Matrix<Scalar, 6, Nv>::Zero();      ///< (6×3Nr) virtual effectiveness
  Matrix<Scalar, Nv, 6> A_v_pinv = Matrix<Scalar, Nv, 6>::Zero();  ///< (3Nr×6) its pseudo-inverse
  Vector<Scalar, Nr> f_min = Vector<Scalar, Nr>::Zero();  ///< [N] from omega_min
  Vector<Scalar, Nr> f_max = Vector<Scalar, Nr>::Zero();  ///< [N] from omega_max
  int bisection_steps = 20;  ///< per priority level (bounded time)
};

/// Outcome of `allocate`.
template <class Scalar, int Nr>
struct Allocation {
  Vector<Scalar, Nr> f = Vector<Scalar, Nr>::Zero();        ///< [N] thrusts
  Vector<Scalar, Nr> Omega = Vector<Scalar, Nr>::Zero();    ///< [rad/s] speeds for f
  Matrix<Scalar, Nr, 2> q = Matrix<Scalar, Nr, 2>::Zero();  ///< [rad] tilt angles
  Vector<Scalar, 6> achieved = Vector<Scalar, 6>::Zero();     ///< B(q) f, [M; F]
  Vector<Scalar, 6> unallocated = Vector<Scalar, 6>::Zero();  ///< w_des − achieved
  Scalar yaw_scale = Scalar(1);            ///< fraction of the Mz demand kept
  Scalar lateral_force_scale = Scalar(1);  ///< fraction of the Fx, Fy demand kept
  Scalar roll_pitch_scale = Scalar(1);     ///< fraction of the Mx, My demand kept
  Scalar vertical_force_scale = Scalar(1);  ///< fraction of the Fz demand kept
};

namespace bisection_detail {

/// Joint angles for rotor i from its virtual input u (in B); returns f = |u| (or u for fixed
/// rotors). Two joints: Paden–Kahan subproblems 4 then 1 in the mount frame.
template <class Scalar>
Scalar allocation_recover(const RotorSpec<Scalar>& r, int dim, const Matrix<Scalar, 3, 3>& basis,
                          const Vector<Scalar, 3>& u, Scalar& q1, Scalar& q2) noexcept {
  using V3 = Vector<Scalar, 3>;
  q1 = q2 = Scalar(0);
  if (dim == 1) return u.dot(basis.col(0));
  const Scalar f = u.norm();
  if (!(f > Scalar(0))) return Scalar(0);
  if (dim == 2) {
    q1 = std::atan2(u.dot(basis.col(1)), u.dot(basis.col(0)));
    return f;
  }
  const V3 t = r.R_mount.transpose() * u / f;  // target thrust axis, mount frame
  const V3 e1 = r.joints[0].axis, e2 = r.joints[1].axis, e3 = V3::UnitZ();
  // e2 · Rot(e1, −q1) t = e2 · e3:  A cos q1 + B sin q1 = C.
  const V3 t_perp = t - e1 * e1.dot(t);
  const Scalar A = e2.dot(t_perp), B = -e2.dot(e1.cross(t));
  const Scalar C = e2.dot(e3) - e1.dot(t) * e1.dot(e2);
  const Scalar rho = std::sqrt(A * A + B * B);
  const Scalar c = rho > Scalar(0) ? std::min(Scalar(1), std::max(Scalar(-1), C / rho)) : Scalar(1);
  const Scalar base = std::atan2(B, A), delta = std::acos(c);
  const Scalar qa = base + delta, qb = base - delta;
  auto wrap = [](Scalar x) { return std::atan2(std::sin(x), std::cos(x)); };
  q1 = std::abs(wrap(qa)) <= std::abs(wrap(qb)) ? wrap(qa) : wrap(qb);
  const V3 w = detail::axis_rotation(e1, -q1) * t;
  // Rot(e2, q2) e3 = w.
  const V3 a_p = e3 - e2 * e2.dot(e3), w_p = w - e2 * e2.dot(w);
  q2 = std::atan2(e2.dot(a_p.cross(w_p)), a_p.dot(w_p));
  return f;
}

template <class Scalar, int Nr>
bool allocation_try(const Allocator<Scalar, Nr>& al, const Vector<Scalar, 6>& w,
                    Allocation<Scalar, Nr>& out) noexcept {
  const Vector<Scalar, Allocator<Scalar, Nr>::Nv> u = al.A_v_pinv * w;
  bool ok = true;
  for (int i = 0; i < Nr; ++i) {
    const std::size_t is = static_cast<std::size_t>(i);
    const RotorSpec<Scalar>& r = al.vehicle.rotors[is];
    Vector<Scalar, 3> ui = Vector<Scalar, 3>::Zero();
    for (int k = 0; k < al.dim[is]; ++k) ui += u(3 * i + k) * al.basis[is].col(k);
    Scalar q1, q2;
    Scalar f = allocation_recover(r, al.dim[is], al.basis[is], ui, q1, q2);
    const Scalar qs[2] = {q1, q2};
    for (int j = 0; j < r.num_joints; ++j) {
      const TiltJoint<Scalar>& jt = r.joints[static_cast<std::size_t>(j)];
      Scalar qc = qs[j];
      if (qc < jt.q_min || qc > jt.q_max) {
        ok = false;
        qc = std::min(std::max(qc, jt.q_min), jt.q_max);
      }
      out.q(i, j) = qc;
    }
    if (f < al.f_min(i) || f > al.f_max(i)) {
      ok = false;
      f = std::min(std::max(f, al.f_min(i)), al.f_max(i));
    }
    out.f(i) = f;
  }
  return ok;
}

}  // namespace bisection_detail

/// Builds the allocator: virtual-force basis per rotor (a0; a0 and ē×a0 for one joint, which
/// must be perpendicular to a0; R^3 for two joints), its 6×3Nr effectiveness and pseudo-inverse,
/// and the thrust limits k_f Ω_min², k_f Ω_max².
/// \note Design time. Pivot offsets are ignored (d_i at zero tilt); so are the gyroscopic terms.
template <class Scalar, int Nr>
Result<Allocator<Scalar, Nr>> make_allocator(const Vehicle<Scalar, Nr>& vehicle) {
  using Out = Allocator<Scalar, Nr>;
  using V3 = Vector<Scalar, 3>;
  Out al;
  al.vehicle = vehicle;
  for (int i = 0; i < Nr; ++i) {
    const std::size_t is = static_cast<std::size_t>(i);
    const RotorSpec<Scalar>& r = vehicle.rotors[is];
    const V3 a0 = r.axis0();
    al.basis[is].setZero();
    al.basis[is].col(0) = a0;
    al.dim[is] = 1 + r.num_joints;
    if (r.num_joints == 1) {
      const V3 e = r.R_mount * r.joints[0].axis;
      if (std::abs(static_cast<double>(e.dot(a0))) > 1e-9) {
        return Result<Out>::failure(
            Status::InvalidArgument,
            detail::format("make_allocator: rotor %d: its tilt axis is not perpendicular to its "
                           "thrust axis; the virtual-force allocation needs e perpendicular to a0",
                           i + 1));
      }
      al.basis[is].col(1) = e.cross(a0);
    } else if (r.num_joints == 2) {
      al.basis[is] = Matrix<Scalar, 3, 3>::Identity();
    }
    Matrix<Scalar, 6, 3> G;
    G.template topRows<3>() = detail::skew(V3(r.position)) -
                              static_cast<Scalar>(r.sigma) * r.kappa() * Matrix<Scalar, 3, 3>::Identity();
    G.template bottomRows<3>().setIdentity();
    for (int k = 0; k < al.dim[is]; ++k) al.A_v.col(3 * i + k) = G * al.basis[is].col(k);
    al.f_min(i) = r.coefficients.k_f * r.coefficients.omega_min * r.coefficients.omega_min;
    al.f_max(i) = r.coefficients.k_f * r.coefficients.omega_max * r.coefficients.omega_max;
  }
  const MatrixX<double> Ad = al.A_v.template cast<double>();
  al.A_v_pinv = Ad.completeOrthogonalDecomposition().pseudoInverse().template cast<Scalar>();
  return al;
}

/// Allocates a desired wrench w_des = [M; F] (6, body FLU, about the CG).
///
/// First the full demand; when a thrust or tilt limit is hit, the yaw moment is scaled down
/// (bisection), then the lateral force, then roll/pitch, then the vertical force, so vertical
/// thrust > roll/pitch > lateral force > yaw (PX4 #20395/#21994). The result is
/// within all limits; `achieved` is the static wrench of the returned f and q, `unallocated`
/// what is missing.
/// \return `Ok` when the whole demand is allocated, `Infeasible` when some was not (the
///         allocation is still valid), `InvalidArgument` (zero thrust) on non-finite input.
/// \note Run time: noexcept, no allocation, at most 6 + bisection_steps solves.
template <class Scalar, int Nr>
Status allocate(const Allocator<Scalar, Nr>& al, const detail::NonDeduced<Vector<Scalar, 6>>& w_des,
                Allocation<Scalar, Nr>& out) noexcept {
  out = Allocation<Scalar, Nr>{};
  if (!w_des.allFinite()) return Status::InvalidArgument;
  Status status = Status::Ok;
  if (!bisection_detail::allocation_try(al, w_des, out)) {
    status = Status::Infeasible;
    // Scale factors (yaw, lateral force, roll/pitch, vertical force); the lowest priority
    // is shrunk first.
    Scalar s[4] = {Scalar(1), Scalar(1), Scalar(1), Scalar(1)};
    auto demand = [&](const Scalar* k) {
      Vector<Scalar, 6> w = w_des;
      w(2) *= k[0];
      w(3) *= k[1];
      w(4) *= k[1];
      w(0) *= k[2];
      w(1) *= k[2];
      w(5) *= k[3];
      return w;
    };
    for (int level = 0; level < 4; ++level) {
      s[level] = Scalar(0);
      if (!bisection_detail::allocation_try(al, demand(s), out)) continue;  // still infeasible: next level
      Scalar lo = Scalar(0), hi = Scalar(1);
      for (int it = 0; it < al.bisection_steps; ++it) {
        s[level] = Scalar(0.5) * (lo + hi);
        if (bisection_detail::allocation_try(al, demand(s), out)) {
          lo = s[level];
        } else {
          hi = s[level];
        }
      }
      s[level] = lo;
      break;
    }
    bisection_detail::allocation_try(al, demand(s), out);  // the feasible (or clamped) final allocation
    out.yaw_scale = s[0];
    out.lateral_force_scale = s[1];
    out.roll_pitch_scale = s[2];
    out.vertical_force_scale = s[3];
  }
  for (int i = 0; i < Nr; ++i) {
    out.Omega(i) = rotor_speed_for_thrust(al.vehicle.rotors[static_cast<std::size_t>(i)], out.f(i));
  }
  Matrix<Scalar, 6, Nr> B;
  effectiveness(al.vehicle, out.q, B);
  out.achieved.noalias() = B * out.f;
  out.unallocated = w_des - out.achieved;
  return status;
}

}  // namespace bisection_reference
}  // namespace tiltctl
