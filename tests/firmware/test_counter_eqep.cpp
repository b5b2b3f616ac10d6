#include "trbc/drivers/counter_eqep.hpp"

#include <catch2/catch.hpp>

#include "hw_fake_tree.hpp"
#include "trbc/posix/posix_sysfs.hpp"
#include "trbc/sim/memory_sysfs.hpp"
#include "trbc/sim/sim_counter.hpp"

namespace test_counter_eqep {

using trbc::drivers::CounterEqep;

std::unique_ptr<trbc::sim::SimCounter> eqep(trbc::sim::MemorySysfs& fs, const std::string& dev,
                                            int index) {
  trbc::sim::SimCounterConfig c;
  c.device = dev;
  c.counter_index = index;
  auto r = trbc::sim::SimCounter::install(fs, c);
  REQUIRE(r.ok());
  return std::move(r.value());
}

std::int64_t read_count(CounterEqep& c) {
  std::int64_t k = 0;
  REQUIRE(c.read(k).ok());
  return k;
}

TEST_CASE("CounterEqep finds its counter by name whatever the counterX numbering",
          "[firmware][eqep]") {
  trbc::sim::MemorySysfs fs;
  // Probe order shuffled: eQEP2 is counter0, eQEP0 counter2.
  auto q2 = eqep(fs, "48304180", 0);
  auto q0 = eqep(fs, "48300180", 2);
  auto q1 = eqep(fs, "48302180", 1);
  auto r = CounterEqep::open(fs, "48302180");
  REQUIRE(r.ok());
  CHECK(r.value().directory() == "/sys/bus/counter/devices/counter1");
  auto r2 = CounterEqep::open(fs, "48304180");
  REQUIRE(r2.ok());
  CHECK(r2.value().directory() == "/sys/bus/counter/devices/counter0");
  // Moving eQEP1's shaft shows on eQEP1 only.
  q1->set_position(123);
  q2->set_position(-7);
  CHECK(read_count(r.value()) == 123);
  CHECK(read_count(r2.value()) == -7);
  auto none = CounterEqep::open(fs, "48306180");
  REQUIRE_FALSE(none.ok());
  CHECK_THAT(none.message(), Catch::Contains("48306180"));
  CHECK_THAT(none.message(), Catch::Contains("counter2 \"48300180.counter\""));
}

TEST_CASE("CounterEqep falls back to the device symlink", "[firmware][eqep]") {
  trbc::sim::MemorySysfs fs;
  trbc::sim::SimCounterConfig c;
  c.device = "48304180";
  c.counter_index = 3;
  c.name = "ti-eqep";  // a name that does not carry the address
  auto sim = trbc::sim::SimCounter::install(fs, c);
  REQUIRE(sim.ok());
  auto r = CounterEqep::open(fs, "48304180");
  REQUIRE(r.ok());
  CHECK(r.value().directory() == "/sys/bus/counter/devices/counter3");
}

TEST_CASE("CounterEqep init: ceiling, function, enable, count in this order", "[firmware][eqep]") {
  trbc::sim::MemorySysfs fs;
  auto sim = eqep(fs, "48304180", 0);
  sim->set_position(500);  // the shaft moved before the driver started: QPOSMAX 0 keeps count 0
  CHECK(sim->register_value() == 0);
  fs.enable_write_log(16);
  auto r = CounterEqep::open(fs, "48304180");
  REQUIRE(r.ok());
  const auto w = fs.writes();
  REQUIRE(w.size() == 4);
  const std::string c0 =
      "/sys/devices/platform/ocp/48304000.epwmss/48304180.counter/counter0/count0/";
  CHECK(w[0].path == c0 + "ceiling");
  CHECK(w[0].text == "4294967295");
  CHECK(w[1].path == c0 + "function");
  CHECK(w[1].text == "quadrature x4");
  CHECK(w[2].path == c0 + "enable");
  CHECK(w[2].text == "1");
  CHECK(w[3].path == c0 + "count");
  CHECK(w[3].text == "0");
  for (const auto& e : w) CHECK(e.error == 0);
  CHECK(sim->ceiling() == 4294967295ULL);
  CHECK(sim->enabled());
  CHECK(read_count(r.value()) == 0);
}

TEST_CASE("CounterEqep unwraps the u32 count across 2^32 both ways", "[firmware][eqep]") {
  trbc::sim::MemorySysfs fs;
  auto sim = eqep(fs, "48304180", 0);
  auto r = CounterEqep::open(fs, "48304180");
  REQUIRE(r.ok());
  CounterEqep& c = r.value();
  sim->set_position(-5);  // backwards from 0: the register shows 2^32 − 5
  CHECK(sim->register_value() == 4294967291ULL);
  CHECK(read_count(c) == -5);
  // Forward in steps below 2^31 to 10^10 counts (more than two wraps).
  std::int64_t p = -5;
  while (p < 10'000'000'000LL) {
    p += 1'500'000'000LL;
    sim->set_position(p);
    REQUIRE(read_count(c) == p);
  }
  CHECK(sim->register_value() == static_cast<std::uint64_t>(p % 4294967296LL));
  while (p > -10'000'000'000LL) {
    p -= 2'000'000'000LL;
    sim->set_position(p);
    REQUIRE(read_count(c) == p);
  }
  REQUIRE(c.zero().ok());
  CHECK(read_count(c) == 0);
  sim->set_position(p + 42);
  CHECK(read_count(c) == 42);
}

TEST_CASE("CounterEqep unwraps across a smaller ceiling (modulo ceiling + 1)", "[firmware][eqep]") {
  trbc::sim::MemorySysfs fs;
  auto sim = eqep(fs, "48304180", 0);
  auto r = CounterEqep::open(fs, "48304180", 999999);
  REQUIRE(r.ok());
  CounterEqep& c = r.value();
  CHECK(c.ceiling() == 999999);
  sim->set_position(-2);  // the eLinux procedure: backwards from 0 wraps to 999998
  CHECK(sim->register_value() == 999998);
  CHECK(read_count(c) == -2);
  std::int64_t p = -2;
  for (int i = 0; i < 20; ++i) {  // 20 steps of 3/10 of a wrap, forward then back
    p += i < 10 ? 300000 : -450000;
    sim->set_position(p);
    REQUIRE(read_count(c) == p);
  }
  CHECK_FALSE(CounterEqep::open(fs, "48304180", 0).ok());
  CHECK_FALSE(CounterEqep::open(fs, "48304180", 4294967296ULL).ok());
}

TEST_CASE("CounterEqep on a fake tree: values, and a missing file named", "[firmware][eqep]") {
  const char* const files[] = {"", "ceiling", "function", "enable", "count"};
  for (const char* victim : files) {
    trbc_hw_test::FakeTree t;
    for (int x : {0, 1}) {
      const std::string d = "/sys/bus/counter/devices/counter" + std::to_string(x);
      t.file(d + "/name", x == 0 ? "48302180.counter\n" : "48304180.counter\n");
      for (const char* f : {"count", "ceiling", "enable", "function"}) {
        t.file(d + "/count0/" + f, std::string(f) == "function" ? "increase\n" : "0\n");
      }
    }
    const std::string c0 = "/sys/bus/counter/devices/counter1/count0/";
    if (*victim != '\0') REQUIRE(t.remove(c0 + victim));
    trbc::posix::PosixSysfs fs(t.root());
    auto r = CounterEqep::open(fs, "48304180");
    INFO("removed " << victim);
    if (*victim == '\0') {
      REQUIRE(r.ok());
      CHECK(t.read(c0 + "ceiling") == "4294967295");
      CHECK(t.read(c0 + "function") == "quadrature x4");
      CHECK(t.read(c0 + "enable") == "1");
      CHECK(t.read(c0 + "count") == "0");
      t.file(c0 + "count", "4294967295\n");
      CHECK(read_count(r.value()) == -1);
      t.file(c0 + "count", "garbage\n");
      std::int64_t k = 0;
      CHECK(r.value().read(k).error == EIO);
    } else {
      REQUIRE_FALSE(r.ok());
      CHECK_THAT(r.message(), Catch::Contains(t.root() + c0 + victim));
    }
  }
}

TEST_CASE("CounterEqep: a refused write names the file and the text", "[firmware][eqep]") {
  trbc::sim::MemorySysfs fs;
  auto sim = eqep(fs, "48304180", 0);
  const std::string f = "/sys/bus/counter/devices/counter0/count0/function";
  fs.add_file(f, trbc::sim::FileHooks{[](std::string_view) { return EINVAL; }, {}, {}, false});
  auto r = CounterEqep::open(fs, "48304180");
  REQUIRE_FALSE(r.ok());
  CHECK_THAT(r.message(), Catch::Contains("count0/function"));
  CHECK_THAT(r.message(), Catch::Contains("quadrature x4"));
  CHECK_THAT(r.message(), Catch::Contains("Invalid argument"));
  CounterEqep closed;
  std::int64_t k = 0;
  CHECK(closed.read(k).error == EBADF);
}

}  // namespace test_counter_eqep
