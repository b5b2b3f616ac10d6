#include "trbc/sim/memory_sysfs.hpp"

#include <catch2/catch.hpp>

namespace test_memory_sysfs {

using trbc::sim::FileHooks;
using trbc::sim::MemorySysfs;

std::string mem_read(trbc::hal::Attribute& a) {
  char buf[80];
  std::size_t n = 0;
  REQUIRE(a.read(buf, sizeof buf, n).ok());
  return std::string(buf, n);
}

TEST_CASE("MemorySysfs: files, implied directories, sorted lists", "[firmware][sim][sysfs]") {
  MemorySysfs fs;
  fs.add_file("/sys/a/b/z", "1\n");
  fs.add_file("/sys/a/b/y");
  fs.add_file("/sys/a/b-c/x");
  fs.add_file("/sys/a/b/sub/deep");
  CHECK(fs.exists("/sys"));
  CHECK(fs.exists("/sys/a/b"));
  CHECK(fs.exists("/"));
  CHECK_FALSE(fs.exists("/sys/a/q"));
  CHECK(fs.list("/sys/a") == std::vector<std::string>{"b", "b-c"});
  CHECK(fs.list("/sys/a/b") == std::vector<std::string>{"sub", "y", "z"});
  CHECK(fs.list("/sys/a/b/z").empty());  // a file is not a directory
  CHECK(fs.list("/nope").empty());
  CHECK(fs.value("/sys/a/b/z") == "1\n");
  CHECK(fs.describe("/sys/x") == "/sys/x");
}

TEST_CASE("MemorySysfs: plain values are replaced by a write, read from offset 0",
          "[firmware][sim][sysfs]") {
  MemorySysfs fs;
  fs.add_file("/f", "3333333\n");
  auto a = fs.open("/f", true);
  REQUIRE(a.ok());
  CHECK(mem_read(*a.value()) == "3333333\n");
  REQUIRE(a.value()->write("5").ok());
  CHECK(mem_read(*a.value()) == "5");  // no stale bytes, like a sysfs store
  const std::string big(MemorySysfs::value_capacity, 'x');
  CHECK(a.value()->write(big).error == EINVAL);
  auto ro = fs.open("/f", false);
  REQUIRE(ro.ok());
  CHECK(ro.value()->write("1").error == EBADF);
  fs.set_writable("/f", false);
  auto denied = fs.open("/f", true);
  REQUIRE_FALSE(denied.ok());
  CHECK_THAT(denied.message(), Catch::Contains("/f: Permission denied"));
  auto missing = fs.open("/sys/none/period", true);
  REQUIRE_FALSE(missing.ok());
  CHECK_THAT(missing.message(), Catch::Contains("/sys/none/period: No such file"));
  fs.add_dir("/d");
  auto dir = fs.open("/d", false);
  REQUIRE_FALSE(dir.ok());
  CHECK_THAT(dir.message(), Catch::Contains("Is a directory"));
}

TEST_CASE("MemorySysfs: symlinks, relative and absolute, chained, with ..",
          "[firmware][sim][sysfs]") {
  MemorySysfs fs;
  fs.add_file("/sys/devices/platform/ocp/x.pwm/pwm/pwmchip3/npwm", "2\n");
  fs.add_symlink("/sys/class/pwm/pwmchip3", "../../devices/platform/ocp/x.pwm/pwm/pwmchip3");
  fs.add_symlink("/sys/abs", "/sys/class/pwm");
  fs.add_symlink("/sys/loop1", "loop2");
  fs.add_symlink("/sys/loop2", "loop1");
  CHECK(fs.value("/sys/class/pwm/pwmchip3/npwm") == "2\n");
  CHECK(fs.value("/sys/abs/pwmchip3/npwm") == "2\n");
  CHECK(fs.value("/sys/class/pwm/pwmchip3/../pwmchip3/./npwm") == "2\n");
  CHECK(fs.list("/sys/abs/pwmchip3") == std::vector<std::string>{"npwm"});
  auto l = fs.read_link("/sys/class/pwm/pwmchip3");
  REQUIRE(l.ok());
  CHECK(l.value() == "../../devices/platform/ocp/x.pwm/pwm/pwmchip3");
  CHECK(fs.exists("/sys/loop1"));             // the link itself
  CHECK_FALSE(fs.exists("/sys/loop1/file"));  // a loop resolves to nothing
  CHECK_FALSE(fs.open("/sys/loop1", false).ok());
  CHECK_FALSE(fs.read_link("/sys/class").ok());
  // Adding through a link puts the file at its canonical place.
  fs.add_file("/sys/class/pwm/pwmchip3/export");
  CHECK(fs.exists("/sys/devices/platform/ocp/x.pwm/pwm/pwmchip3/export"));
}

TEST_CASE("MemorySysfs: hooks model the kernel; removal invalidates open attributes",
          "[firmware][sim][sysfs]") {
  MemorySysfs fs;
  int stored = 0, opens = 0;
  FileHooks h;
  h.store_written = false;
  h.on_write = [&](std::string_view t) {
    if (t == "bad") return EINVAL;
    stored = static_cast<int>(t.size());
    return 0;
  };
  h.on_read = [&](char* b, std::size_t cap, std::size_t& len) {
    len = static_cast<std::size_t>(std::snprintf(b, cap, "len=%d\n", stored));
    return 0;
  };
  h.on_open = [&](bool writable) { return writable && opens++ == 0 ? EACCES : 0; };
  fs.add_file("/k", std::move(h));
  auto first = fs.open("/k", true);
  REQUIRE_FALSE(first.ok());
  CHECK_THAT(first.message(), Catch::Contains("Permission denied"));
  auto a = fs.open("/k", true);
  REQUIRE(a.ok());
  CHECK(a.value()->write("bad").error == EINVAL);
  REQUIRE(a.value()->write("abcd").ok());
  CHECK(mem_read(*a.value()) == "len=4\n");
  CHECK(fs.value("/k") == "len=4\n");
  CHECK(fs.remove("/k"));
  CHECK_FALSE(fs.exists("/k"));
  CHECK(a.value()->write("x").error == ENODEV);
  char buf[8];
  std::size_t n = 0;
  CHECK(a.value()->read(buf, sizeof buf, n).error == ENODEV);
  CHECK_FALSE(fs.remove("/k"));
}

TEST_CASE("MemorySysfs: the write log keeps the order across files, bounded",
          "[firmware][sim][sysfs]") {
  MemorySysfs fs;
  fs.add_file("/a");
  fs.add_file("/b", FileHooks{[](std::string_view) { return EBUSY; }, {}, {}, true});
  fs.enable_write_log(3);
  auto a = fs.open("/a", true);
  auto b = fs.open("/b", true);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  REQUIRE(a.value()->write("1").ok());
  CHECK(b.value()->write("2").error == EBUSY);
  REQUIRE(a.value()->write("3").ok());
  REQUIRE(a.value()->write("4").ok());  // over capacity: dropped, counted
  const auto w = fs.writes();
  REQUIRE(w.size() == 3);
  CHECK(w[0].path == "/a");
  CHECK(w[0].text == "1");
  CHECK(w[1].path == "/b");
  CHECK(w[1].error == EBUSY);
  CHECK(w[2].text == "3");
  CHECK(fs.write_log_dropped() == 1);
  fs.clear_write_log();
  CHECK(fs.writes().empty());
}

}  // namespace test_memory_sysfs
