#pragma once
/// \file
/// A virtual monotonic clock for the simulated bench and for tests: sleep_until() jumps to the
/// deadline at once and first lets an advance hook run over the slept interval (the simulated
/// bench integrates its plant up to the deadline there), so whole experiments run faster than
/// real time and are deterministic. Compute time and overruns are injected explicitly
/// (inject_delay), so deadline accounting can be tested to the nanosecond.
#include <csignal>
#include <cstdint>
#include <functional>
#include <utility>

#include "trbc/hal/clock.hpp"

namespace trbc::sim {

class VirtualClock : public hal::Clock {
 public:
  /// Called by sleep_until() with the interval slept, [from_ns, to_ns), before the time
  /// becomes to_ns. Must be noexcept in practice (run time) and must not call sleep_until.
  using AdvanceHook = std::function<void(std::int64_t from_ns, std::int64_t to_ns)>;

  /// Time starts at `start_ns`. `stop` (optional) is the flag a signal handler raises
  /// (app/signals.hpp): sleep_until() returns false at once while it is set, and returns false
  /// when the advance hook raised it during the sleep (as a signal arriving mid-sleep wakes
  /// clock_nanosleep with EINTR).
  explicit VirtualClock(std::int64_t start_ns = 0,
                        const volatile std::sig_atomic_t* stop = nullptr) noexcept
      : now_(start_ns), stop_(stop) {}

  /// The hook run over every slept interval (design time: set it before the run).
  void set_advance_hook(AdvanceHook hook) { hook_ = std::move(hook); }
  /// The stop flag sleep_until() checks (nullptr: none).
  void set_stop_flag(const volatile std::sig_atomic_t* stop) noexcept { stop_ = stop; }

  /// \realtime The virtual time [ns]. A pending injected delay is consumed here: the time
  /// jumps forward by it first (without running the hook; the hook catches up at the next
  /// sleep). So a delay injected before a sleep shows as wake latency, one injected after
  /// the wake as compute time.
  std::int64_t now_ns() noexcept override {
    now_ += pending_delay_;
    pending_delay_ = 0;
    return now_;
  }

  /// \realtime Jumps to `t_ns` (nothing when it has passed), running the advance hook over
  /// [now, t_ns) first. \return false (time not advanced) when the stop flag is already set;
  /// false (time at t_ns) when the hook raised it; true otherwise.
  bool sleep_until(std::int64_t t_ns) noexcept override {
    ++sleeps_;
    if (stopped()) return false;
    if (t_ns > now_) {
      if (hook_) hook_(now_, t_ns);
      now_ = t_ns;
    }
    return !stopped();
  }

  /// \realtime Adds `ns` (>= 0) to the time at the next now_ns() call: an overrun, a slow
  /// iteration or a late wake, for tests.
  void inject_delay(std::int64_t ns) noexcept {
    if (ns > 0) pending_delay_ += ns;
  }

  /// \realtime Moves the time forward by `ns` now, running the advance hook over the
  /// interval (time passing outside a sleep, e.g. a blocking I/O call in a test).
  void advance(std::int64_t ns) noexcept {
    if (ns <= 0) return;
    const std::int64_t to = now_ + ns;
    if (hook_) hook_(now_, to);
    now_ = to;
  }

  /// The time without consuming a pending delay [ns].
  std::int64_t peek_ns() const noexcept { return now_; }
  /// How many times sleep_until() was called.
  std::int64_t sleeps() const noexcept { return sleeps_; }

 private:
  bool stopped() const noexcept { return stop_ != nullptr && *stop_ != 0; }

  std::int64_t now_ = 0;
  std::int64_t pending_delay_ = 0;
  std::int64_t sleeps_ = 0;
  const volatile std::sig_atomic_t* stop_ = nullptr;
  AdvanceHook hook_;
};

}  // namespace trbc::sim
