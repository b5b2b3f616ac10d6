#pragma once
/// \file
/// `PosixClock`: the clock seam on Linux. CLOCK_MONOTONIC (never jumps with NTP, unlike
/// CLOCK_REALTIME) and absolute-deadline sleeps with clock_nanosleep(TIMER_ABSTIME), so the
/// loop period does not drift by the compute time as a relative sleep would. Time is int64 ns
/// everywhere: a 32-bit `long` or `time_t` on the board would overflow.
#include <time.h>

#include <cerrno>
#include <csignal>
#include <cstdint>

#include "trbc/hal/clock.hpp"

namespace trbc::posix {

/// The monotonic clock, with a stop request to end a sleep early.
class PosixClock final : public hal::Clock {
 public:
  /// \param stop a flag a signal handler sets to request a stop (may be null: never stops).
  ///        The clock only reads it.
  explicit PosixClock(const volatile std::sig_atomic_t* stop = nullptr) noexcept : stop_(stop) {}

  /// CLOCK_MONOTONIC [ns]. Run time: noexcept.
  std::int64_t now_ns() noexcept override {
    timespec ts{};
    ::clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 +
           static_cast<std::int64_t>(ts.tv_nsec);
  }

  /// Sleeps until `t_ns` on CLOCK_MONOTONIC (absolute, TIMER_ABSTIME). A signal (EINTR)
  /// re-calls the sleep with the same deadline, unless the stop flag is set.
  /// \return true at the deadline (also when it has passed already); false when the stop flag
  ///         is set (before or during the sleep) or clock_nanosleep fails otherwise (EINVAL:
  ///         negative deadline), so a caller never sleeps forever on a bad clock.
  ///         Run time: noexcept.
  bool sleep_until(std::int64_t t_ns) noexcept override {
    if (stop_requested()) return false;
    if (t_ns < 0) return false;
    timespec deadline{};
    deadline.tv_sec = static_cast<time_t>(t_ns / 1'000'000'000);
    deadline.tv_nsec = static_cast<long>(t_ns % 1'000'000'000);
    for (;;) {
      const int rc = ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr);
      if (rc == 0) return !stop_requested();
      if (rc != EINTR) return false;
      if (stop_requested()) return false;
    }
  }

 private:
  bool stop_requested() const noexcept { return stop_ != nullptr && *stop_ != 0; }

  const volatile std::sig_atomic_t* stop_ = nullptr;
};

}  // namespace trbc::posix
