#pragma once
/// \file
/// The text of sysfs attributes, as the drivers write and read it: plain decimal (the kernel
/// parses base 0, so a leading zero would mean octal: never pad), one number per read with a
/// trailing newline. Run-time helpers are noexcept and allocation-free; `read_text` and
/// `open_attribute` are design time (messages name the file).
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>

#include <tiltctl/core/result.hpp>

#include "trbc/hal/sysfs.hpp"

namespace trbc::drivers {

/// Decimal text of `v` into `buf` (no padding, no sign, no newline); returns the length (0
/// only if `cap` is too small: 20 digits fit in 21). Run time.
inline std::size_t format_u64(std::uint64_t v, char* buf, std::size_t cap) noexcept {
  const auto r = std::to_chars(buf, buf + cap, v);
  if (r.ec != std::errc()) return 0;
  return static_cast<std::size_t>(r.ptr - buf);
}

/// Decimal text of `v` (with '-' when negative). Run time.
inline std::size_t format_i64(std::int64_t v, char* buf, std::size_t cap) noexcept {
  const auto r = std::to_chars(buf, buf + cap, v);
  if (r.ec != std::errc()) return 0;
  return static_cast<std::size_t>(r.ptr - buf);
}

/// The text without trailing whitespace ('\n' of a sysfs read). Run time.
inline std::string_view trim_end(std::string_view s) noexcept {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\t' ||
                        s.back() == '\r' || s.back() == '\0')) {
    s.remove_suffix(1);
  }
  return s;
}

/// Parses an unsigned decimal (what the kernel prints with %u/%llu), trailing newline allowed.
/// \return false for empty text, other characters, or overflow. Run time.
inline bool parse_u64(std::string_view s, std::uint64_t& out) noexcept {
  s = trim_end(s);
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out, 10);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

/// Parses a signed decimal (%d), trailing newline allowed. Run time.
inline bool parse_i64(std::string_view s, std::int64_t& out) noexcept {
  s = trim_end(s);
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out, 10);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

/// Writes `v` as plain decimal. Run time. \param what names the attribute for the IoStatus.
inline hal::IoStatus write_u64(hal::Attribute& a, std::uint64_t v, const char* what) noexcept {
  char buf[24];
  const std::size_t n = format_u64(v, buf, sizeof buf);
  const hal::IoStatus s = a.write(std::string_view(buf, n));
  return s.ok() ? s : hal::IoStatus::failure(s.error, what);
}

/// "dir/name" (dir without a trailing '/').
inline std::string join_path(const std::string& dir, const std::string& name) {
  return dir + "/" + name;
}

/// Opens an attribute; the failure message names the path (the backend's message).
inline tiltctl::Result<std::unique_ptr<hal::Attribute>> open_attribute(hal::Sysfs& sysfs,
                                                                       const std::string& path,
                                                                       bool writable) {
  if (!sysfs.exists(path)) {
    return tiltctl::Result<std::unique_ptr<hal::Attribute>>::failure(
        tiltctl::Status::InvalidArgument, sysfs.describe(path) + ": No such file or directory");
  }
  return sysfs.open(path, writable);
}

/// The whole text of an attribute, without the trailing newline. Design time.
inline tiltctl::Result<std::string> read_text(hal::Sysfs& sysfs, const std::string& path) {
  auto a = open_attribute(sysfs, path, false);
  if (!a.ok()) return tiltctl::detail::forward_failure<std::string>(a);
  char buf[256];
  std::size_t n = 0;
  const hal::IoStatus s = a.value()->read(buf, sizeof buf, n);
  if (!s.ok()) {
    return tiltctl::Result<std::string>::failure(
        tiltctl::Status::InvalidArgument,
        sysfs.describe(path) + ": read failed: " + std::strerror(s.error));
  }
  return std::string(trim_end(std::string_view(buf, n)));
}

/// The message of a failed run-time write during set-up: "<path>: write "<text>": <errno>".
inline std::string write_error(const hal::Sysfs& sysfs, const std::string& path,
                               std::string_view text, int err) {
  return sysfs.describe(path) + ": write \"" + std::string(text) + "\": " + std::strerror(err);
}

}  // namespace trbc::drivers
