#include "trbc/sim/sim_pwm_chip.hpp"

#include <catch2/catch.hpp>

#include "trbc/sim/kernel_parse.hpp"

namespace test_sim_pwm_chip {

using trbc::sim::MemorySysfs;
using trbc::sim::PwmLayout;
using trbc::sim::SimPwmChip;
using trbc::sim::SimPwmChipConfig;

std::unique_ptr<SimPwmChip> chip_in(MemorySysfs& fs, PwmLayout layout, const char* suffix = "pwm") {
  SimPwmChipConfig c;
  c.epwmss = "48304000";
  c.chip_number = 6;
  c.layout = layout;
  c.device_suffix = suffix;
  auto r = SimPwmChip::install(fs, c);
  REQUIRE(r.ok());
  return std::move(r.value());
}

int store(MemorySysfs& fs, const std::string& path, const std::string& text) {
  auto a = fs.open(path, true);
  REQUIRE(a.ok());
  return a.value()->write(text).error;
}

TEST_CASE("kstrtou64 base 0: the kernel's radix rules", "[firmware][sim][pwm]") {
  using trbc::sim::kstrtou64;
  std::uint64_t v = 0;
  CHECK(kstrtou64("1000000", 0, v) == 0);
  CHECK(v == 1000000);
  CHECK(kstrtou64("1000000\n", 0, v) == 0);  // one trailing newline
  CHECK(kstrtou64("010", 0, v) == 0);
  CHECK(v == 8);  // leading zero: octal
  CHECK(kstrtou64("0x10", 0, v) == 0);
  CHECK(v == 16);
  CHECK(kstrtou64("0X1f", 0, v) == 0);
  CHECK(v == 31);
  CHECK(kstrtou64("+7", 0, v) == 0);
  CHECK(v == 7);
  CHECK(kstrtou64("0", 0, v) == 0);
  CHECK(v == 0);
  CHECK(kstrtou64("08", 0, v) == EINVAL);  // 8 is not an octal digit
  CHECK(kstrtou64("0x", 0, v) == EINVAL);
  CHECK(kstrtou64("", 0, v) == EINVAL);
  CHECK(kstrtou64("-1", 0, v) == EINVAL);
  CHECK(kstrtou64("1 ", 0, v) == EINVAL);
  CHECK(kstrtou64("12\n\n", 0, v) == EINVAL);
  CHECK(kstrtou64("18446744073709551615", 0, v) == 0);
  CHECK(kstrtou64("18446744073709551616", 0, v) == ERANGE);
  std::int64_t s = 0;
  CHECK(trbc::sim::kstrtos64("-12", 0, s) == 0);
  CHECK(s == -12);
  CHECK(trbc::sim::kstrtos64("-010", 0, s) == 0);
  CHECK(s == -8);
}

TEST_CASE("SimPwmChip installs the device tree and the class link", "[firmware][sim][pwm]") {
  MemorySysfs fs;
  auto chip = chip_in(fs, PwmLayout::ChipSubdir, "ehrpwm");
  const std::string dir = "/sys/devices/platform/ocp/48304000.epwmss/48304200.ehrpwm/pwm/pwmchip6";
  CHECK(chip->chip_dir() == dir);
  CHECK(fs.value(dir + "/npwm") == "2\n");
  CHECK(fs.exists("/sys/class/pwm/pwmchip6/export"));
  CHECK_FALSE(fs.exists(dir + "/pwm0"));
  CHECK(store(fs, "/sys/class/pwm/pwmchip6/export", "0") == 0);
  CHECK(fs.list(dir + "/pwm0") ==
        std::vector<std::string>{"duty_cycle", "enable", "period", "polarity"});
  CHECK(fs.value(dir + "/pwm0/period") == "0\n");
  CHECK(fs.value(dir + "/pwm0/polarity") == "normal\n");
  CHECK(store(fs, dir + "/export", "0") == EBUSY);   // double export
  CHECK(store(fs, dir + "/export", "2") == EINVAL);  // beyond npwm
  CHECK(store(fs, dir + "/unexport", "1") == ENODEV);
  CHECK(store(fs, dir + "/unexport", "0") == 0);
  CHECK_FALSE(fs.exists(dir + "/pwm0"));
  CHECK_FALSE(chip->exported(0));
}

TEST_CASE("SimPwmChip dash layout: pwm-N:M linked from /sys/class/pwm", "[firmware][sim][pwm]") {
  MemorySysfs fs;
  auto chip = chip_in(fs, PwmLayout::Dash);
  CHECK(store(fs, chip->chip_dir() + "/export", "1") == 0);
  CHECK(fs.exists(chip->chip_dir() + "/pwm-6:1/period"));
  CHECK_FALSE(fs.exists(chip->chip_dir() + "/pwm1"));
  CHECK(store(fs, "/sys/class/pwm/pwm-6:1/period", "20000000") == 0);
  CHECK(chip->period_ns(1) == 20000000);
  CHECK(store(fs, chip->chip_dir() + "/unexport", "1") == 0);
  CHECK_FALSE(fs.exists("/sys/class/pwm/pwm-6:1"));
}

TEST_CASE("SimPwmChip applies the PWM core's rules on every store", "[firmware][sim][pwm]") {
  MemorySysfs fs;
  auto chip = chip_in(fs, PwmLayout::ChipSubdir);
  const std::string ch = chip->chip_dir() + "/pwm0";
  REQUIRE(store(fs, chip->chip_dir() + "/export", "0") == 0);
  CHECK(store(fs, ch + "/duty_cycle", "1000") == EINVAL);  // period still 0
  CHECK(store(fs, ch + "/enable", "1") == EINVAL);
  CHECK(store(fs, ch + "/period", "0") == EINVAL);
  CHECK(store(fs, ch + "/period", "20000000") == 0);
  CHECK(store(fs, ch + "/duty_cycle", "20000001") == EINVAL);  // duty > period
  CHECK(store(fs, ch + "/duty_cycle", "1500000") == 0);
  CHECK(store(fs, ch + "/period", "1000000") == EINVAL);  // below the duty
  CHECK(store(fs, ch + "/enable", "2") == EINVAL);
  CHECK(store(fs, ch + "/enable", "1") == 0);
  CHECK(chip->enabled(0));
  CHECK(store(fs, ch + "/polarity", "inversed") == EBUSY);  // while enabled
  CHECK(store(fs, ch + "/polarity", "sideways") == EINVAL);
  // Zero padding: "01500000" is octal to the kernel, and '8'/'9' make it invalid.
  CHECK(store(fs, ch + "/duty_cycle", "0777") == 0);
  CHECK(chip->duty_ns(0) == 511);
  CHECK(store(fs, ch + "/duty_cycle", "01900000") == EINVAL);
  CHECK(chip->duty_ns(0) == 511);
  CHECK(fs.value(ch + "/duty_cycle") == "511\n");
  CHECK(store(fs, ch + "/duty_cycle", "0x10") == 0);
  CHECK(chip->duty_ns(0) == 16);
}

TEST_CASE("SimPwmChip: channels A and B share one period", "[firmware][sim][pwm]") {
  MemorySysfs fs;
  auto chip = chip_in(fs, PwmLayout::ChipSubdir);
  const std::string a = chip->chip_dir() + "/pwm0", b = chip->chip_dir() + "/pwm1";
  REQUIRE(store(fs, chip->chip_dir() + "/export", "0") == 0);
  REQUIRE(store(fs, chip->chip_dir() + "/export", "1") == 0);
  CHECK(store(fs, a + "/period", "3333333") == 0);
  CHECK(store(fs, b + "/period", "20000000") == EINVAL);  // conflicts with channel 0
  CHECK(store(fs, b + "/period", "3333333") == 0);
  CHECK(store(fs, a + "/period", "3000000") == EINVAL);  // now B holds it too
  // Unexporting B frees its period.
  CHECK(store(fs, chip->chip_dir() + "/unexport", "1") == 0);
  CHECK(store(fs, a + "/period", "3000000") == 0);
  const auto& log = chip->log();
  REQUIRE(log.size() >= 2);
  CHECK(std::string(log[3].attribute) == "period");
  CHECK(log[3].channel == 1);
  CHECK(log[3].error == EINVAL);
}

TEST_CASE("SimPwmChip: udev denials refuse the first opens", "[firmware][sim][pwm]") {
  MemorySysfs fs;
  SimPwmChipConfig c;
  c.udev_denials = 2;
  auto r = SimPwmChip::install(fs, c);
  REQUIRE(r.ok());
  const std::string ch = r.value()->chip_dir() + "/pwm0";
  REQUIRE(store(fs, r.value()->chip_dir() + "/export", "0") == 0);
  CHECK_FALSE(fs.open(ch + "/period", true).ok());
  CHECK_FALSE(fs.open(ch + "/period", true).ok());
  CHECK(fs.open(ch + "/period", true).ok());
  SimPwmChipConfig bad;
  bad.epwmss = "nothex";
  CHECK_FALSE(SimPwmChip::install(fs, bad).ok());
}

}  // namespace test_sim_pwm_chip
