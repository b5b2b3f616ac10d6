#pragma once

/// \file
/// The pieces every tiltctl text reader shares (matrix files, `.qp`/`.qps`, ...): a cursor that
/// walks a text line by line and splits each line into located tokens, and number parsing
/// that is exact, locale-independent, never throws and reports precisely what was wrong.
///
/// Conventions all readers follow, so their messages look alike:
/// - `#` starts a comment that runs to the end of the line; blank lines carry no data;
/// - tokens are separated by spaces, tabs, `\r`, `\v` or `\f` (so CRLF files read as LF files);
/// - lines and columns are 1-based; a column counts bytes from the start of its line;
/// - messages are `source:line:column: what` for a token, `source:line: what` for a line and
///   `source: what` for the whole text, with the offending token quoted and escaped.
///
/// Files reach the readers through `read_text_file` (untrusted_file.hpp): regular files only,
/// within a size cap per kind of file.
///
/// Design-time code: it may allocate (error messages, token vectors).

#include <charconv>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <vector>

#include "tiltctl/core/result.hpp"
#include "tiltctl/io/detail/untrusted_file.hpp"  // read_text_file: every reader opens files there

namespace tiltctl::io::detail {

/// A whitespace-separated token and where it starts.
struct Token {
  std::string_view text;   ///< the token's bytes (a view into the text being read)
  std::size_t line = 0;    ///< 1-based line number
  std::size_t column = 0;  ///< 1-based byte column within the line
};

/// True for the bytes that separate tokens: space, `\t`, `\r`, `\v`, `\f` (not `\n`, which
/// ends a line).
constexpr bool is_separator(char c) noexcept {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

/// The part of `line` before the first `marker` (the whole line when there is none).
constexpr std::string_view strip_comment(std::string_view line, char marker = '#') noexcept {
  const std::size_t pos = line.find(marker);
  return pos == std::string_view::npos ? line : line.substr(0, pos);
}

/// Appends the tokens of `line` (line number `line_number`) to `out`. Columns are measured from
/// the start of `line`, so pass the full line, or a prefix of it such as `strip_comment(line)`.
inline void split_tokens(std::string_view line, std::size_t line_number, std::vector<Token>& out) {
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_separator(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_separator(line[i])) ++i;
    if (i > start) out.push_back(Token{line.substr(start, i - start), line_number, start + 1});
  }
}

/// Walks a text line by line, tracking line numbers. Lines end at `\n`; the text's last line
/// need not end with one. The cursor only views the text: keep the text alive while reading.
class LineCursor {
 public:
  /// A cursor before the first line of `text`.
  explicit LineCursor(std::string_view text) noexcept : text_(text) {}

  /// Moves to the next line and stores it in `line` (without its `\n`; a trailing `\r` is
  /// kept, it is a separator). Returns false, leaving `line` untouched, at the end of the text.
  bool next_line(std::string_view& line) noexcept {
    if (pos_ >= text_.size()) return false;
    const std::size_t end = text_.find('\n', pos_);
    const std::size_t stop = end == std::string_view::npos ? text_.size() : end;
    line = text_.substr(pos_, stop - pos_);
    pos_ = end == std::string_view::npos ? text_.size() : end + 1;
    ++line_;
    return true;
  }

  /// Moves to the next line that holds a token once its comment is removed, and replaces the
  /// contents of `tokens` with that line's tokens. Returns false (with `tokens` empty) at the
  /// end of the text. This is what a reader of "one record per line" formats calls.
  bool next_tokens(std::vector<Token>& tokens) {
    tokens.clear();
    std::string_view line;
    while (next_line(line)) {
      split_tokens(strip_comment(line), line_, tokens);
      if (!tokens.empty()) return true;
    }
    return false;
  }

  /// 1-based number of the line returned last (0 before the first call).
  std::size_t line_number() const noexcept { return line_; }

  /// True when every line has been returned.
  bool at_end() const noexcept { return pos_ >= text_.size(); }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t line_ = 0;
};

/// How parsing a token as a number went.
enum class NumberStatus {
  Ok,          ///< the whole token is a number, stored in the output
  NotANumber,  ///< the token is not (entirely) a number: "0.5x", "1e", "--1", ""
  OutOfRange,  ///< a number, but too large for the type ("1e999"), or so small that it would
               ///< round to zero ("1e-400"); subnormal values are fine
};

/// Parses the whole of `text` as a floating-point number, correctly rounded to `Scalar` (float,
/// double or long double) and independent of the C locale. Accepts what C's `strtod` accepts
/// except leading whitespace: an optional sign, decimal (`1`, `-2.5e-3`, `.5`, `5.`) and
/// hexadecimal (`0x1.8p3`) forms, `inf`, `infinity`, `nan` and `nan(...)`, case-insensitive.
/// `value` is written only on `NumberStatus::Ok`.
template <class Scalar>
NumberStatus parse_number(std::string_view text, Scalar& value) noexcept {
  static_assert(std::is_floating_point<Scalar>::value, "parse_number: floating-point types only");
  const char* first = text.data();
  const char* const last = text.data() + text.size();
  bool negative = false;
  if (first != last && (*first == '+' || *first == '-')) {
    negative = *first == '-';
    ++first;
  }
  // from_chars takes neither a sign nor a "0x" prefix; one sign was taken above, a second
  // ("+-1", "0x-1") is an error.
  std::chars_format fmt = std::chars_format::general;
  if (last - first > 2 && first[0] == '0' && (first[1] == 'x' || first[1] == 'X')) {
    first += 2;
    fmt = std::chars_format::hex;
    // from_chars would also take "inf"/"nan" here; "0xnan" is not a C number.
    const char c = *first;
    const bool hex_digit =
        (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F') || c == '.';
    if (!hex_digit) return NumberStatus::NotANumber;
  }
  if (first == last || *first == '+' || *first == '-') return NumberStatus::NotANumber;
  Scalar parsed{};
  const std::from_chars_result r = std::from_chars(first, last, parsed, fmt);
  if (r.ec == std::errc::result_out_of_range && r.ptr == last) return NumberStatus::OutOfRange;
  if (r.ec != std::errc() || r.ptr != last) return NumberStatus::NotANumber;
  value = negative ? -parsed : parsed;
  return NumberStatus::Ok;
}

/// Parses the whole of `text` as a decimal integer with an optional sign (for counts and
/// sizes in headers such as "n m"). `value` is written only on `NumberStatus::Ok`.
template <class Int>
NumberStatus parse_integer(std::string_view text, Int& value) noexcept {
  static_assert(std::is_integral<Int>::value, "parse_integer: integral types only");
  const char* first = text.data();
  const char* const last = text.data() + text.size();
  if (first != last && *first == '+') {
    ++first;  // from_chars takes '-' but not '+'; "+-1" stays an error
    if (first == last || *first == '-') return NumberStatus::NotANumber;
  }
  Int parsed{};
  const std::from_chars_result r = std::from_chars(first, last, parsed, 10);
  if (r.ec == std::errc::result_out_of_range && r.ptr == last) return NumberStatus::OutOfRange;
  if (r.ec != std::errc() || r.ptr != last) return NumberStatus::NotANumber;
  value = parsed;
  return NumberStatus::Ok;
}

/// The token in double quotes, safe to print: bytes outside printable ASCII and `"`/`\` are
/// escaped (`\xNN`), and a token longer than `max_length` bytes is cut with `...` (so binary
/// garbage cannot flood a message).
inline std::string quote(std::string_view token, std::size_t max_length = 40) {
  static constexpr char hex[] = "0123456789abcdef";
  std::string out = "\"";
  const std::size_t n = token.size() < max_length ? token.size() : max_length;
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(token[i]);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20 || c >= 0x7f) {
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 0xf];
    } else {
      out += static_cast<char>(c);
    }
  }
  if (n < token.size()) out += "...";
  out += '"';
  return out;
}

/// `source:line:column` of a token.
inline std::string location(const std::string& source, const Token& token) {
  return source + ':' + std::to_string(token.line) + ':' + std::to_string(token.column);
}

/// `source:line` of a line.
inline std::string location(const std::string& source, std::size_t line) {
  return source + ':' + std::to_string(line);
}

/// The name readers use for a scalar type in messages ("float", "double", "long double").
template <class Scalar>
constexpr const char* scalar_name() noexcept {
  if (std::is_same<Scalar, float>::value) return "float";
  if (std::is_same<Scalar, double>::value) return "double";
  if (std::is_same<Scalar, long double>::value) return "long double";
  return "integer";
}

/// The message for a token that failed `parse_number`/`parse_integer` with `status`:
/// `src:3:14: expected a number, found "0.5x"`, or
/// `src:3:14: number "1e999" is out of range for double`. `what` names what was expected
/// ("a number", "an integer", "the number of rows", ...).
template <class Scalar>
std::string number_error(const std::string& source, const Token& token, NumberStatus status,
                         const char* what = "a number") {
  if (status == NumberStatus::OutOfRange) {
    return location(source, token) + ": number " + quote(token.text) + " is out of range for " +
           scalar_name<Scalar>();
  }
  return location(source, token) + ": expected " + what + ", found " + quote(token.text);
}

/// Formats `value` so that `parse_number` gives back exactly the same bits (NaN: the same
/// sign; payloads are not kept), independent of the C locale: `%.17g` for double, `%.9g` for
/// float (max_digits10 significant digits), and `inf`, `-inf`, `nan`, `-nan`.
template <class Scalar>
void append_number(std::string& out, Scalar value) {
  static_assert(std::is_floating_point<Scalar>::value, "append_number: floating-point types only");
  if (value != value) {  // NaN: to_chars' spelling varies with the sign bit; make it explicit
    out += std::signbit(value) ? "-nan" : "nan";
    return;
  }
  char buf[64];
  const std::to_chars_result r =
      std::to_chars(buf, buf + sizeof buf, value, std::chars_format::general,
                    std::numeric_limits<Scalar>::max_digits10);
  out.append(buf, r.ptr);
}

}  // namespace tiltctl::io::detail
