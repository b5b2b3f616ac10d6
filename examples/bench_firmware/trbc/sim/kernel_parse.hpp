#pragma once
/// \file
/// The kernel's parsing of sysfs stores, modelled for the simulated bench: `kstrtou64`,
/// `kstrtos64` and `kstrtobool` (lib/kstrtox.c, lib/kstrtox.h rules). With base 0 the radix is
/// taken from the text: "0x"/"0X" followed by a hex digit is hex, any other leading '0' is
/// octal ("010" is 8, "08" is an error), else decimal. One '+' may lead (and '-' for the
/// signed form), a single trailing newline is allowed, nothing else. Run time: noexcept.
#include <cerrno>
#include <cstdint>
#include <string_view>

namespace trbc::sim {

/// kstrtou64(s, base, &out). \return 0, EINVAL (no digits, bad character, '-') or ERANGE.
inline int kstrtou64(std::string_view s, unsigned base, std::uint64_t& out) noexcept {
  if (!s.empty() && s.back() == '\n') s.remove_suffix(1);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (base == 0) {
    if (s.size() >= 3 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
      const char c = s[2];
      const bool hex = (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
      base = hex ? 16 : 8;
    } else if (!s.empty() && s[0] == '0') {
      base = 8;
    } else {
      base = 10;
    }
  }
  if (base == 16 && s.size() >= 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X'))
    s.remove_prefix(2);
  if (s.empty()) return EINVAL;
  std::uint64_t v = 0;
  for (const char c : s) {
    unsigned d;
    if (c >= '0' && c <= '9') {
      d = static_cast<unsigned>(c - '0');
    } else if (c >= 'a' && c <= 'f') {
      d = static_cast<unsigned>(c - 'a') + 10U;
    } else if (c >= 'A' && c <= 'F') {
      d = static_cast<unsigned>(c - 'A') + 10U;
    } else {
      return EINVAL;
    }
    if (d >= base) return EINVAL;
    if (v > (UINT64_MAX - d) / base) return ERANGE;
    v = v * base + d;
  }
  out = v;
  return 0;
}

/// kstrtos64(s, base, &out): an optional '-' then kstrtou64's rules. \return 0, EINVAL, ERANGE.
inline int kstrtos64(std::string_view s, unsigned base, std::int64_t& out) noexcept {
  bool neg = false;
  if (!s.empty() && s.front() == '-') {
    neg = true;
    s.remove_prefix(1);
    if (!s.empty() && s.front() == '+') return EINVAL;
  }
  std::uint64_t u = 0;
  const int err = kstrtou64(s, base, u);
  if (err != 0) return err;
  if (neg) {
    if (u > 0x8000000000000000ULL) return ERANGE;
    out = u == 0x8000000000000000ULL ? INT64_MIN : -static_cast<std::int64_t>(u);
  } else {
    if (u > static_cast<std::uint64_t>(INT64_MAX)) return ERANGE;
    out = static_cast<std::int64_t>(u);
  }
  return 0;
}

/// kstrtobool: "1", "y", "Y", "on" … true; "0", "n", "N", "off" … false (first characters
/// decide, as the kernel does). \return 0 or EINVAL.
inline int kstrtobool(std::string_view s, bool& out) noexcept {
  if (s.empty()) return EINVAL;
  switch (s[0]) {
    case 'y':
    case 'Y':
    case 't':
    case 'T':
    case '1':
      out = true;
      return 0;
    case 'n':
    case 'N':
    case 'f':
    case 'F':
    case '0':
      out = false;
      return 0;
    case 'o':
    case 'O':
      if (s.size() >= 2 && (s[1] == 'n' || s[1] == 'N')) {
        out = true;
        return 0;
      }
      if (s.size() >= 2 && (s[1] == 'f' || s[1] == 'F')) {
        out = false;
        return 0;
      }
      return EINVAL;
    default:
      return EINVAL;
  }
}

/// The text of a store without its single trailing newline (sysfs_streq-style matching).
inline std::string_view strip_newline(std::string_view s) noexcept {
  if (!s.empty() && s.back() == '\n') s.remove_suffix(1);
  return s;
}

}  // namespace trbc::sim
