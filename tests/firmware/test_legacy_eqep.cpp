#include "trbc/drivers/legacy_eqep.hpp"

#include <catch2/catch.hpp>

#include "hw_fake_tree.hpp"
#include "trbc/posix/posix_sysfs.hpp"
#include "trbc/sim/memory_sysfs.hpp"
#include "trbc/sim/sim_counter.hpp"

namespace test_legacy_eqep {

using trbc::drivers::LegacyEqep;

std::unique_ptr<trbc::sim::SimCounter> legacy(trbc::sim::MemorySysfs& fs, const std::string& dev) {
  trbc::sim::SimCounterConfig c;
  c.device = dev;
  c.layout = trbc::sim::CounterLayout::LegacyEqep;
  auto r = trbc::sim::SimCounter::install(fs, c);
  REQUIRE(r.ok());
  return std::move(r.value());
}

std::int64_t legacy_count(LegacyEqep& e) {
  std::int64_t k = 0;
  REQUIRE(e.read(k).ok());
  return k;
}

TEST_CASE("LegacyEqep init: mode 0 (absolute), enabled 1, position 0", "[firmware][eqep]") {
  trbc::sim::MemorySysfs fs;
  auto sim = legacy(fs, "48302180");
  auto other = legacy(fs, "48304180");
  fs.enable_write_log(8);
  auto r = LegacyEqep::open(fs, "48302180");
  REQUIRE(r.ok());
  const std::string d = "/sys/devices/platform/ocp/48302000.epwmss/48302180.eqep";
  CHECK(r.value().directory() == d);
  const auto w = fs.writes();
  REQUIRE(w.size() == 3);
  CHECK(w[0].path == d + "/mode");
  CHECK(w[0].text == "0");
  CHECK(w[1].path == d + "/enabled");
  CHECK(w[1].text == "1");
  CHECK(w[2].path == d + "/position");
  CHECK(w[2].text == "0");
  CHECK(sim->enabled());
  CHECK(sim->mode() == 0);
  CHECK_FALSE(other->enabled());
}

TEST_CASE("LegacyEqep unwraps the s32 position across ±2^31", "[firmware][eqep]") {
  trbc::sim::MemorySysfs fs;
  auto sim = legacy(fs, "48304180");
  auto r = LegacyEqep::open(fs, "48304180");
  REQUIRE(r.ok());
  LegacyEqep& e = r.value();
  sim->set_position(-3);
  CHECK(fs.value("/sys/devices/platform/ocp/48304000.epwmss/48304180.eqep/position") == "-3\n");
  CHECK(legacy_count(e) == -3);
  std::int64_t p = -3;
  for (int i = 0; i < 8; ++i) {  // past +2^31 (the text turns negative) and on
    p += 1'000'000'000LL;
    sim->set_position(p);
    REQUIRE(legacy_count(e) == p);
  }
  CHECK(p > 4294967296LL);
  for (int i = 0; i < 12; ++i) {
    p -= 1'500'000'000LL;
    sim->set_position(p);
    REQUIRE(legacy_count(e) == p);
  }
  REQUIRE(e.zero().ok());
  CHECK(legacy_count(e) == 0);
}

TEST_CASE("LegacyEqep on a fake tree: values, and missing files named", "[firmware][eqep]") {
  const char* const files[] = {"", "mode", "enabled", "position"};
  for (const char* victim : files) {
    trbc_hw_test::FakeTree t;
    const std::string d = "/sys/devices/platform/ocp/48300000.epwmss/48300180.eqep";
    for (const char* f : {"enabled", "position", "period", "mode"}) t.file(d + "/" + f, "1\n");
    if (*victim != '\0') REQUIRE(t.remove(d + "/" + victim));
    trbc::posix::PosixSysfs fs(t.root());
    auto r = LegacyEqep::open(fs, "48300180");
    INFO("removed " << victim);
    if (*victim == '\0') {
      REQUIRE(r.ok());
      CHECK(t.read(d + "/mode") == "0");
      CHECK(t.read(d + "/enabled") == "1");
      CHECK(t.read(d + "/position") == "0");
      t.file(d + "/position", "-2147483648\n");
      CHECK(legacy_count(r.value()) == -2147483648LL);
      t.file(d + "/position", "2147483647\n");  // one count back across the s32 wrap
      CHECK(legacy_count(r.value()) == -2147483649LL);
    } else {
      REQUIRE_FALSE(r.ok());
      CHECK_THAT(r.message(), Catch::Contains(t.root() + d + "/" + victim));
    }
  }
  trbc_hw_test::FakeTree empty;
  empty.mkdirs("/sys/devices/platform/ocp");
  trbc::posix::PosixSysfs fs(empty.root());
  auto none = LegacyEqep::open(fs, "48304180");
  REQUIRE_FALSE(none.ok());
  CHECK_THAT(none.message(), Catch::Contains("48304000.epwmss/48304180.eqep"));
  CHECK_THAT(none.message(), Catch::Contains("CounterEqep"));
}

}  // namespace test_legacy_eqep
