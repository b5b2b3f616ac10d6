// Deadline accounting on the virtual clock: injected overruns are counted exactly, the phase
// is kept (skip-ahead) or re-based, compute time and wake latency are measured.
#include "trbc/app/rt_loop.hpp"

#include <catch2/catch.hpp>

#include <cstdint>
#include <vector>

#include "trbc/sim/virtual_clock.hpp"

namespace test_rt_loop {
constexpr std::int64_t kRtlTs = 20'000'000;  // 20 ms
}
using test_rt_loop::kRtlTs;

TEST_CASE("rt loop: on time, deadlines on the absolute grid", "[firmware][rt_loop]") {
  trbc::sim::VirtualClock clock(5'000);
  trbc::app::RtLoop loop(clock, kRtlTs);
  loop.start();
  for (int k = 1; k <= 10; ++k) {
    clock.inject_delay(3'000'000);  // 3 ms of compute per iteration
    REQUIRE(loop.wait_next());
    CHECK(loop.wake_ns() == 5'000 + k * kRtlTs);  // compute time does not shift the grid
    CHECK(loop.slot() == k);
    CHECK(loop.last_compute_ns() == 3'000'000);
  }
  const auto& c = loop.counters();
  CHECK(c.iterations == 10);
  CHECK(c.deadline_misses == 0);
  CHECK(c.skipped_periods == 0);
  CHECK(c.max_compute_ns == 3'000'000);
  CHECK(c.total_compute_ns == 30'000'000);
  CHECK(c.max_latency_ns == 0);
}

TEST_CASE("rt loop: injected overruns are counted exactly, phase kept", "[firmware][rt_loop]") {
  trbc::sim::VirtualClock clock(0);
  trbc::app::RtLoop loop(clock, kRtlTs, trbc::app::DeadlinePolicy::SkipAhead);
  loop.start();
  // Per iteration: the compute time injected; overruns at 3 (1.5 Ts), 7 (just over), 12 (3.2 Ts).
  std::vector<std::int64_t> compute(20, 1'000'000);
  compute[3] = kRtlTs + kRtlTs / 2;  // ends 0.5 Ts after the next deadline: misses it, skips 1 slot
  compute[7] = kRtlTs + 1;        // 1 ns late: still a miss, skips 1 slot
  compute[12] = 3 * kRtlTs + kRtlTs / 5;  // 2 more grid deadlines pass: skips 3 slots
  std::int64_t expected_slot = 0;
  for (std::size_t k = 0; k < compute.size(); ++k) {
    clock.inject_delay(compute[k]);
    REQUIRE(loop.wait_next());
    expected_slot += 1;
    if (k == 3 || k == 7) expected_slot += 1;
    if (k == 12) expected_slot += 3;
    CHECK(loop.slot() == expected_slot);
    CHECK(loop.wake_ns() == expected_slot * kRtlTs);  // every wake on the original grid
    CHECK(loop.last_latency_ns() == 0);
  }
  const auto& c = loop.counters();
  CHECK(c.deadline_misses == 3);
  CHECK(c.skipped_periods == 5);
  CHECK(c.max_compute_ns == 3 * kRtlTs + kRtlTs / 5);
  CHECK(c.iterations == 20);
}

TEST_CASE("rt loop: an overrun exactly at the deadline is not a miss", "[firmware][rt_loop]") {
  trbc::sim::VirtualClock clock(0);
  trbc::app::RtLoop loop(clock, kRtlTs);
  loop.start();
  clock.inject_delay(kRtlTs);
  REQUIRE(loop.wait_next());
  CHECK(loop.counters().deadline_misses == 0);
  CHECK(loop.wake_ns() == kRtlTs);
}

TEST_CASE("rt loop: rebase starts at once and moves the grid", "[firmware][rt_loop]") {
  trbc::sim::VirtualClock clock(0);
  trbc::app::RtLoop loop(clock, kRtlTs, trbc::app::DeadlinePolicy::Rebase);
  loop.start();
  clock.inject_delay(2 * kRtlTs + 5'000'000);  // 2.25 Ts: misses d1, d2 passed too
  REQUIRE(loop.wait_next());
  CHECK(loop.wake_ns() == 2 * kRtlTs + 5'000'000);  // no sleep: the next iteration starts now
  CHECK(loop.counters().deadline_misses == 1);
  CHECK(loop.counters().skipped_periods == 1);  // slot 1 was lost whole
  CHECK(loop.slot() == 2);
  REQUIRE(loop.wait_next());
  CHECK(loop.wake_ns() == 3 * kRtlTs + 5'000'000);  // the new phase
}

TEST_CASE("rt loop: wake latency and stop requests", "[firmware][rt_loop]") {
  volatile std::sig_atomic_t stop = 0;
  trbc::sim::VirtualClock clock(0, &stop);
  trbc::app::RtLoop loop(clock, kRtlTs);
  loop.start();
  REQUIRE(loop.wait_next());
  clock.inject_delay(0);
  // A late wake: the delay injected before the sleep shows after it.
  clock.set_advance_hook([&](std::int64_t, std::int64_t) { clock.inject_delay(150'000); });
  REQUIRE(loop.wait_next());
  CHECK(loop.last_latency_ns() == 150'000);
  CHECK(loop.counters().max_latency_ns == 150'000);
  clock.set_advance_hook([&](std::int64_t, std::int64_t) { stop = 1; });
  CHECK_FALSE(loop.wait_next());
  CHECK(loop.counters().iterations == 3);
}
