#include "trbc/posix/posix_clock.hpp"

#include <catch2/catch.hpp>

#include <csignal>

namespace test_posix_clock {

TEST_CASE("PosixClock: monotonic ns, past deadlines return at once", "[firmware][posix]") {
  trbc::posix::PosixClock clock;
  const std::int64_t a = clock.now_ns();
  const std::int64_t b = clock.now_ns();
  CHECK(a > 0);
  CHECK(b >= a);
  CHECK(clock.sleep_until(a));         // already passed: true, no sleep
  CHECK(clock.sleep_until(0));         // long passed
  CHECK_FALSE(clock.sleep_until(-1));  // a negative deadline is refused, never slept on
}

TEST_CASE("PosixClock: a set stop flag ends the sleep with false", "[firmware][posix]") {
  volatile std::sig_atomic_t stop = 0;
  trbc::posix::PosixClock clock(&stop);
  CHECK(clock.sleep_until(clock.now_ns()));
  stop = 1;
  // A deadline an hour away: the flag is seen before sleeping.
  CHECK_FALSE(clock.sleep_until(clock.now_ns() + 3'600'000'000'000LL));
}

}  // namespace test_posix_clock
