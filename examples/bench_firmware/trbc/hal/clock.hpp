#pragma once
/// \file
/// The clock seam: monotonic time and absolute-deadline sleep. POSIX: CLOCK_MONOTONIC and
/// clock_nanosleep(TIMER_ABSTIME); simulation: a virtual clock that jumps to the deadline
/// (and advances the simulated bench to it), so runs are deterministic and faster than real time.
#include <cstdint>

namespace trbc::hal {

class Clock {
 public:
  virtual ~Clock() = default;
  /// Monotonic time [ns] (int64 everywhere: 32-bit time_t/long overflow on the board).
  virtual std::int64_t now_ns() noexcept = 0;
  /// Sleeps until the absolute time `t_ns` (returns at once when it has passed). Returns
  /// false when woken early by a stop request (a signal), true at the deadline.
  virtual bool sleep_until(std::int64_t t_ns) noexcept = 0;
};

}  // namespace trbc::hal
