// The virtual clock: jumps to deadlines, runs the advance hook over each slept interval,
// injected delays appear at the next now_ns(), and the stop flag ends sleeps.
#include "trbc/sim/virtual_clock.hpp"

#include <catch2/catch.hpp>

#include <csignal>
#include <cstdint>
#include <utility>
#include <vector>

TEST_CASE("virtual clock: sleeps jump to the deadline through the hook", "[firmware][clock]") {
  trbc::sim::VirtualClock clock(1000);
  std::vector<std::pair<std::int64_t, std::int64_t>> slept;
  clock.set_advance_hook([&](std::int64_t from, std::int64_t to) { slept.emplace_back(from, to); });
  CHECK(clock.now_ns() == 1000);
  CHECK(clock.sleep_until(5000));
  CHECK(clock.now_ns() == 5000);
  CHECK(clock.sleep_until(4000));  // in the past: returns at once, no hook
  CHECK(clock.now_ns() == 5000);
  REQUIRE(slept.size() == 1);
  CHECK(slept[0] == std::make_pair(std::int64_t{1000}, std::int64_t{5000}));
  clock.advance(250);
  CHECK(clock.now_ns() == 5250);
  CHECK(slept.size() == 2);
  CHECK(clock.sleeps() == 2);
}

TEST_CASE("virtual clock: injected delays are consumed at the next now_ns", "[firmware][clock]") {
  trbc::sim::VirtualClock clock(0);
  clock.inject_delay(300);
  CHECK(clock.peek_ns() == 0);
  CHECK(clock.now_ns() == 300);
  CHECK(clock.now_ns() == 300);  // consumed once
  clock.inject_delay(-5);        // ignored
  CHECK(clock.now_ns() == 300);
  // Injected before a sleep: shows after the wake (wake latency).
  clock.inject_delay(70);
  CHECK(clock.sleep_until(1000));
  CHECK(clock.now_ns() == 1070);
}

TEST_CASE("virtual clock: the stop flag ends sleeps", "[firmware][clock]") {
  volatile std::sig_atomic_t stop = 0;
  trbc::sim::VirtualClock clock(0, &stop);
  // Raised inside the hook (as a signal arriving mid-sleep): the sleep returns false at its end.
  clock.set_advance_hook([&](std::int64_t, std::int64_t to) {
    if (to >= 3000) stop = 1;
  });
  CHECK(clock.sleep_until(1000));
  CHECK_FALSE(clock.sleep_until(3000));
  // Already set: no time passes.
  CHECK_FALSE(clock.sleep_until(9000));
  CHECK(clock.now_ns() == 3000);
  stop = 0;
  clock.set_advance_hook(nullptr);
  CHECK(clock.sleep_until(9000));
}
