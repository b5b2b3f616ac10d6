#pragma once

/// \file
/// The steps of sequential desaturation (docs/allocation.md, "Fixed-rotor fast path"): the gain
/// that moves a set-point along one direction of the mix until the violated outputs are back
/// inside their bounds, the two-pass move along that direction, the three airmode orders and
/// the yaw step. All on normalised outputs u (one per rotor) and PX4's normalised FRD axes.
/// Run time: noexcept, fixed size, no allocation, a fixed number of passes over Nr outputs.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "tiltctl/core/types.hpp"

namespace tiltctl {

/// PX4's `MC_AIRMODE`: what the sequential desaturation may change to keep the outputs inside
/// their bounds (docs/allocation.md has the steps of each mode).
enum class Airmode : std::uint8_t {
  /// 0 (PX4's default): the collective may only drop; roll, then pitch shrink when the spread
  /// of the outputs is larger than their range; yaw is added last and gives way first.
  Disabled = 0,
  /// 1: as Disabled, but the collective may rise as well as drop (no roll/pitch reduction).
  RollPitch = 1,
  /// 2: yaw is mixed with roll and pitch; the collective moves both ways, then yaw shrinks.
  RollPitchYaw = 2,
};

namespace detail {

/// Axis indices of the mix (the wrench order [Mx My Mz Fx Fy Fz], here in PX4's FRD axes).
enum : int { kDesatRoll = 0, kDesatPitch = 1, kDesatYaw = 2, kDesatThrustZ = 5 };

/// The step k along d that removes the bound violations of u: over the violated outputs whose
/// direction entry is not weak (|d_i| >= weak; a weak entry would ask for a huge k), each
/// wants k_i = (bound − u_i) / d_i; the gain is min(0, min k_i) + max(0, max k_i). A one-sided
/// violation is removed fully; violations on both sides partly cancel (the second pass of
/// `desaturate_along` then splits what is left).
template <class Scalar, int Nr>
Scalar desaturation_gain(const Vector<Scalar, Nr>& d, const Vector<Scalar, Nr>& u,
                         const Vector<Scalar, Nr>& lo, const Vector<Scalar, Nr>& hi,
                         Scalar weak) noexcept {
  Scalar k_min = Scalar(0), k_max = Scalar(0);
  for (int i = 0; i < Nr; ++i) {
    if (std::abs(d(i)) < weak) continue;
    // Both tests, not else-if: PX4 checks them independently (they cannot both hold when
    // lo <= hi, and lo <= hi always holds here).
    if (u(i) < lo(i)) {
      const Scalar k = (lo(i) - u(i)) / d(i);
      k_min = std::min(k_min, k);
      k_max = std::max(k_max, k);
    }
    if (u(i) > hi(i)) {
      const Scalar k = (hi(i) - u(i)) / d(i);
      k_min = std::min(k_min, k);
      k_max = std::max(k_max, k);
    }
  }
  return k_min + k_max;
}

/// u ← u + g d with the gain above, then u ← u + ½ g' d with the gain recomputed at the new u
/// (the half step splits a violation left on the other side between the two bounds).
/// `positive_only`: skip the first move when its gain is negative. With the thrust direction
/// of PX4's FRD mix (entries negative for upward rotors) a positive gain lowers the outputs,
/// so this is "the collective may only drop". As in PX4, the half step is not guarded.
template <class Scalar, int Nr>
void desaturate_along(Vector<Scalar, Nr>& u, const Vector<Scalar, Nr>& d,
                      const Vector<Scalar, Nr>& lo, const Vector<Scalar, Nr>& hi, Scalar weak,
                      bool positive_only = false) noexcept {
  Scalar g = desaturation_gain(d, u, lo, hi, weak);
  if (positive_only && g < Scalar(0)) return;
  u.noalias() += g * d;
  g = Scalar(0.5) * desaturation_gain(d, u, lo, hi, weak);
  u.noalias() += g * d;
}

/// The yaw step shared by airmodes 0 and 1: add the yaw demand; let yaw give way to clear the
/// bounds, with the upper bound raised by `yaw_margin` of the range so that some yaw remains at
/// full collective; then the collective may only drop, against the true bounds.
template <class Scalar, int Nr>
void desaturation_mix_yaw(Vector<Scalar, Nr>& u, const Matrix<Scalar, Nr, 6>& mix,
                          const Vector<Scalar, 6>& c, const Vector<Scalar, Nr>& lo,
                          const Vector<Scalar, Nr>& hi, Scalar weak, Scalar yaw_margin) noexcept {
  u.noalias() += c(kDesatYaw) * mix.col(kDesatYaw);
  const Vector<Scalar, Nr> hi_yaw = hi + yaw_margin * (hi - lo);
  const Vector<Scalar, Nr> yaw = mix.col(kDesatYaw);
  const Vector<Scalar, Nr> thrust = mix.col(kDesatThrustZ);
  desaturate_along(u, yaw, lo, hi_yaw, weak);
  desaturate_along(u, thrust, lo, hi, weak, true);
}

/// One sequential-desaturation pass: u = mix c (c the normalised FRD demand), desaturated in
/// the order of `mode`. The result may still violate a bound (a roll demand larger than the
/// range in airmode 1, say); the caller clips.
template <class Scalar, int Nr>
void sequential_desaturation(const Matrix<Scalar, Nr, 6>& mix, const Vector<Scalar, 6>& c,
                             const Vector<Scalar, Nr>& lo, const Vector<Scalar, Nr>& hi,
                             Airmode mode, Scalar weak, Scalar yaw_margin,
                             Vector<Scalar, Nr>& u) noexcept {
  // Everything but yaw first (airmode 2 adds yaw here too).
  u.noalias() = c(kDesatRoll) * mix.col(kDesatRoll);
  u.noalias() += c(kDesatPitch) * mix.col(kDesatPitch);
  if (mode == Airmode::RollPitchYaw) u.noalias() += c(kDesatYaw) * mix.col(kDesatYaw);
  for (int a = 3; a < 6; ++a) u.noalias() += c(a) * mix.col(a);
  const Vector<Scalar, Nr> thrust = mix.col(kDesatThrustZ);
  switch (mode) {
    case Airmode::RollPitchYaw: {
      desaturate_along(u, thrust, lo, hi, weak);
      const Vector<Scalar, Nr> yaw = mix.col(kDesatYaw);
      desaturate_along(u, yaw, lo, hi, weak);  // yaw gives way before roll and pitch
      return;
    }
    case Airmode::RollPitch:
      desaturate_along(u, thrust, lo, hi, weak);
      break;
    case Airmode::Disabled:
    default: {
      desaturate_along(u, thrust, lo, hi, weak, true);  // the collective may only drop
      const Vector<Scalar, Nr> roll = mix.col(kDesatRoll);
      const Vector<Scalar, Nr> pitch = mix.col(kDesatPitch);
      desaturate_along(u, roll, lo, hi, weak);
      desaturate_along(u, pitch, lo, hi, weak);
      break;
    }
  }
  desaturation_mix_yaw(u, mix, c, lo, hi, weak, yaw_margin);
}

}  // namespace detail
}  // namespace tiltctl
