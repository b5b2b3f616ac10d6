// io/detail/untrusted_file.hpp and io/detail/display_text.hpp: only regular files within the
// cap are read, refused quickly by type or size; the text rule and the escaping of messages.

#include <catch2/catch.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <sys/stat.h>
#include <unistd.h>

#include <tiltctl/io/detail/display_text.hpp>
#include <tiltctl/io/detail/untrusted_file.hpp>
#include <tiltctl/io/matrix_io.hpp>
#include <tiltctl/io/qp_file.hpp>

namespace {

namespace fs = std::filesystem;
namespace d = tiltctl::io::detail;

struct UntrustedDir {
  fs::path path;
  UntrustedDir() {
    std::string tmpl = (fs::temp_directory_path() / "tiltctl_untrusted_XXXXXX").string();
    REQUIRE(::mkdtemp(&tmpl[0]) != nullptr);
    path = tmpl;
  }
  ~UntrustedDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const char* name) const { return (path / name).string(); }
  UntrustedDir(const UntrustedDir&) = delete;
  UntrustedDir& operator=(const UntrustedDir&) = delete;
};

std::string untrusted_message(const tiltctl::Result<std::string>& r) {
  CHECK(r.status() == tiltctl::Status::InvalidArgument);
  return r.ok() ? std::string() : std::string(r.message());
}

}  // namespace

TEST_CASE("read_text_file: regular files are read whole, byte for byte", "[io][untrusted_file]") {
  UntrustedDir dir;
  const std::string path = dir.file("a.txt");
  const std::string bytes("1 2\r\n\0x\xff\n", 9);
  std::ofstream(path, std::ios::binary) << bytes;
  const auto r = d::read_text_file(path);
  REQUIRE(r.ok());
  CHECK(r.value() == bytes);
  // Exactly at the cap is fine, one byte more is not.
  CHECK(d::read_text_file(path, tiltctl::io::FileLimit{9, "test files"}).ok());
  CHECK(untrusted_message(d::read_text_file(path, tiltctl::io::FileLimit{8, "test files"})) ==
        path + ": 9 bytes is above the 8 bytes cap for test files");
  // A symbolic link to a regular file is read as the file.
  const std::string link = dir.file("link.txt");
  REQUIRE(::symlink(path.c_str(), link.c_str()) == 0);
  CHECK(d::read_text_file(link).value() == bytes);
  // An empty file is empty text.
  std::ofstream(dir.file("empty.txt")) << "";
  CHECK(d::read_text_file(dir.file("empty.txt")).value().empty());
}

TEST_CASE("read_text_file: FIFOs, devices, directories and large files are refused at once",
          "[io][untrusted_file]") {
  UntrustedDir dir;
  const std::string fifo = dir.file("fifo");
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  const std::string big = dir.file("big.txt");
  std::ofstream(big) << "";
  REQUIRE(::truncate(big.c_str(), (static_cast<off_t>(64) << 20) + 1) == 0);  // sparse
  const std::string to_zero = dir.file("zero_link");
  REQUIRE(::symlink("/dev/zero", to_zero.c_str()) == 0);
  const auto t0 = std::chrono::steady_clock::now();
  // Without O_NONBLOCK and the type check, the FIFO would block for ever and /dev/zero would
  // fill memory.
  CHECK(untrusted_message(d::read_text_file(fifo)) ==
        fifo + ": not a regular file (a FIFO); give a regular file");
  CHECK(untrusted_message(d::read_text_file("/dev/zero")) ==
        "/dev/zero: not a regular file (a character device); give a regular file");
  CHECK(untrusted_message(d::read_text_file(to_zero)) ==
        to_zero + ": not a regular file (a character device); give a regular file");
  CHECK(untrusted_message(d::read_text_file(dir.path.string())) ==
        dir.path.string() + ": not a regular file (a directory); give a regular file");
  CHECK(untrusted_message(d::read_text_file(big)) ==
        big + ": 64.00 MiB (67108865 bytes) is above the 64 MiB cap for text files");
  CHECK(untrusted_message(d::read_text_file(dir.file("none"))) ==
        dir.file("none") + ": cannot open file (No such file or directory)");
  // Every reader passes its own cap.
  const auto m = tiltctl::io::read_matrix(big);
  CHECK(std::string(m.message()) ==
        big + ": 64.00 MiB (67108865 bytes) is above the 64 MiB cap for matrix files");
  const auto q = tiltctl::io::read_qp(big);
  CHECK(std::string(q.message()) ==
        big + ": 64.00 MiB (67108865 bytes) is above the 64 MiB cap for QP files");
  const auto s = tiltctl::io::read_qps(fifo);
  CHECK(std::string(s.message()) == fifo + ": not a regular file (a FIFO); give a regular file");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  CHECK(seconds < 1.0);
}

TEST_CASE("read_text_file: a path with control characters is escaped in messages",
          "[io][untrusted_file]") {
  const auto r = d::read_text_file("/nonexistent/\x1b[31mred\r.txt");
  CHECK(untrusted_message(r) ==
        "/nonexistent/\\x1b[31mred\\x0d.txt: cannot open file (No such file or directory)");
}

TEST_CASE("format_size", "[io][untrusted_file]") {
  CHECK(d::format_size(0) == "0 bytes");
  CHECK(d::format_size(1) == "1 byte");
  CHECK(d::format_size(1023) == "1023 bytes");
  CHECK(d::format_size(1024) == "1 KiB");
  CHECK(d::format_size(std::size_t{1} << 20) == "1 MiB");
  CHECK(d::format_size(1536) == "1.50 KiB (1536 bytes)");
  CHECK(d::format_size(3ull << 30) == "3 GiB");
}

TEST_CASE("display text: the rule for names and the escaping of messages", "[io][display_text]") {
  CHECK(d::display_text_problem("").empty());
  CHECK(d::display_text_problem("thesis bi-copter, \xc2\xa7" "8.5 (\xce\xb8)").empty());
  CHECK(d::display_text_problem(std::string(500, 'x')).empty());
  CHECK(d::display_text_problem(std::string(501, 'x')) ==
        "is 501 bytes long; give one line of printable text, at most 500 bytes");
  const auto starts = [](const std::string& text, const char* prefix) {
    INFO(text);
    return text.rfind(prefix, 0) == 0;
  };
  CHECK(starts(d::display_text_problem("a\nb"), "has a line break (\\x0a) at byte 2;"));
  CHECK(starts(d::display_text_problem("a\tb"), "has a control character (\\x09) at byte 2;"));
  CHECK(starts(d::display_text_problem("a\x7f"), "has a control character (\\x7f) at byte 2;"));
  CHECK(starts(d::display_text_problem("a\xc2\x9b" "2J"), "has a control character (\\u009b)"));
  CHECK(starts(d::display_text_problem("a\xe2\x80\xae"), "has a bidirectional control (\\u202e)"));
  CHECK(starts(d::display_text_problem("a\xe2\x81\xa6"), "has a bidirectional control (\\u2066)"));
  CHECK(starts(d::display_text_problem("a\xe2\x80\xa9"), "has a line break (\\u2029)"));
  // Malformed UTF-8: stray continuation, truncated, overlong, surrogate, above U+10FFFF.
  for (const char* bad : {"a\x80", "a\xc3", "a\xc0\xaf", "a\xed\xa0\x80", "a\xf4\x90\x80\x80"}) {
    INFO(bad);
    CHECK(starts(d::display_text_problem(bad), "is not valid UTF-8 at byte 2;"));
  }
  // escape_unsafe: printable ASCII and UTF-8 letters stay; the rest is escaped.
  CHECK(d::escape_unsafe("plain \"text\" \xc3\xa9") == "plain \"text\" \xc3\xa9");
  CHECK(d::escape_unsafe("\x1b[2J\r\n\x7f") == "\\x1b[2J\\x0d\\x0a\\x7f");
  CHECK(d::escape_unsafe("\xc2\x9b\xe2\x80\xae") == "\\u009b\\u202e");
  CHECK(d::escape_unsafe("\xff\xc3") == "\\xff\\xc3");
  CHECK(d::escape_unsafe(std::string("a\0b", 3)) == "a\\x00b");
}
