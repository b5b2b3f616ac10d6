#pragma once
/// \file
/// The sysfs seam. Every driver of a sysfs device (PWM, eQEP) is written against `Sysfs` and
/// `Attribute`, never against the file system: the Linux backend maps absolute paths ("/sys/…")
/// under a root prefix ("/" on the board, a temporary tree in tests), and the simulated bench
/// serves the same paths from memory with the kernel's parsing rules. So the text a driver
/// writes on the board is exactly the text the simulation parses.
#include <cstddef>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <tiltctl/core/result.hpp>

#include "trbc/hal/io_status.hpp"

namespace trbc::hal {

/// One open sysfs attribute file. Kept open for the run; the hot path only calls read/write.
class Attribute {
 public:
  virtual ~Attribute() = default;
  /// Replaces the whole value, as a sysfs store does (offset 0, no stale trailing bytes).
  /// noexcept, no allocation. EINVAL etc. come back as the kernel would return them.
  virtual IoStatus write(std::string_view text) noexcept = 0;
  /// Reads the whole value (offset 0) into `buf`, NUL-terminated; at most `cap - 1` bytes.
  /// `len` receives the number of bytes read. noexcept, no allocation.
  virtual IoStatus read(char* buf, std::size_t cap, std::size_t& len) noexcept = 0;
};

/// A tree of sysfs (and /dev) paths. Design-time calls (discovery, open) may allocate and
/// report errors as `Result`; paths are absolute as on the board ("/sys/class/pwm").
class Sysfs {
 public:
  virtual ~Sysfs() = default;
  /// True when the path (file, directory or symlink) exists.
  virtual bool exists(const std::string& path) const = 0;
  /// The entry names of a directory, sorted; empty when it does not exist.
  virtual std::vector<std::string> list(const std::string& dir) const = 0;
  /// The target of a symlink, as readlink(2) gives it; a failure names the path.
  virtual tiltctl::Result<std::string> read_link(const std::string& path) const = 0;
  /// Opens an attribute for reading, or reading and writing; a failure names the full path
  /// and the reason ("…/pwm0/period: No such file or directory").
  virtual tiltctl::Result<std::unique_ptr<Attribute>> open(const std::string& path,
                                                           bool writable) = 0;
  /// The path as the user finds it (the root prefix applied), for messages.
  virtual std::string describe(const std::string& path) const = 0;
};

}  // namespace trbc::hal
