#pragma once

/// \file
/// The one place where tiltctl's readers open a file (matrix files, `.qp`/`.qps`, vehicle and
/// experiment TOML, the bench firmware's configuration and gain files). Files are untrusted,
/// so before a byte is read:
/// - only regular files are read: a FIFO, a device (`/dev/zero`), a socket or a directory is
///   refused by its type, found with `stat` before opening and checked again with `fstat` on
///   the open descriptor (opened with `O_NONBLOCK`, so a FIFO without a writer cannot block);
/// - a file larger than its kind's cap is refused by its size, and at most cap + 1 bytes are
///   ever read (a file that grows while it is read is refused, not followed).
///
/// Messages name the file (control characters in the path escaped: a path can come from a
/// file, e.g. a gain file named in a configuration) and say why:
/// ```
/// fifo.toml: not a regular file (a FIFO); give a regular file
/// big.toml: 3.00 GiB (3221225472 bytes) is above the 1 MiB cap for vehicle files
/// gone.txt: cannot open file (No such file or directory)
/// ```
/// Design-time code: it allocates (the contents, messages).

#include <cerrno>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <string>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "tiltctl/core/result.hpp"
#include "tiltctl/io/detail/display_text.hpp"

namespace tiltctl::io {

/// What a reader accepts from a file: at most `max_bytes` bytes; `kind` names the files in
/// messages ("vehicle files").
struct FileLimit {
  std::size_t max_bytes;  ///< largest accepted size [bytes]
  const char* kind;       ///< plural noun for messages
};

/// Vehicle files (TOML): 1 MiB (a 1000-rotor vehicle takes about 300 kB).
inline constexpr FileLimit kVehicleFileLimit{std::size_t{1} << 20, "vehicle files"};
/// Experiment files (TOML): 1 MiB.
inline constexpr FileLimit kExperimentFileLimit{std::size_t{1} << 20, "experiment files"};
/// Matrix text files (`read_matrix`): 64 MiB (about 3 million entries at full precision).
inline constexpr FileLimit kMatrixFileLimit{std::size_t{64} << 20, "matrix files"};
/// QP files (`.qp`, `.qps`): 64 MiB.
inline constexpr FileLimit kQpFileLimit{std::size_t{64} << 20, "QP files"};
/// Any other text file read through `detail::read_text_file` without a limit: 64 MiB.
inline constexpr FileLimit kTextFileLimit{std::size_t{64} << 20, "text files"};

namespace detail {

/// `bytes` for messages: "512 bytes", "1 MiB", "3.00 GiB (3221225472 bytes)".
inline std::string format_size(unsigned long long bytes) {
  static const char* const units[] = {"KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  if (bytes < 1024) return std::to_string(bytes) + (bytes == 1 ? " byte" : " bytes");
  double v = static_cast<double>(bytes);
  int u = -1;
  while (v >= 1024.0 && u < 5) {
    v /= 1024.0;
    ++u;
  }
  char buf[64];
  const double whole = static_cast<double>(static_cast<unsigned long long>(v));
  if (v == whole) {
    std::snprintf(buf, sizeof buf, "%.0f %s", v, units[u]);
  } else {
    std::snprintf(buf, sizeof buf, "%.2f %s (%llu bytes)", v, units[u], bytes);
  }
  return buf;
}

/// The kind of a non-regular file in words ("a FIFO", "a directory", ...).
inline const char* file_type_name(mode_t mode) noexcept {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISLNK(mode)) return "a symbolic link";
  return "not a file";
}

/// "" when `st` is a regular file of at most `limit.max_bytes` bytes, else the message
/// (starting with `shown`, the escaped path).
inline std::string check_file_status(const std::string& shown, const struct stat& st,
                                     const FileLimit& limit) {
  if (!S_ISREG(st.st_mode)) {
    return shown + ": not a regular file (" + file_type_name(st.st_mode) + "); give a regular file";
  }
  const auto size = static_cast<unsigned long long>(st.st_size < 0 ? 0 : st.st_size);
  if (size > limit.max_bytes) {
    return shown + ": " + format_size(size) + " is above the " + format_size(limit.max_bytes) +
           " cap for " + limit.kind;
  }
  return {};
}

/// The whole contents of the regular file at `path`, at most `limit.max_bytes` bytes, read in
/// binary mode (so `\r` bytes reach the reader, which treats them as separators). Returns
/// within a system call or two for any path: FIFOs, devices and over-cap files are refused
/// before reading. Fails with `Status::InvalidArgument` and one of the messages of the file
/// comment, or `path: cannot read file (...)`.
inline Result<std::string> read_text_file(const std::string& path,
                                          const FileLimit& limit = kTextFileLimit) {
  using R = Result<std::string>;
  auto fail = [](const std::string& m) { return R::failure(Status::InvalidArgument, m); };
  const std::string shown = escape_unsafe(path);
  auto sys = [&shown](const char* what, int err) {
    return shown + ": cannot " + what + " file (" + std::strerror(err) + ")";
  };
  struct stat st {};
  // stat first: a device or FIFO is never opened (opening some devices has side effects).
  if (::stat(path.c_str(), &st) != 0) return fail(sys("open", errno));
  std::string bad = check_file_status(shown, st, limit);
  if (!bad.empty()) return fail(bad);
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) return fail(sys("open", errno));
  // fstat: the path may have been replaced between stat and open.
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    return fail(sys("read", err));
  }
  bad = check_file_status(shown, st, limit);
  if (!bad.empty()) {
    ::close(fd);
    return fail(bad);
  }
  std::string contents;
  const std::size_t cap = limit.max_bytes;
  contents.reserve(static_cast<std::size_t>(st.st_size) + 1);
  char buf[65536];
  for (;;) {
    // At most cap + 1 bytes in all: the extra byte tells a file that grew past the cap.
    const std::size_t room = cap + 1 - contents.size();
    const ssize_t n = ::read(fd, buf, room < sizeof buf ? room : sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      return fail(sys("read", err));
    }
    if (n == 0) break;
    contents.append(buf, static_cast<std::size_t>(n));
    if (contents.size() > cap) {
      ::close(fd);
      return fail(shown + ": more than " + format_size(cap) +
                  " (the file grew while it was read); the cap for " + limit.kind + " is " +
                  format_size(cap));
    }
  }
  ::close(fd);
  return contents;
}

}  // namespace detail
}  // namespace tiltctl::io
