#pragma once

/// \file
/// Text from files that reaches a terminal or a gnuplot script: the rule that names and
/// descriptions read from files must follow, and the escaping of file content that messages
/// echo. Both rest on one classification of characters (`is_unsafe_code_point`):
/// - C0 controls U+0000–U+001F (line breaks, tab, ESC), DEL U+007F and C1 controls
///   U+0080–U+009F: a terminal acts on them (ESC and CSI start escape sequences, CR overwrites
///   the line), and a line break ends a gnuplot command, so that the rest of a name would run
///   as gnuplot code (`system(...)`);
/// - the line and paragraph separators U+2028, U+2029 and the bidirectional controls
///   U+202A–U+202E, U+2066–U+2069, which change how the text around them is displayed;
/// - bytes that are not well-formed UTF-8.
///
/// Design-time code: it allocates (messages).

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace tiltctl::io::detail {

/// Longest name or description accepted from a file [bytes].
inline constexpr std::size_t kMaxDisplayTextBytes = 500;

/// True for the code points listed in the file comment.
constexpr bool is_unsafe_code_point(std::uint32_t c) noexcept {
  return c < 0x20 || (c >= 0x7f && c <= 0x9f) || c == 0x2028 || c == 0x2029 ||
         (c >= 0x202a && c <= 0x202e) || (c >= 0x2066 && c <= 0x2069);
}

/// Decodes the UTF-8 sequence starting at `s[i]`: its code point in `cp` and its length in
/// bytes (0 when it is not well-formed: a stray continuation byte, a truncated or overlong
/// sequence, a surrogate, or above U+10FFFF).
inline std::size_t decode_utf8(std::string_view s, std::size_t i, std::uint32_t& cp) noexcept {
  const auto b0 = static_cast<unsigned char>(s[i]);
  if (b0 < 0x80) {
    cp = b0;
    return 1;
  }
  std::size_t n = 0;
  std::uint32_t min = 0;
  if ((b0 & 0xe0) == 0xc0) {
    n = 2, cp = b0 & 0x1fu, min = 0x80;
  } else if ((b0 & 0xf0) == 0xe0) {
    n = 3, cp = b0 & 0x0fu, min = 0x800;
  } else if ((b0 & 0xf8) == 0xf0) {
    n = 4, cp = b0 & 0x07u, min = 0x10000;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    const auto b = static_cast<unsigned char>(s[i + k]);
    if ((b & 0xc0) != 0x80) return 0;
    cp = (cp << 6) | (b & 0x3fu);
  }
  if (cp < min || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return 0;
  return n;
}

/// `s` with every unsafe character escaped, safe to print on a terminal: C0 controls and DEL
/// as `\xNN`, other unsafe code points as `\uXXXX`, each byte of malformed UTF-8 as `\xNN`;
/// everything else (printable ASCII, other UTF-8) as it is. Messages pass file content
/// (keys, paths named in files, parser descriptions) through it.
inline std::string escape_unsafe(std::string_view s) {
  static constexpr char hex[] = "0123456789abcdef";
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size();) {
    std::uint32_t cp = 0;
    const std::size_t n = decode_utf8(s, i, cp);
    if (n == 0 || (n == 1 && is_unsafe_code_point(cp))) {
      const auto b = static_cast<unsigned char>(s[i]);
      out += "\\x";
      out += hex[b >> 4];
      out += hex[b & 0xf];
      i += 1;
    } else if (is_unsafe_code_point(cp)) {
      out += "\\u";
      for (int shift = 12; shift >= 0; shift -= 4) out += hex[(cp >> shift) & 0xf];
      i += n;
    } else {
      out.append(s.substr(i, n));
      i += n;
    }
  }
  return out;
}

/// The rule for names and descriptions read from files (a vehicle's `name`, an experiment's
/// `description`): one line of at most kMaxDisplayTextBytes bytes of well-formed UTF-8 with
/// no unsafe character. Returns "" when `s` follows it, else what is wrong ("has a line break
/// (\x0a) at byte 3; give one line of printable text, at most 500 bytes").
inline std::string display_text_problem(std::string_view s) {
  const std::string give = "; give one line of printable text, at most " +
                           std::to_string(kMaxDisplayTextBytes) + " bytes";
  if (s.size() > kMaxDisplayTextBytes) {
    return "is " + std::to_string(s.size()) + " bytes long" + give;
  }
  for (std::size_t i = 0; i < s.size();) {
    std::uint32_t cp = 0;
    const std::size_t n = decode_utf8(s, i, cp);
    const std::string at = " at byte " + std::to_string(i + 1);
    if (n == 0) return "is not valid UTF-8" + at + give;
    if (is_unsafe_code_point(cp)) {
      const char* what = cp == '\n' || cp == '\r' || cp == 0x2028 || cp == 0x2029
                             ? "a line break"
                             : (cp >= 0x202a ? "a bidirectional control" : "a control character");
      return std::string("has ") + what + " (" + escape_unsafe(s.substr(i, n)) + ")" + at + give;
    }
    i += n;
  }
  return {};
}

}  // namespace tiltctl::io::detail
