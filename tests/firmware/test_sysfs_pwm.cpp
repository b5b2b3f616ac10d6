#include "trbc/drivers/sysfs_pwm.hpp"

#include <catch2/catch.hpp>

#include "hw_fake_tree.hpp"
#include "trbc/posix/posix_sysfs.hpp"
#include "trbc/sim/memory_sysfs.hpp"
#include "trbc/sim/sim_pwm_chip.hpp"

namespace test_sysfs_pwm {

using trbc::drivers::PwmPin;
using trbc::drivers::SysfsPwm;
constexpr std::chrono::milliseconds no_wait{0};

// A chip as a 4.14+ kernel shows it, with the channel directory already there (no kernel runs
// in a fake tree: the export file is a plain file).
std::string chip_tree(trbc_hw_test::FakeTree& t, const std::string& suffix, int n) {
  const std::string chip = "/sys/devices/platform/ocp/48302000.epwmss/48302200." + suffix +
                           "/pwm/pwmchip" + std::to_string(n);
  t.file(chip + "/npwm", "2\n");
  t.file(chip + "/export");
  t.file(chip + "/unexport");
  return chip;
}

void channel_files(trbc_hw_test::FakeTree& t, const std::string& dir) {
  // A previous run's values, longer than what is written next: no stale digits may remain.
  t.file(dir + "/period", "20000000\n");
  t.file(dir + "/duty_cycle", "1500000\n");
  t.file(dir + "/enable", "0\n");
  t.file(dir + "/polarity", "normal\n");
}

std::unique_ptr<trbc::sim::SimPwmChip> sim_chip(trbc::sim::MemorySysfs& fs,
                                                trbc::sim::PwmLayout layout, int udev = 0) {
  trbc::sim::SimPwmChipConfig c;
  c.epwmss = "48302000";
  c.chip_number = 4;
  c.layout = layout;
  c.udev_denials = udev;
  auto r = trbc::sim::SimPwmChip::install(fs, c);
  REQUIRE(r.ok());
  return std::move(r.value());
}

TEST_CASE("find_pwm_chip: by device address, .pwm and .ehrpwm, not by number", "[firmware][pwm]") {
  for (const std::string suffix : {"pwm", "ehrpwm"}) {
    trbc_hw_test::FakeTree t;
    // Another module first, with a lower chip number: must not be taken.
    t.file("/sys/devices/platform/ocp/48300000.epwmss/48300200." + suffix + "/pwm/pwmchip0/npwm",
           "2\n");
    const std::string chip = chip_tree(t, suffix, 3);
    trbc::posix::PosixSysfs fs(t.root());
    auto r = trbc::drivers::find_pwm_chip(fs, "48302000");
    REQUIRE(r.ok());
    CHECK(r.value() == chip);
    auto hex = trbc::drivers::find_pwm_chip(fs, "0x48302000");
    REQUIRE(hex.ok());
    CHECK(hex.value() == chip);
  }
}

TEST_CASE("find_pwm_chip: falls back to the /sys/class/pwm links", "[firmware][pwm]") {
  trbc_hw_test::FakeTree t;
  // A kernel with a target-module level in the path: the ocp glob misses, the class link has it.
  const std::string real =
      "/sys/devices/platform/ocp/48302000.target-module/48302000.epwmss/48302200.pwm/pwm/pwmchip5";
  t.file(real + "/npwm", "2\n");
  t.symlink("/sys/class/pwm/pwmchip2",
            "../../devices/platform/ocp/48300000.target-module/48300000.epwmss/48300200.pwm/pwm/"
            "pwmchip2");
  t.symlink("/sys/class/pwm/pwmchip5", "../../devices" + real.substr(12));
  trbc::posix::PosixSysfs fs(t.root());
  auto r = trbc::drivers::find_pwm_chip(fs, "48302000");
  REQUIRE(r.ok());
  CHECK(r.value() == "/sys/class/pwm/pwmchip5");
  auto none = trbc::drivers::find_pwm_chip(fs, "48304000");
  REQUIRE_FALSE(none.ok());
  CHECK_THAT(none.message(), Catch::Contains("48304200"));
  CHECK_THAT(none.message(),
             Catch::Contains(t.root() + "/sys/devices/platform/ocp/48304000.epwmss"));
  CHECK_FALSE(trbc::drivers::find_pwm_chip(fs, "4830200z").ok());
}

TEST_CASE("SysfsPwm on a fake tree: pwmchipN/pwmM layout, values as plain decimal",
          "[firmware][pwm]") {
  for (const std::string suffix : {"pwm", "ehrpwm"}) {
    trbc_hw_test::FakeTree t;
    const std::string chip = chip_tree(t, suffix, 3);
    channel_files(t, chip + "/pwm1");
    trbc::posix::PosixSysfs fs(t.root());
    auto r = SysfsPwm::open(fs, PwmPin{"48302000", 1}, no_wait);
    REQUIRE(r.ok());
    SysfsPwm pwm = std::move(r.value());
    CHECK(pwm.channel_dir() == chip + "/pwm1");
    CHECK(t.read(chip + "/export") == "1");
    // What a previous run left is read back.
    CHECK(pwm.period_ns() == 20000000);
    CHECK(pwm.duty_ns() == 1500000);
    REQUIRE(pwm.configure(3333333, 1000000).ok());
    CHECK(t.read(chip + "/pwm1/period") == "3333333");
    CHECK(t.read(chip + "/pwm1/duty_cycle") == "1000000");
    CHECK(t.read(chip + "/pwm1/enable") == "1");
    // No zero padding: small values are not written with leading zeros (octal to the kernel).
    REQUIRE(pwm.set_duty_ns(0).ok());
    CHECK(t.read(chip + "/pwm1/duty_cycle") == "0");
    REQUIRE(pwm.set_duty_ns(75).ok());
    CHECK(t.read(chip + "/pwm1/duty_cycle") == "75");
    REQUIRE(pwm.disable().ok());
    CHECK(t.read(chip + "/pwm1/enable") == "0");
  }
}

TEST_CASE("SysfsPwm on a fake tree: /sys/class/pwm/pwm-N:M layout", "[firmware][pwm]") {
  trbc_hw_test::FakeTree t;
  const std::string chip = chip_tree(t, "pwm", 4);
  channel_files(t, "/sys/class/pwm/pwm-4:0");
  trbc::posix::PosixSysfs fs(t.root());
  auto r = SysfsPwm::open(fs, PwmPin{"48302000", 0}, no_wait);
  REQUIRE(r.ok());
  SysfsPwm pwm = std::move(r.value());
  CHECK(pwm.channel_dir() == "/sys/class/pwm/pwm-4:0");
  CHECK(t.read(chip + "/export") == "0");
  REQUIRE(pwm.configure(20000000, 1500000).ok());
  CHECK(t.read("/sys/class/pwm/pwm-4:0/period") == "20000000");
  CHECK(t.read("/sys/class/pwm/pwm-4:0/duty_cycle") == "1500000");
  CHECK(t.read("/sys/class/pwm/pwm-4:0/enable") == "1");
}

TEST_CASE("SysfsPwm: a missing file fails open with a message naming it", "[firmware][pwm]") {
  const char* const files[] = {"export", "period", "duty_cycle", "enable"};
  for (const char* f : files) {
    trbc_hw_test::FakeTree t;
    const std::string chip = chip_tree(t, "pwm", 3);
    channel_files(t, chip + "/pwm0");
    const std::string victim = std::string(f) == "export" ? chip + "/export" : chip + "/pwm0/" + f;
    REQUIRE(t.remove(victim));
    trbc::posix::PosixSysfs fs(t.root());
    auto r = SysfsPwm::open(fs, PwmPin{"48302000", 0}, no_wait);
    INFO("deleted " << victim);
    REQUIRE_FALSE(r.ok());
    if (std::string(f) == "duty_cycle") {
      // Without duty_cycle no channel directory is recognised: the message lists where it looked.
      CHECK_THAT(r.message(), Catch::Contains(t.root() + chip + "/pwm0"));
      CHECK_THAT(r.message(), Catch::Contains("duty_cycle"));
    } else {
      CHECK_THAT(r.message(), Catch::Contains(t.root() + victim));
    }
  }
}

TEST_CASE("SysfsPwm: bad pins are refused before any write", "[firmware][pwm]") {
  trbc::sim::MemorySysfs fs;
  auto chip = sim_chip(fs, trbc::sim::PwmLayout::ChipSubdir);
  auto bad = SysfsPwm::open(fs, PwmPin{"48302000", 2}, no_wait);
  REQUIRE_FALSE(bad.ok());
  CHECK_THAT(bad.message(), Catch::Contains("0 (A) or 1 (B)"));
  CHECK(chip->log().empty());
  SysfsPwm closed;
  CHECK(closed.configure(1000, 10).error == EBADF);
  CHECK(closed.set_duty_ns(10).error == EBADF);
  CHECK(closed.disable().error == EBADF);
}

TEST_CASE("SysfsPwm write order: export, period, duty_cycle, enable (kernel model)",
          "[firmware][pwm]") {
  for (auto layout : {trbc::sim::PwmLayout::ChipSubdir, trbc::sim::PwmLayout::Dash}) {
    trbc::sim::MemorySysfs fs;
    auto chip = sim_chip(fs, layout);
    auto r = SysfsPwm::open(fs, PwmPin{"48302000", 1}, no_wait);
    REQUIRE(r.ok());
    SysfsPwm pwm = std::move(r.value());
    CHECK(pwm.channel_dir() == (layout == trbc::sim::PwmLayout::ChipSubdir
                                    ? chip->chip_dir() + "/pwm1"
                                    : chip->chip_dir() + "/pwm-4:1"));
    REQUIRE(pwm.configure(3333333, 1000000).ok());
    const auto& log = chip->log();
    REQUIRE(log.size() == 4);
    CHECK(std::string(log[0].attribute) == "export");
    CHECK(log[0].str() == "1");
    CHECK(std::string(log[1].attribute) == "period");
    CHECK(log[1].str() == "3333333");
    CHECK(std::string(log[2].attribute) == "duty_cycle");
    CHECK(log[2].str() == "1000000");
    CHECK(std::string(log[3].attribute) == "enable");
    CHECK(log[3].str() == "1");
    for (const auto& w : log) CHECK(w.error == 0);
    CHECK(chip->period_ns(1) == 3333333);
    CHECK(chip->duty_ns(1) == 1000000);
    CHECK(chip->enabled(1));
  }
}

TEST_CASE("SysfsPwm lowers the duty first when the new period is below it", "[firmware][pwm]") {
  trbc::sim::MemorySysfs fs;
  auto chip = sim_chip(fs, trbc::sim::PwmLayout::ChipSubdir);
  auto r = SysfsPwm::open(fs, PwmPin{"48302000", 0}, no_wait);
  REQUIRE(r.ok());
  SysfsPwm pwm = std::move(r.value());
  REQUIRE(pwm.configure(20000000, 2000000).ok());
  chip->clear_log();
  // 2 ms duty > 1.5 ms new period: period first would be EINVAL in the kernel.
  REQUIRE(pwm.configure(1500000, 1000000).ok());
  const auto& log = chip->log();
  REQUIRE(log.size() == 3);
  CHECK(std::string(log[0].attribute) == "duty_cycle");
  CHECK(std::string(log[1].attribute) == "period");
  CHECK(std::string(log[2].attribute) == "enable");
  for (const auto& w : log) CHECK(w.error == 0);
  CHECK(chip->period_ns(0) == 1500000);
  CHECK(chip->duty_ns(0) == 1000000);
  // Shrinking the period above the duty keeps period first.
  chip->clear_log();
  REQUIRE(pwm.configure(1200000, 1000000).ok());
  CHECK(std::string(chip->log()[0].attribute) == "period");
}

TEST_CASE("SysfsPwm: a previous run's export (EBUSY) and values are fine", "[firmware][pwm]") {
  trbc::sim::MemorySysfs fs;
  auto chip = sim_chip(fs, trbc::sim::PwmLayout::ChipSubdir);
  {
    auto first = SysfsPwm::open(fs, PwmPin{"48302000", 0}, no_wait);
    REQUIRE(first.ok());
    REQUIRE(first.value().configure(20000000, 18000000).ok());
  }
  chip->clear_log();
  auto again = SysfsPwm::open(fs, PwmPin{"48302000", 0}, no_wait);
  REQUIRE(again.ok());
  REQUIRE(chip->log().size() == 1);
  CHECK(chip->log()[0].error == EBUSY);  // the kernel refused the export, the driver went on
  SysfsPwm pwm = std::move(again.value());
  CHECK(pwm.duty_ns() == 18000000);
  // The kernel still holds an 18 ms duty: the new 3.3 ms period needs the duty lowered first.
  REQUIRE(pwm.configure(3333333, 1000000).ok());
  CHECK(chip->period_ns(0) == 3333333);
}

TEST_CASE("SysfsPwm: duty > period and period 0 are refused in user space", "[firmware][pwm]") {
  trbc::sim::MemorySysfs fs;
  auto chip = sim_chip(fs, trbc::sim::PwmLayout::ChipSubdir);
  auto r = SysfsPwm::open(fs, PwmPin{"48302000", 0}, no_wait);
  REQUIRE(r.ok());
  SysfsPwm pwm = std::move(r.value());
  chip->clear_log();
  CHECK(pwm.configure(1000, 1001).error == EINVAL);
  CHECK(pwm.configure(0, 0).error == EINVAL);
  CHECK(chip->log().empty());  // nothing reached the kernel
  REQUIRE(pwm.configure(20000000, 1500000).ok());
  chip->clear_log();
  CHECK(pwm.set_duty_ns(20000001).error == EINVAL);
  CHECK(chip->log().empty());
  CHECK(pwm.duty_ns() == 1500000);
}

TEST_CASE("SysfsPwm: the other channel's period conflict comes back as EINVAL", "[firmware][pwm]") {
  trbc::sim::MemorySysfs fs;
  auto chip = sim_chip(fs, trbc::sim::PwmLayout::ChipSubdir);
  auto a = SysfsPwm::open(fs, PwmPin{"48302000", 0}, no_wait);
  auto b = SysfsPwm::open(fs, PwmPin{"48302000", 1}, no_wait);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  REQUIRE(a.value().configure(3333333, 1000000).ok());
  const trbc::hal::IoStatus s = b.value().configure(20000000, 1500000);
  CHECK(s.error == EINVAL);
  CHECK_THAT(s.what, Catch::Contains("period"));
  CHECK_FALSE(chip->enabled(1));
  REQUIRE(b.value().configure(3333333, 1200000).ok());  // the shared period is accepted
}

TEST_CASE("SysfsPwm retries once when udev has not fixed permissions yet", "[firmware][pwm]") {
  trbc::sim::MemorySysfs fs;
  auto chip = sim_chip(fs, trbc::sim::PwmLayout::ChipSubdir, 1);
  auto r = SysfsPwm::open(fs, PwmPin{"48302000", 0}, no_wait);
  REQUIRE(r.ok());
  REQUIRE(r.value().configure(20000000, 1500000).ok());

  trbc::sim::MemorySysfs fs2;
  auto chip2 = sim_chip(fs2, trbc::sim::PwmLayout::ChipSubdir, 100);  // never ready
  auto bad = SysfsPwm::open(fs2, PwmPin{"48302000", 0}, no_wait);
  REQUIRE_FALSE(bad.ok());
  CHECK_THAT(bad.message(), Catch::Contains("Permission denied"));
  CHECK_THAT(bad.message(), Catch::Contains("/pwm0/"));
}

}  // namespace test_sysfs_pwm
