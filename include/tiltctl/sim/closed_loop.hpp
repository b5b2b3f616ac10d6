#pragma once

/// \file
/// The closed loop of a sampled controller and a continuous plant: at each sample k
/// (t = k Ts) a callback measures the plant, runs the controller and records what it wants, and
/// returns the command; the plant then integrates over [t, t + Ts] with that command held
/// (zero-order hold, `substeps` RK4 steps). Couples any plant, sensor, actuator and controller
/// models the callbacks hold. Allocates nothing itself; it is as real-time as its callbacks
/// (and, like them, noexcept when they are).

#include "tiltctl/sim/rk4.hpp"

namespace tiltctl::sim {

/// How a closed-loop run ended.
struct ClosedLoopRun {
  int samples = 0;        ///< samples whose command was applied and integrated
  bool stopped = false;   ///< the sample callback asked to stop
  bool diverged = false;  ///< the plant's state stopped being finite (x holds the last good)
};

/// Runs `samples` samples of the loop.
/// \param plant  `void(const Vector<Scalar, N>& x, const U& u, Vector<Scalar, N>& x_dot)`
/// \param sample `bool(int k, Scalar t, const Vector<Scalar, N>& x, U& u)`: sets the command
///               to hold over the sample; returns false to stop before applying it
/// \param x      plant state, advanced in place
/// \tparam U     the command type (e.g. an Eigen vector), default-constructed once
template <class U, class Scalar, int N, class Plant, class Sample>
ClosedLoopRun run_closed_loop(Plant&& plant, Sample&& sample, Vector<Scalar, N>& x, Scalar Ts,
                              int substeps, int samples) {
  ClosedLoopRun run;
  U u{};
  for (int k = 0; k < samples; ++k) {
    const Scalar t = static_cast<Scalar>(k) * Ts;
    if (!sample(k, t, static_cast<const Vector<Scalar, N>&>(x), u)) {
      run.stopped = true;
      return run;
    }
    auto rhs = [&](Scalar, const Vector<Scalar, N>& s, Vector<Scalar, N>& ds) noexcept {
      plant(s, static_cast<const U&>(u), ds);
    };
    if (rk4_sample(rhs, t, Ts, substeps, x) != substeps) {
      run.diverged = true;
      return run;
    }
    run.samples = k + 1;
  }
  return run;
}

}  // namespace tiltctl::sim
