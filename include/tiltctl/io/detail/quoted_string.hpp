#pragma once
/// \file
/// One string quoting for the text formats the project writes: TOML basic strings and JSON
/// strings escape alike (quote and backslash with a backslash, control bytes and DEL as
/// \u00XX, other bytes — UTF-8 — as they are).
#include <cstdio>
#include <string>

namespace tiltctl::io::detail {

/// `s` in double quotes, escaped for TOML and JSON alike.
inline std::string quoted_string(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + '"';
}

}  // namespace tiltctl::io::detail
