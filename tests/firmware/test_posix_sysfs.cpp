#include "trbc/posix/posix_sysfs.hpp"

#include <catch2/catch.hpp>

#include "hw_fake_tree.hpp"

namespace test_posix_sysfs {

std::string read_all(trbc::hal::Attribute& a) {
  char buf[128];
  std::size_t n = 0;
  REQUIRE(a.read(buf, sizeof buf, n).ok());
  return std::string(buf, n);
}

}  // namespace test_posix_sysfs

TEST_CASE("PosixSysfs maps board paths under the root prefix", "[firmware][posix]") {
  trbc_hw_test::FakeTree t;
  t.file("/sys/class/pwm/pwmchip0/npwm", "2\n");
  trbc::posix::PosixSysfs fs(t.root() + "/");  // a trailing '/' is ignored
  CHECK(fs.map("/sys/class/pwm") == t.root() + "/sys/class/pwm");
  CHECK(fs.describe("/sys/x") == t.root() + "/sys/x");
  CHECK(fs.exists("/sys/class/pwm/pwmchip0/npwm"));
  CHECK_FALSE(fs.exists("/sys/class/pwm/pwmchip1"));
  CHECK(trbc::posix::PosixSysfs("/").map("/sys/a") == "/sys/a");
  CHECK(trbc::posix::PosixSysfs().root().empty());
}

TEST_CASE("PosixSysfs lists sorted and reads symlinks", "[firmware][posix]") {
  trbc_hw_test::FakeTree t;
  t.file("/d/b");
  t.file("/d/a");
  t.file("/d/c/x");
  t.symlink("/d/link", "../target/dir");
  trbc::posix::PosixSysfs fs(t.root());
  CHECK(fs.list("/d") == std::vector<std::string>{"a", "b", "c", "link"});
  CHECK(fs.list("/missing").empty());
  auto l = fs.read_link("/d/link");
  REQUIRE(l.ok());
  CHECK(l.value() == "../target/dir");
  CHECK(fs.exists("/d/link"));  // a dangling link exists (lstat)
  auto bad = fs.read_link("/d/a");
  REQUIRE_FALSE(bad.ok());
  CHECK_THAT(bad.message(), Catch::Contains(t.root() + "/d/a"));
}

TEST_CASE("PosixSysfs attribute: pread/pwrite at 0, truncated like a sysfs store",
          "[firmware][posix]") {
  trbc_hw_test::FakeTree t;
  t.file("/sys/a/period", "3333333\n");
  trbc::posix::PosixSysfs fs(t.root());
  auto a = fs.open("/sys/a/period", true);
  REQUIRE(a.ok());
  CHECK(test_posix_sysfs::read_all(*a.value()) == "3333333\n");
  // A shorter value must not leave the old trailing bytes (the regular-file pitfall).
  REQUIRE(a.value()->write("1000").ok());
  CHECK(t.read("/sys/a/period") == "1000");
  CHECK(test_posix_sysfs::read_all(*a.value()) == "1000");
  REQUIRE(a.value()->write("5").ok());
  CHECK(t.read("/sys/a/period") == "5");
  REQUIRE(a.value()->write("123456789").ok());  // longer, then read again from offset 0
  CHECK(test_posix_sysfs::read_all(*a.value()) == "123456789");
  // A small buffer: at most cap − 1 bytes, NUL-terminated.
  char small[4];
  std::size_t n = 0;
  REQUIRE(a.value()->read(small, sizeof small, n).ok());
  CHECK(n == 3);
  CHECK(std::string(small) == "123");
}

TEST_CASE("PosixSysfs open failures name the full path", "[firmware][posix]") {
  trbc_hw_test::FakeTree t;
  t.mkdirs("/sys/dir");
  trbc::posix::PosixSysfs fs(t.root());
  auto missing = fs.open("/sys/class/pwm/pwmchip0/export", true);
  REQUIRE_FALSE(missing.ok());
  CHECK_THAT(missing.message(), Catch::Contains(t.root() + "/sys/class/pwm/pwmchip0/export"));
  CHECK_THAT(missing.message(), Catch::Contains("No such file"));
  auto dir = fs.open("/sys/dir", false);
  REQUIRE_FALSE(dir.ok());
  CHECK_THAT(dir.message(), Catch::Contains("directory"));
}

TEST_CASE("PosixSysfs write to a read-only descriptor reports the errno", "[firmware][posix]") {
  trbc_hw_test::FakeTree t;
  t.file("/sys/ro", "1");
  trbc::posix::PosixSysfs fs(t.root());
  auto a = fs.open("/sys/ro", false);
  REQUIRE(a.ok());
  const trbc::hal::IoStatus s = a.value()->write("2");
  CHECK_FALSE(s.ok());
  CHECK(s.error == EBADF);
  CHECK(t.read("/sys/ro") == "1");
}
