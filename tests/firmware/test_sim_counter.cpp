#include "trbc/sim/sim_counter.hpp"

#include <catch2/catch.hpp>

namespace test_sim_counter {

using trbc::sim::CounterLayout;
using trbc::sim::MemorySysfs;
using trbc::sim::SimCounter;
using trbc::sim::SimCounterConfig;

int counter_store(MemorySysfs& fs, const std::string& path, const std::string& text) {
  auto a = fs.open(path, true);
  REQUIRE(a.ok());
  return a.value()->write(text).error;
}

TEST_CASE("SimCounter: the counter-subsystem tree, linked from /sys/bus/counter",
          "[firmware][sim][eqep]") {
  MemorySysfs fs;
  SimCounterConfig c;
  c.device = "48302180";
  c.counter_index = 5;
  auto r = SimCounter::install(fs, c);
  REQUIRE(r.ok());
  const std::string d = "/sys/bus/counter/devices/counter5";
  CHECK(fs.value(d + "/name") == "48302180.counter\n");
  CHECK(fs.value(d + "/num_counts") == "1\n");
  auto link = fs.read_link(d + "/device");
  REQUIRE(link.ok());
  CHECK(link.value() == "../../48302180.counter");
  CHECK(fs.exists(d + "/device/counter5/count0/count"));  // the link resolves to the device
  CHECK(fs.value(d + "/count0/function") == "quadrature x4\n");
  CHECK(r.value()->directory() ==
        "/sys/devices/platform/ocp/48302000.epwmss/48302180.counter/counter5");
}

TEST_CASE("SimCounter: count stays 0 until the ceiling is written; wraps modulo ceiling+1",
          "[firmware][sim][eqep]") {
  MemorySysfs fs;
  auto r = SimCounter::install(fs, SimCounterConfig{});
  REQUIRE(r.ok());
  SimCounter& s = *r.value();
  const std::string c0 = "/sys/bus/counter/devices/counter0/count0";
  CHECK(counter_store(fs, c0 + "/enable", "1") == 0);
  s.set_position(1234);
  CHECK(fs.value(c0 + "/count") == "0\n");                 // QPOSMAX = 0
  CHECK(counter_store(fs, c0 + "/count", "1") == EINVAL);  // above the ceiling
  CHECK(counter_store(fs, c0 + "/ceiling", "999") == 0);
  s.set_position(1234 + 1005);
  CHECK(fs.value(c0 + "/count") == "5\n");  // 1005 mod 1000
  s.set_position(1234 + 1005 - 10);
  CHECK(s.register_value() == 995);
  CHECK(counter_store(fs, c0 + "/count", "1000") == EINVAL);
  CHECK(counter_store(fs, c0 + "/count", "0x10") == 0);  // base 0
  CHECK(s.register_value() == 16);
  CHECK(counter_store(fs, c0 + "/ceiling", "4294967296") == ERANGE);
  CHECK(counter_store(fs, c0 + "/ceiling", "4294967295") == 0);
  s.set_position(1234 + 1005 - 10 - 20);
  CHECK(fs.value(c0 + "/count") == "4294967292\n");  // 16 − 20 modulo 2^32
  // Disabled: the shaft turns, the count does not.
  CHECK(counter_store(fs, c0 + "/enable", "0") == 0);
  s.set_position(0);
  CHECK(s.register_value() == 4294967292ULL);
  CHECK(counter_store(fs, c0 + "/enable", "maybe") == EINVAL);
  CHECK(counter_store(fs, c0 + "/function", "quadrature x2") == EINVAL);
  CHECK(counter_store(fs, c0 + "/function", "decrease\n") == 0);
  CHECK(std::string(s.function()) == "decrease");
}

TEST_CASE("SimCounter legacy layout: s32 position, absolute mode", "[firmware][sim][eqep]") {
  MemorySysfs fs;
  SimCounterConfig c;
  c.layout = CounterLayout::LegacyEqep;
  auto r = SimCounter::install(fs, c);
  REQUIRE(r.ok());
  SimCounter& s = *r.value();
  const std::string d = "/sys/devices/platform/ocp/48304000.epwmss/48304180.eqep";
  CHECK(r.value()->directory() == d);
  s.set_position(100);
  CHECK(fs.value(d + "/position") == "0\n");  // not enabled
  CHECK(counter_store(fs, d + "/enabled", "1") == 0);
  s.set_position(90);
  CHECK(fs.value(d + "/position") == "-10\n");
  s.set_position(90 + 2147483647LL + 11);  // past +2^31: shown negative as s32
  CHECK(fs.value(d + "/position") == "-2147483648\n");
  CHECK(counter_store(fs, d + "/position", "-5") == 0);
  CHECK(fs.value(d + "/position") == "-5\n");
  CHECK(counter_store(fs, d + "/position", "2147483648") == ERANGE);
  CHECK(counter_store(fs, d + "/mode", "2") == EINVAL);
  CHECK(counter_store(fs, d + "/mode", "1") == 0);
  CHECK(counter_store(fs, d + "/position", "7") == 0);  // ignored in relative mode
  CHECK(counter_store(fs, d + "/mode", "0") == 0);
  CHECK(fs.value(d + "/position") == "-5\n");
  CHECK(counter_store(fs, d + "/period", "1000000000") == 0);
  CHECK(fs.value(d + "/period") == "1000000000\n");
}

}  // namespace test_sim_counter
