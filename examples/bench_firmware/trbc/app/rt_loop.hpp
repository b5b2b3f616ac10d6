#pragma once
/// \file
/// Absolute-deadline pacing of the control loop on a hal::Clock (CLOCK_MONOTONIC with
/// clock_nanosleep(TIMER_ABSTIME) on the board, the virtual clock in simulation), with the
/// deadline accounting of docs/board.md §4: per-iteration compute time and wake latency,
/// deadline misses, periods skipped, and their extremes.
///
/// Deadlines are d_k = t0 + k Ts on a fixed grid: an iteration's compute time never shifts the
/// next deadline (relative sleeps drift, absolute ones do not). An iteration that ends after
/// the next deadline d is an overrun: one deadline miss, and missed = ⌊(now − d)/Ts⌋ further
/// grid deadlines also passed. The policy decides what comes next:
///   - SkipAhead (default): keep the phase; the next iteration starts at the first grid
///     deadline after now, d + (missed + 1) Ts; the missed + 1 slots in between are skipped
///     (the actuators hold the last command through them).
///   - Rebase: start the next iteration at once and move the grid to now (t0 ← now − k Ts);
///     the `missed` whole slots lost are counted as skipped.
///
/// Run time: noexcept, no allocation, bounded.
#include <cstdint>
#include <limits>

#include "trbc/hal/clock.hpp"

namespace trbc::app {

/// What happens after an overrun (see the file comment).
enum class DeadlinePolicy : std::uint8_t { SkipAhead, Rebase };

/// The counters of a run (times in ns).
struct RtCounters {
  std::int64_t iterations = 0;       ///< iterations accounted (wait_next() calls)
  std::int64_t deadline_misses = 0;  ///< iterations that ended after the next deadline
  std::int64_t skipped_periods = 0;  ///< grid slots in which no iteration started
  std::int64_t max_compute_ns = 0;   ///< longest iteration (wake → wait_next)
  std::int64_t min_compute_ns = std::numeric_limits<std::int64_t>::max();
  std::int64_t total_compute_ns = 0;  ///< sum over the iterations (mean = total / iterations)
  std::int64_t max_latency_ns = 0;    ///< latest wake after its deadline
  std::int64_t total_latency_ns = 0;
  std::int64_t early_wakes = 0;  ///< sleeps ended by a stop request
};

class RtLoop {
 public:
  /// `period_ns` > 0 (Ts); the clock outlives the loop.
  RtLoop(hal::Clock& clock, std::int64_t period_ns,
         DeadlinePolicy policy = DeadlinePolicy::SkipAhead) noexcept
      : clock_(&clock), period_(period_ns > 0 ? period_ns : 1), policy_(policy) {}

  /// \realtime Starts the schedule: the first deadline is now (iteration 0 runs at once).
  void start() noexcept {
    t0_ = clock_->now_ns();
    deadline_ = wake_ = t0_;
    slot_ = 0;
    last_compute_ = last_latency_ = 0;
    counters_ = RtCounters{};
  }

  /// \realtime Zeroes the counters, keeping the schedule (e.g. at the start of a phase).
  void reset_counters() noexcept { counters_ = RtCounters{}; }

  /// \realtime Ends the current iteration and sleeps until the next one's deadline (per the
  /// policy after an overrun). \return false when the sleep was ended by a stop request
  /// (then wake_ns() is the time of that early wake and no new deadline was reached).
  bool wait_next() noexcept {
    const std::int64_t end = clock_->now_ns();
    last_compute_ = end - wake_;
    account_compute(last_compute_);
    std::int64_t next = deadline_ + period_;
    std::int64_t next_slot = slot_ + 1;
    if (end > next) {  // overrun: the next deadline has already passed
      ++counters_.deadline_misses;
      const std::int64_t missed = (end - next) / period_;
      if (policy_ == DeadlinePolicy::SkipAhead) {
        next += (missed + 1) * period_;
        next_slot += missed + 1;
        counters_.skipped_periods += missed + 1;
      } else {
        next_slot += missed;
        counters_.skipped_periods += missed;
        next = end;
        t0_ = end - next_slot * period_;
      }
    }
    const bool on_time = clock_->sleep_until(next);
    const std::int64_t woke = clock_->now_ns();
    wake_ = woke;
    if (!on_time && woke < next) {
      ++counters_.early_wakes;
      last_latency_ = 0;
      return false;
    }
    deadline_ = next;
    slot_ = next_slot;
    last_latency_ = woke - next;
    if (last_latency_ > counters_.max_latency_ns) counters_.max_latency_ns = last_latency_;
    counters_.total_latency_ns += last_latency_;
    return on_time;
  }

  /// Time of the current iteration's wake [ns] (clock time).
  std::int64_t wake_ns() const noexcept { return wake_; }
  /// The current iteration's deadline (scheduled start) [ns].
  std::int64_t deadline_ns() const noexcept { return deadline_; }
  /// The current iteration's grid slot: (deadline − t0) / Ts, so slot · Ts is its time
  /// in the run (skipped slots included).
  std::int64_t slot() const noexcept { return slot_; }
  /// Time of the current deadline since start() [ns] on the grid (slot · Ts).
  std::int64_t elapsed_ns() const noexcept { return slot_ * period_; }
  /// The period [ns].
  std::int64_t period_ns() const noexcept { return period_; }
  /// The compute time of the last finished iteration [ns].
  std::int64_t last_compute_ns() const noexcept { return last_compute_; }
  /// How late the current iteration woke after its deadline [ns].
  std::int64_t last_latency_ns() const noexcept { return last_latency_; }
  const RtCounters& counters() const noexcept { return counters_; }

 private:
  void account_compute(std::int64_t c) noexcept {
    ++counters_.iterations;
    counters_.total_compute_ns += c;
    if (c > counters_.max_compute_ns) counters_.max_compute_ns = c;
    if (c < counters_.min_compute_ns) counters_.min_compute_ns = c;
  }

  hal::Clock* clock_;
  std::int64_t period_;
  DeadlinePolicy policy_;
  std::int64_t t0_ = 0, deadline_ = 0, wake_ = 0, slot_ = 0;
  std::int64_t last_compute_ = 0, last_latency_ = 0;
  RtCounters counters_;
};

}  // namespace trbc::app
