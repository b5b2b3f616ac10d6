#pragma once

/// \file
/// The closed loop of a sampled controller and a continuous plant: at each sample k
/// (t = k Ts) a callback measures the plant, runs the controller and records what it wants, and
/// returns the command; the plant then integrates over [t, t + Ts] with that command held
/// (zero-order hold, `substeps` RK4 steps). Couples any plant, sensor, actuator and controller
/// models the callbacks hold. Allocates nothing itself; it is as real-time as its callbacks
/// (and, like them, noexcept when they are).
///
/// A run can declare a `StateEnvelope`, the box its state must stay in (a test bench's joint
/// ranges, a mechanism's stops): the runner checks the state before the first sample and after
/// each sample's integration and ends the run as diverged when it has left the box, so that a
/// blow-up is reported as soon as it is physically meaningless, not only once it overflows.

#include <cmath>
#include <limits>

#include "tiltctl/sim/rk4.hpp"

namespace tiltctl::sim {

/// The box lower ≤ x ≤ upper, per state, in the state's units; ±inf leaves a state unbounded.
/// \tparam N the state dimension (the defaults need a fixed size).
template <class Scalar, int N>
struct StateEnvelope {
  Vector<Scalar, N> lower = Vector<Scalar, N>::Constant(-std::numeric_limits<Scalar>::infinity());
  Vector<Scalar, N> upper = Vector<Scalar, N>::Constant(std::numeric_limits<Scalar>::infinity());
};

/// \realtime The first state of `x` outside `e` (a NaN is outside every box), or −1 when x is
/// inside. noexcept, no allocation.
template <class Scalar, int N>
int first_outside(const StateEnvelope<Scalar, N>& e, const Vector<Scalar, N>& x) noexcept {
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    if (!(x(i) >= e.lower(i) && x(i) <= e.upper(i))) return static_cast<int>(i);
  }
  return -1;
}

/// How a closed-loop run ended.
struct ClosedLoopRun {
  int samples = 0;        ///< samples whose command was applied and integrated
  bool stopped = false;   ///< the sample callback asked to stop
  bool diverged = false;  ///< the state stopped being finite or left the envelope
  bool left_envelope = false;  ///< diverged by leaving the envelope (x holds that state)
  int envelope_state = -1;     ///< the first state found outside the envelope (−1: none)
};

// The runner behind both overloads (a sim::detail namespace would hide tiltctl::detail from the
// sim headers).
template <class U, class Scalar, int N, class Plant, class Sample>
ClosedLoopRun run_closed_loop_in(Plant&& plant, Sample&& sample, Vector<Scalar, N>& x, Scalar Ts,
                                 int substeps, int samples,
                                 const StateEnvelope<Scalar, N>* envelope) {
  ClosedLoopRun run;
  auto outside = [&]() noexcept {
    if (envelope == nullptr) return false;
    run.envelope_state = first_outside(*envelope, static_cast<const Vector<Scalar, N>&>(x));
    run.left_envelope = run.diverged = run.envelope_state >= 0;
    return run.left_envelope;
  };
  if (outside()) return run;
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
    if (outside()) return run;
  }
  return run;
}

/// Runs `samples` samples of the loop.
/// \param plant  `void(const Vector<Scalar, N>& x, const U& u, Vector<Scalar, N>& x_dot)`
/// \param sample `bool(int k, Scalar t, const Vector<Scalar, N>& x, U& u)`: sets the command
///               to hold over the sample; returns false to stop before applying it
/// \param x      plant state, advanced in place
/// \tparam U     the command type (e.g. an Eigen vector), default-constructed once
/// \return how it ended; a non-finite state ends it as `diverged` with x the last good state.
template <class U, class Scalar, int N, class Plant, class Sample>
ClosedLoopRun run_closed_loop(Plant&& plant, Sample&& sample, Vector<Scalar, N>& x, Scalar Ts,
                              int substeps, int samples) {
  return run_closed_loop_in<U>(plant, sample, x, Ts, substeps, samples,
                                       static_cast<const StateEnvelope<Scalar, N>*>(nullptr));
}

/// As above, and the state must stay in `envelope`: checked on the initial state and after each
/// sample's integration. A state outside ends the run as `diverged` and `left_envelope`, with
/// `envelope_state` the first state outside and x the state found outside (an initial state
/// outside: no sample runs). The callback has seen only states inside.
template <class U, class Scalar, int N, class Plant, class Sample>
ClosedLoopRun run_closed_loop(Plant&& plant, Sample&& sample, Vector<Scalar, N>& x, Scalar Ts,
                              int substeps, int samples, const StateEnvelope<Scalar, N>& envelope) {
  return run_closed_loop_in<U>(plant, sample, x, Ts, substeps, samples, &envelope);
}

}  // namespace tiltctl::sim
