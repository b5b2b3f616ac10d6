#include "trbc/posix/i2c_dev.hpp"

#include <catch2/catch.hpp>

#include "hw_fake_tree.hpp"
#include "trbc/sim/memory_sysfs.hpp"

namespace test_i2c_dev {

// The i2c-N links of a BeagleBone (4.x+): i2c-0 and i2c-2 on the OMAP controllers, a cape
// adapter i2c-1 elsewhere; I2C2 is 4819c000.i2c.
void bbg_links(trbc_hw_test::FakeTree& t) {
  t.symlink("/sys/bus/i2c/devices/i2c-0", "../../../devices/platform/ocp/44e0b000.i2c/i2c-0");
  t.symlink("/sys/bus/i2c/devices/i2c-1", "../../../devices/platform/ocp/4802a000.i2c/i2c-1");
  t.symlink("/sys/bus/i2c/devices/i2c-2", "../../../devices/platform/ocp/4819c000.i2c/i2c-2");
  t.symlink("/sys/bus/i2c/devices/2-0054",
            "../../../devices/platform/ocp/4819c000.i2c/i2c-2/2-0054");
}

}  // namespace test_i2c_dev

TEST_CASE("I2cDev resolves the controller address through the i2c-N symlinks",
          "[firmware][posix][i2c]") {
  trbc_hw_test::FakeTree t;
  test_i2c_dev::bbg_links(t);
  trbc::posix::PosixSysfs fs(t.root());
  auto r = trbc::posix::I2cDev::resolve_adapter(fs, "4819c000.i2c");
  REQUIRE(r.ok());
  CHECK(r.value() == "/dev/i2c-2");
  auto bare = trbc::posix::I2cDev::resolve_adapter(fs, "4802a000");
  REQUIRE(bare.ok());
  CHECK(bare.value() == "/dev/i2c-1");
  auto path = trbc::posix::I2cDev::resolve_adapter(fs, "/dev/i2c-7");
  REQUIRE(path.ok());
  CHECK(path.value() == "/dev/i2c-7");
  auto none = trbc::posix::I2cDev::resolve_adapter(fs, "48060000.i2c");
  REQUIRE_FALSE(none.ok());
  CHECK_THAT(none.message(), Catch::Contains("48060000.i2c"));
  CHECK_THAT(none.message(), Catch::Contains(t.root() + "/sys/bus/i2c/devices"));
  CHECK_THAT(none.message(), Catch::Contains("i2c-2 -> "));  // what was found
}

TEST_CASE("I2cDev resolution is independent of the adapter numbering (memory tree)",
          "[firmware][posix][i2c]") {
  // The 3.8 kernels numbered I2C2 as i2c-1: the address still finds it.
  trbc::sim::MemorySysfs fs;
  fs.add_symlink("/sys/bus/i2c/devices/i2c-0", "../../../devices/platform/ocp/44e0b000.i2c/i2c-0");
  fs.add_symlink("/sys/bus/i2c/devices/i2c-1", "../../../devices/platform/ocp/4819c000.i2c/i2c-1");
  auto r = trbc::posix::I2cDev::resolve_adapter(fs, "4819c000.i2c");
  REQUIRE(r.ok());
  CHECK(r.value() == "/dev/i2c-1");
  CHECK_FALSE(trbc::posix::I2cDev::resolve_adapter(fs, "").ok());
}

TEST_CASE("I2cDev open refuses what is not an i2c-dev character device, naming it",
          "[firmware][posix][i2c]") {
  trbc_hw_test::FakeTree t;
  test_i2c_dev::bbg_links(t);
  t.file("/dev/i2c-2", "");  // a regular file where the device node should be
  auto r = trbc::posix::I2cDev::open(t.root(), "4819c000.i2c");
  REQUIRE_FALSE(r.ok());
  CHECK_THAT(r.message(), Catch::Contains(t.root() + "/dev/i2c-2"));
  CHECK_THAT(r.message(), Catch::Contains("not an i2c-dev character device"));
  CHECK_FALSE(r.value().is_open());

  auto missing = trbc::posix::I2cDev::open(t.root(), "/dev/i2c-5");
  REQUIRE_FALSE(missing.ok());
  CHECK_THAT(missing.message(), Catch::Contains(t.root() + "/dev/i2c-5"));
  CHECK_THAT(missing.message(), Catch::Contains("No such file"));

  // A character device that is not an I2C adapter: I2C_FUNCS fails.
  auto null_dev = trbc::posix::I2cDev::open("/", "/dev/null");
  REQUIRE_FALSE(null_dev.ok());
  CHECK_THAT(null_dev.message(), Catch::Contains("/dev/null"));
  CHECK_THAT(null_dev.message(), Catch::Contains("I2C_FUNCS"));

  auto bad_timeout = trbc::posix::I2cDev::open(t.root(), "/dev/i2c-2", 0);
  REQUIRE_FALSE(bad_timeout.ok());
  CHECK_THAT(bad_timeout.message(), Catch::Contains("timeout_ms"));
}

TEST_CASE("I2cDev closed device fails transfers with EBADF and moves", "[firmware][posix][i2c]") {
  trbc::posix::I2cDev dev;
  std::uint8_t reg = 0x75, v = 0;
  const trbc::hal::IoStatus s = dev.transfer(0x68, &reg, 1, &v, 1);
  CHECK(s.error == EBADF);
  trbc::posix::I2cDev moved(std::move(dev));
  CHECK_FALSE(moved.is_open());
}
