#pragma once

/// \file
/// The fixed-rotor fast path of control allocation: the closed-form pseudo-inverse of the
/// effectiveness plus PX4's sequential desaturation (`MC_AIRMODE` 0, 1, 2), for vehicles
/// without tilt joints (docs/allocation.md, "Fixed-rotor fast path").
///
/// Outputs are PX4's normalised motor outputs u_i = f_i / f_max,i (a linear thrust model whose
/// thrust coefficient is the full-output thrust f_max,i = k_f Ω_max²), bounded by
/// [f_min,i / f_max,i, 1] (f_min,i = k_f Ω_min², 0 by default, PX4's motor minimum).
/// `make_fixed_rotor_mixer` is design time; `desaturate` and `pinv_feasible` are run time
/// (noexcept, fixed size, no allocation, a fixed number of passes over the rotors).

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/QR>

#include "tiltctl/allocation/detail/desaturation_steps.hpp"
#include "tiltctl/core/result.hpp"
#include "tiltctl/core/status.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/vehicle.hpp"
#include "tiltctl/dynamics/wrench.hpp"

namespace tiltctl {

/// Design choices of `make_fixed_rotor_mixer`; the defaults are PX4's for a multicopter.
template <class Scalar, int Nr>
struct FixedRotorMixerSettings {
  Airmode airmode = Airmode::Disabled;  ///< PX4 `MC_AIRMODE` (default 0)
  /// Normalise the mix columns as PX4 does for multicopters (roll and pitch by a common RMS
  /// scale, yaw by its largest entry, each force axis by its mean |entry|). This only decides
  /// which entries count as weak (below); the allocation is unchanged by any column scaling.
  /// PX4's unit tests run without it (their mix is the plain pseudo-inverse).
  bool normalize = true;
  Scalar yaw_margin = Scalar(0.15);     ///< PX4 MINIMUM_YAW_MARGIN: fraction of the range
  Scalar weak_threshold = Scalar(0.2);  ///< direction entries below this never set a gain
  /// [s] PX4 `CA_R<i>_SLEW`: time for a full min → max sweep of output i; 0: no slew limit.
  Vector<Scalar, Nr> slew_time = Vector<Scalar, Nr>::Zero();
};

/// The design product of `make_fixed_rotor_mixer` (read by `desaturate` and `pinv_feasible`).
template <class Scalar, int Nr>
struct FixedRotorMixer {
  Matrix<Scalar, 6, Nr> B = Matrix<Scalar, 6, Nr>::Zero();       ///< (6×Nr) [m; -] w = B f, FLU
  Matrix<Scalar, Nr, 6> B_pinv = Matrix<Scalar, Nr, 6>::Zero();  ///< (Nr×6) f = B⁺ w
  Matrix<Scalar, 6, Nr> B_u = Matrix<Scalar, 6, Nr>::Zero();  ///< (6×Nr) B diag(f_max): w = B_u u
  /// (Nr×6) PX4's mix: columns of B_u⁺ in FRD axes, normalised; u = mix c with c = c_scale ⊙ w.
  Matrix<Scalar, Nr, 6> mix = Matrix<Scalar, Nr, 6>::Zero();
  Vector<Scalar, 6> c_scale = Vector<Scalar, 6>::Ones();  ///< FLU wrench → normalised FRD demand
  Vector<Scalar, Nr> f_min = Vector<Scalar, Nr>::Zero();  ///< [N] k_f Ω_min²
  Vector<Scalar, Nr> f_max = Vector<Scalar, Nr>::Ones();  ///< [N] k_f Ω_max²
  Vector<Scalar, Nr> u_min = Vector<Scalar, Nr>::Zero();  ///< f_min / f_max
  Vector<Scalar, Nr> u_max = Vector<Scalar, Nr>::Ones();  ///< 1
  Vector<Scalar, Nr> slew_time = Vector<Scalar, Nr>::Zero();  ///< [s] 0: none
  Airmode airmode = Airmode::Disabled;                        ///< as in the settings
  Scalar yaw_margin = Scalar(0.15);                           ///< as in the settings
  Scalar weak_threshold = Scalar(0.2);                        ///< as in the settings
  int rank = 0;  ///< rank of B (4 for a flat frame: roll, pitch, yaw, collective)
};

/// Outcome of `desaturate`.
template <class Scalar, int Nr>
struct MixerOutput {
  Vector<Scalar, Nr> u = Vector<Scalar, Nr>::Zero();  ///< normalised outputs, in [u_min, u_max]
  Vector<Scalar, Nr> f = Vector<Scalar, Nr>::Zero();  ///< [N] thrusts f_max ⊙ u
  Vector<Scalar, 6> achieved = Vector<Scalar, 6>::Zero();     ///< B f, [M; F] FLU, about the CG
  Vector<Scalar, 6> unallocated = Vector<Scalar, 6>::Zero();  ///< w_des − achieved
  bool slew_limited = false;                                  ///< the slew limit moved an output
  bool clipped = false;  ///< the final clip moved an output (desaturation alone fell short)
};

namespace detail {

/// PX4's column scales of a (FRD, per-unit-output) pseudo-inverse M: roll and pitch share
/// max(RMS-like scale of each), yaw takes its largest entry, each force axis the mean |entry|
/// over its non-zero entries (falling back to the z scale, then 1). Scales too small to divide
/// by are returned as 1, so that `mix / s` and `s ⊙ w` stay inverse.
template <int Nr>
Vector<double, 6> px4_mix_scales(const Matrix<double, Nr, 6>& M) {
  const double flt_eps = static_cast<double>(std::numeric_limits<float>::epsilon());
  Vector<double, 6> s = Vector<double, 6>::Ones();
  auto rp_scale = [&](int col) {
    int n = 0;
    for (int i = 0; i < Nr; ++i) n += std::abs(M(i, col)) > 1e-3 ? 1 : 0;
    return n > 0 ? std::sqrt(M.col(col).squaredNorm() / (0.5 * n)) : 1.0;
  };
  s(0) = s(1) = std::max(rp_scale(0), rp_scale(1));
  s(2) = M.col(2).maxCoeff();
  for (int a = 5; a >= 3; --a) {  // z first: it is the fallback of x and y
    int n = 0;
    double sum = 0.0;
    for (int i = 0; i < Nr; ++i) {
      sum += std::abs(M(i, a));
      n += std::abs(M(i, a)) > flt_eps ? 1 : 0;
    }
    s(a) = n > 0 ? sum / n : s(5);
  }
  if (!(s(0) > flt_eps)) s(0) = s(1) = 1.0;
  if (!(s(2) > flt_eps)) s(2) = 1.0;
  if (!(s(3) > flt_eps)) s(3) = s(4) = s(5) = 1.0;
  return s;
}

}  // namespace detail

/// Builds the fixed-rotor mixer of a vehicle without tilt joints: effectiveness B (6×Nr) at
/// zero tilt (thrust, thrust moment and drag torque, docs/model.md §2.8), its pseudo-inverse,
/// PX4's normalised FRD mix of the per-unit-output effectiveness B diag(f_max), and the bounds.
///
/// \return the mixer, or `InvalidArgument` naming what to fix: a vehicle with tilt joints
///         (allocate it with `make_priority_allocator`), settings out of range.
/// \note Design time. The pseudo-inverse is computed in double (complete orthogonal
///       decomposition), then cast. PX4 also zeroes normalised mix entries below 1e-3; here
///       the exact pseudo-inverse is kept, so that a demand inside the limits is allocated
///       exactly (on symmetric frames those entries are round-off).
template <class Scalar, int Nr>
Result<FixedRotorMixer<Scalar, Nr>> make_fixed_rotor_mixer(
    const Vehicle<Scalar, Nr>& vehicle, const FixedRotorMixerSettings<Scalar, Nr>& settings = {}) {
  using Out = FixedRotorMixer<Scalar, Nr>;
  auto fail = [](const std::string& e) {
    return Result<Out>::failure(Status::InvalidArgument, "make_fixed_rotor_mixer: " + e);
  };
  for (int i = 0; i < Nr; ++i) {
    const int nj = vehicle.rotors[static_cast<std::size_t>(i)].num_joints;
    if (nj != 0) {
      return fail(detail::format(
          "rotor %d has %d tilt joint(s); the fixed-rotor mixer (pseudo-inverse and PX4 "
          "desaturation) needs fixed rotors: allocate a tilting vehicle with "
          "make_priority_allocator (tiltctl/allocation)",
          i + 1, nj));
    }
  }
  const double ym = static_cast<double>(settings.yaw_margin);
  const double wt = static_cast<double>(settings.weak_threshold);
  if (!std::isfinite(ym) || ym < 0.0) {
    return fail(detail::format("yaw_margin = %g must be finite and >= 0 (PX4: 0.15)", ym));
  }
  if (!std::isfinite(wt) || wt < 0.0 || wt >= 1.0) {
    return fail(detail::format("weak_threshold = %g must be in [0, 1) (PX4: 0.2)", wt));
  }
  for (int i = 0; i < Nr; ++i) {
    const double st = static_cast<double>(settings.slew_time(i));
    if (!std::isfinite(st) || st < 0.0) {
      return fail(
          detail::format("slew_time(%d) = %g s must be finite and >= 0 (0: no limit)", i + 1, st));
    }
  }
  const auto mode = static_cast<int>(settings.airmode);
  if (mode < 0 || mode > 2) {
    return fail(
        detail::format("airmode = %d; use Disabled (0), RollPitch (1) or RollPitchYaw (2)", mode));
  }
  Out m;
  effectiveness(vehicle, Matrix<Scalar, Nr, 2>::Zero().eval(), m.B);
  for (int i = 0; i < Nr; ++i) {
    const auto& c = vehicle.rotors[static_cast<std::size_t>(i)].coefficients;
    m.f_min(i) = c.k_f * c.omega_min * c.omega_min;
    m.f_max(i) = c.k_f * c.omega_max * c.omega_max;
  }
  m.u_min = m.f_min.cwiseQuotient(m.f_max);
  m.u_max.setOnes();
  m.B_u = m.B * m.f_max.asDiagonal();
  const Matrix<double, 6, Nr> Bd = m.B.template cast<double>();
  const Matrix<double, 6, Nr> Bud = m.B_u.template cast<double>();
  const Eigen::CompleteOrthogonalDecomposition<MatrixX<double>> cod(Bd);
  m.rank = static_cast<int>(cod.rank());
  m.B_pinv = cod.pseudoInverse().template cast<Scalar>();
  // FRD is FLU with y and z negated, for moments and forces alike.
  Vector<double, 6> frd;
  frd << 1.0, -1.0, -1.0, 1.0, -1.0, -1.0;
  const Matrix<double, Nr, 6> M_frd =
      MatrixX<double>(Bud.completeOrthogonalDecomposition().pseudoInverse()) * frd.asDiagonal();
  const Vector<double, 6> s =
      settings.normalize ? detail::px4_mix_scales<Nr>(M_frd) : Vector<double, 6>::Ones();
  m.mix = (M_frd * s.cwiseInverse().asDiagonal()).template cast<Scalar>();
  m.c_scale = s.cwiseProduct(frd).template cast<Scalar>();
  if (!m.mix.allFinite() || !m.B_pinv.allFinite()) {
    return fail("the effectiveness has a non-finite pseudo-inverse; check the rotor constants");
  }
  m.slew_time = settings.slew_time;
  m.airmode = settings.airmode;
  m.yaw_margin = settings.yaw_margin;
  m.weak_threshold = settings.weak_threshold;
  return m;
}

namespace detail {

template <class Scalar, int Nr>
Status desaturate_impl(const FixedRotorMixer<Scalar, Nr>& m, const Vector<Scalar, 6>& w_des,
                       const Vector<Scalar, Nr>* u_prev, Scalar dt,
                       MixerOutput<Scalar, Nr>& out) noexcept {
  out.slew_limited = out.clipped = false;
  const bool bad_prev =
      u_prev != nullptr && (!u_prev->allFinite() || !std::isfinite(dt) || dt < Scalar(0));
  if (!w_des.allFinite() || bad_prev) {  // idle outputs, nothing claimed as achieved
    out.u = m.u_min;
    out.f = m.f_min;
    out.achieved.noalias() = m.B * out.f;
    out.unallocated.setZero();
    return Status::InvalidArgument;
  }
  const Vector<Scalar, 6> c = m.c_scale.cwiseProduct(w_des);
  sequential_desaturation(m.mix, c, m.u_min, m.u_max, m.airmode, m.weak_threshold, m.yaw_margin,
                          out.u);
  if (u_prev != nullptr) {  // PX4 applySlewRateLimit: a step of dt (max − min) / slew_time
    for (int i = 0; i < Nr; ++i) {
      if (!(m.slew_time(i) > Scalar(0))) continue;
      const Scalar step = dt * (m.u_max(i) - m.u_min(i)) / m.slew_time(i);
      const Scalar prev = (*u_prev)(i);
      const Scalar lo = prev - step, hi = prev + step;
      if (out.u(i) > hi || out.u(i) < lo) {
        out.u(i) = std::min(std::max(out.u(i), lo), hi);
        out.slew_limited = true;
      }
    }
  }
  for (int i = 0; i < Nr; ++i) {
    if (out.u(i) > m.u_max(i) || out.u(i) < m.u_min(i)) {
      out.u(i) = std::min(std::max(out.u(i), m.u_min(i)), m.u_max(i));
      out.clipped = true;
    }
  }
  out.f = m.f_max.cwiseProduct(out.u);
  out.achieved.noalias() = m.B * out.f;
  out.unallocated = w_des - out.achieved;
  // "Allocated" up to the round-off of one mix and one effectiveness product.
  const Scalar tol = Scalar(1000) * std::numeric_limits<Scalar>::epsilon() *
                     std::max(Scalar(1), w_des.cwiseAbs().maxCoeff());
  return out.unallocated.cwiseAbs().maxCoeff() <= tol ? Status::Ok : Status::Infeasible;
}

}  // namespace detail

/// PX4's sequential desaturation of a desired wrench w_des = [M; F] (6, body FLU, about the
/// CG, N m and N): mix (u = mix c), desaturate in the order of the airmode, clip to
/// [u_min, u_max]; `out` holds u, the thrusts f = f_max ⊙ u, achieved = B f and
/// unallocated = w_des − achieved (what the rate controller's anti-windup reads).
/// \return `Ok` when the whole demand is allocated, `Infeasible` when some of it is not
///         (including Fx, Fy on a flat frame; the outputs are still valid), `InvalidArgument`
///         on non-finite input (outputs at u_min, unallocated zero).
/// \note Run time: noexcept, no allocation, a fixed sequence of O(Nr) passes (no iteration).
template <class Scalar, int Nr>
Status desaturate(const FixedRotorMixer<Scalar, Nr>& mixer,
                  const detail::NonDeduced<Vector<Scalar, 6>>& w_des,
                  MixerOutput<Scalar, Nr>& out) noexcept {
  return detail::desaturate_impl<Scalar, Nr>(mixer, w_des, nullptr, Scalar(0), out);
}

/// The same with PX4's slew limit after the desaturation (before the clip): output i moves at
/// most dt (u_max − u_min) / slew_time(i) from `u_prev` (the previous sample's `out.u`), for
/// each output with slew_time(i) > 0. \param dt [s] >= 0, the time since u_prev.
template <class Scalar, int Nr>
Status desaturate(const FixedRotorMixer<Scalar, Nr>& mixer,
                  const detail::NonDeduced<Vector<Scalar, 6>>& w_des,
                  const detail::NonDeduced<Vector<Scalar, Nr>>& u_prev,
                  detail::NonDeduced<Scalar> dt, MixerOutput<Scalar, Nr>& out) noexcept {
  return detail::desaturate_impl<Scalar, Nr>(mixer, w_des, &u_prev, dt, out);
}

/// The fast-path test: f = B⁺ w_des (the minimum-norm least-squares thrusts, N) and whether it
/// lies inside [f_min, f_max]. When it does, no limit binds: f is the answer of an allocator
/// that meets the demand exactly where it can (`desaturate` in airmode 2 returns u = f / f_max;
/// in airmodes 0 and 1 only when the outputs before yaw is added are inside the limits too,
/// since PX4 desaturates those first). B f is the projection of w_des onto what the rotors can
/// produce: w_des itself unless it asks for what B cannot make (Fx, Fy on a flat frame).
/// \return false also when w_des is not finite (f is then the non-finite product).
/// \note Run time: noexcept, no allocation, one Nr×6 product and 2 Nr comparisons.
template <class Scalar, int Nr>
bool pinv_feasible(const FixedRotorMixer<Scalar, Nr>& mixer,
                   const detail::NonDeduced<Vector<Scalar, 6>>& w_des,
                   Vector<Scalar, Nr>& f) noexcept {
  f.noalias() = mixer.B_pinv * w_des;
  for (int i = 0; i < Nr; ++i) {
    if (!(f(i) >= mixer.f_min(i) && f(i) <= mixer.f_max(i))) return false;  // NaN fails too
  }
  return true;
}

/// The same, with the slew limit too: also |f_i − f_prev,i| <= dt (f_max,i − f_min,i) /
/// slew_time(i) for each output with slew_time(i) > 0. \param f_prev [N] the previous thrusts.
template <class Scalar, int Nr>
bool pinv_feasible(const FixedRotorMixer<Scalar, Nr>& mixer,
                   const detail::NonDeduced<Vector<Scalar, 6>>& w_des,
                   const detail::NonDeduced<Vector<Scalar, Nr>>& f_prev,
                   detail::NonDeduced<Scalar> dt, Vector<Scalar, Nr>& f) noexcept {
  if (!pinv_feasible(mixer, w_des, f)) return false;
  for (int i = 0; i < Nr; ++i) {
    if (!(mixer.slew_time(i) > Scalar(0))) continue;
    const Scalar step = dt * (mixer.f_max(i) - mixer.f_min(i)) / mixer.slew_time(i);
    if (!(std::abs(f(i) - f_prev(i)) <= step)) return false;
  }
  return true;
}

}  // namespace tiltctl
