#pragma once

/// \file
/// Classic fourth-order Runge–Kutta with a fixed step, and sub-stepping over one control
/// sample (the input held, as a zero-order hold does). Run time: noexcept, fixed size, no
/// allocation; the right-hand side is any callable `void f(Scalar t, const State& x,
/// State& x_dot) noexcept`.

#include <cmath>

#include "tiltctl/core/types.hpp"

namespace tiltctl::sim {

/// One RK4 step of ẋ = f(t, x) from t to t + h: x ← x + h/6 (k1 + 2 k2 + 2 k3 + k4).
/// \tparam N state dimension (fixed, or Eigen::Dynamic: then the four stage vectors are
/// allocated per call; prefer fixed sizes at run time).
/// \return false (x unchanged) when h or the new state is not finite.
template <class Scalar, int N, class Rhs>
bool rk4_step(Rhs&& f, Scalar t, Scalar h, Vector<Scalar, N>& x) noexcept {
  using V = Vector<Scalar, N>;
  if (!std::isfinite(static_cast<double>(h))) return false;
  V k1(x.size()), k2(x.size()), k3(x.size()), k4(x.size());
  const Scalar half = h / Scalar(2);
  f(t, x, k1);
  f(t + half, (x + half * k1).eval(), k2);
  f(t + half, (x + half * k2).eval(), k3);
  f(t + h, (x + h * k3).eval(), k4);
  const V next = x + (h / Scalar(6)) * (k1 + Scalar(2) * (k2 + k3) + k4);
  if (!next.allFinite()) return false;
  x = next;
  return true;
}

/// Integrates ẋ = f(t, x) over one sample [t, t + Ts] with `substeps` equal RK4 steps (the
/// inputs the callable reads are held over the sample). \return the number of steps taken;
/// fewer than `substeps` means a step failed (non-finite state) and x holds the last good state.
template <class Scalar, int N, class Rhs>
int rk4_sample(Rhs&& f, Scalar t, Scalar Ts, int substeps, Vector<Scalar, N>& x) noexcept {
  if (substeps < 1) return 0;
  const Scalar h = Ts / static_cast<Scalar>(substeps);
  for (int k = 0; k < substeps; ++k) {
    if (!rk4_step(f, t + static_cast<Scalar>(k) * h, h, x)) return k;
  }
  return substeps;
}

}  // namespace tiltctl::sim
