#pragma once

/// \file
/// Typed, located access to the nodes of a toml++ document, for the readers of tiltctl's TOML
/// files (vehicle files, ...). Every failure becomes one line that names the file, the line,
/// the column and the dotted key, e.g.
/// `quad.toml:7:8: key "rotor[2].position": expected an array of 3 numbers, found 2 entries`.
///
/// toml++ is configured here before it is included: without exceptions (the library throws
/// nothing), and then header-only, because a compiled toml++ (Debian's libtomlplusplus.so,
/// whose CMake target defines TOML_HEADER_ONLY=0 TOML_SHARED_LIB=1) is built with exceptions
/// and does not contain the exception-free entry points. When toml++ was included before this
/// header, its configuration is kept: with exceptions on, its parse error is caught here and
/// turned into a message, so no exception leaves tiltctl either way.
///
/// Design-time code: it may allocate.

#ifndef TOMLPLUSPLUS_H
#ifndef TOML_EXCEPTIONS
#define TOML_EXCEPTIONS 0
#endif
#if !TOML_EXCEPTIONS
#undef TOML_SHARED_LIB
#define TOML_SHARED_LIB 0
#undef TOML_HEADER_ONLY
#define TOML_HEADER_ONLY 1
#endif
// toml++ 3.3's own assertions abort on some malformed input (e.g. "[!a]" as a table header,
// found by fuzzing) where its parser then reports a proper error; bad files must give a
// message, never an abort.
#ifndef TOML_ASSERT
#define TOML_ASSERT(expr) static_cast<void>(0)
#endif
#endif
#include <toml++/toml.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include "tiltctl/core/result.hpp"
#include "tiltctl/io/detail/display_text.hpp"
#include "tiltctl/io/detail/text_reader.hpp"

namespace tiltctl::io::detail {

/// What kind of TOML value a node holds, in words ("a string", "an array", ...).
inline const char* toml_kind(const toml::node& n) noexcept {
  switch (n.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    default:
      return "nothing";
  }
}

/// The result of parsing TOML text: the root table, or the syntax error as one located line.
struct TomlDocument {
  toml::table root;   ///< valid when `error` is empty
  std::string error;  ///< `source:line:column: TOML syntax error: ...`, or ""
};

/// 1-based line and byte column of the first non-ASCII byte outside comments, one-line strings
/// and multi-line literal strings (line 0 when there is none). TOML allows none there except
/// inside multi-line basic strings, which tiltctl's files do not need; refusing them before
/// toml++ sees them avoids toml++ 3.3's unreachable code in its Unicode whitespace test
/// (undefined behaviour found by fuzzing). Where a string begins follows TOML's grammar, as
/// toml++ reads it up to its first error: a quote opens a string only where a key or a value
/// begins; a value that does not begin with a quote, `[` or `{` is a bare value (number, bool,
/// date) running to the next blank, `,`, `]`, `}` or `#`, and toml++ tests every byte of that
/// run as code (so `x = 13."é"` and `x = [1, 31='é']` are refused here).
inline std::pair<std::size_t, std::size_t> toml_stray_non_ascii(std::string_view text) noexcept {
  enum class In { Code, Comment, Basic, Literal, MultiLiteral, MultiBasic, BareValue };
  enum class Expect { Key, Value, Other };  // what a token starting here would be
  constexpr int kMaxDepth = 64;             // nested arrays / inline tables followed
  bool is_table[kMaxDepth] = {};            // per open container: inline table (else array)
  int depth = 0;
  In in = In::Code;
  Expect expect = Expect::Key;
  std::size_t line = 1, line_start = 0;
  const auto blank = [](char ch) { return ch == ' ' || ch == '\t' || ch == '\r'; };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      if (in == In::BareValue) in = In::Code, expect = Expect::Other;
      const bool multi_line = in == In::MultiLiteral || in == In::MultiBasic;
      if (!multi_line) in = In::Code;
      // A new line starts a key, unless an array value is still open (then it goes on).
      if (!multi_line && depth == 0) expect = Expect::Key;
      ++line;
      line_start = i + 1;
      continue;
    }
    const bool ascii = static_cast<unsigned char>(c) < 0x80;
    switch (in) {
      case In::BareValue:
        if (!ascii) return {line, i - line_start + 1};
        if (!(blank(c) || c == ',' || c == ']' || c == '}' || c == '#')) break;
        in = In::Code;
        expect = Expect::Other;
        [[fallthrough]];
      case In::Code: {
        if (!ascii) return {line, i - line_start + 1};
        if (blank(c)) break;
        if (c == '#') {
          in = In::Comment;
        } else if (c == '"' || c == '\'') {
          if (expect == Expect::Other) break;  // toml++ stops here with an error
          const bool triple = text.substr(i, 3) == (c == '"' ? "\"\"\"" : "\'\'\'");
          in = c == '"' ? (triple ? In::MultiBasic : In::Basic)
                        : (triple ? In::MultiLiteral : In::Literal);
          if (triple) i += 2;
        } else if ((c == ']' || c == '}') && depth > 0) {
          --depth;
          expect = Expect::Other;
        } else if (c == ',' && depth > 0) {
          expect = depth <= kMaxDepth && is_table[depth - 1] ? Expect::Key : Expect::Value;
        } else if (expect == Expect::Value && (c == '[' || c == '{')) {
          if (depth < kMaxDepth) is_table[depth] = c == '{';
          ++depth;
          if (c == '{') expect = Expect::Key;
        } else if (expect == Expect::Value) {
          in = In::BareValue;
        } else if (c == '=') {
          expect = expect == Expect::Key ? Expect::Value : Expect::Other;
        } else if (expect == Expect::Key && (c == '.' || c == '[')) {
          // dotted keys and table headers: a key part follows
        } else if (expect == Expect::Key &&
                   !((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                     c == '_' || c == '-')) {
          expect = Expect::Other;  // a header's `]`, or a syntax error
        }
        break;
      }
      case In::Comment:
        break;
      case In::Basic:
        if (c == '\\') {
          if (i + 1 < text.size() && text[i + 1] != '\n') ++i;  // an escape, not a line end
        } else if (c == '"') {
          in = In::Code;
          if (expect == Expect::Value) expect = Expect::Other;
        }
        break;
      case In::Literal:
        if (c == '\'') {
          in = In::Code;
          if (expect == Expect::Value) expect = Expect::Other;
        }
        break;
      case In::MultiLiteral:
        if (text.substr(i, 3) == "\'\'\'") {
          in = In::Code;
          expect = Expect::Other;
          i += 2;
        }
        break;
      case In::MultiBasic:
        if (!ascii) return {line, i - line_start + 1};
        if (c == '\\') {
          if (i + 1 < text.size() && text[i + 1] != '\n') ++i;  // an escape, not a line end
        } else if (text.substr(i, 3) == "\"\"\"") {
          in = In::Code;
          expect = Expect::Other;
          i += 2;
        }
        break;
    }
  }
  return {0, 0};
}

/// 1-based line and byte column of the first control character other than tab, CR and LF
/// (line 0 when there is none). TOML allows none anywhere, not even in comments and strings;
/// refusing them before toml++ sees them keeps its error paths away from the bytes that
/// follow (a NUL inside a string led toml++ 3.3 into undefined behaviour under fuzzing).
inline std::pair<std::size_t, std::size_t> toml_stray_control(std::string_view text) noexcept {
  std::size_t line = 1, line_start = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      ++line;
      line_start = i + 1;
    } else if ((c < 0x20 && c != '\t' && c != '\r') || c == 0x7f) {
      return {line, i - line_start + 1};
    }
  }
  return {0, 0};
}

/// Parses `text`; syntax errors become `source:line:column: TOML syntax error: <what>`.
inline TomlDocument parse_toml(std::string_view text, const std::string& source) {
  TomlDocument doc;
  const auto control = toml_stray_control(text);
  if (control.first != 0) {
    doc.error = source + ':' + std::to_string(control.first) + ':' +
                std::to_string(control.second) + ": TOML syntax error: control character";
    return doc;
  }
  const auto stray = toml_stray_non_ascii(text);
  if (stray.first != 0) {
    doc.error = source + ':' + std::to_string(stray.first) + ':' + std::to_string(stray.second) +
                ": TOML syntax error: non-ASCII character outside a comment or a one-line string";
    return doc;
  }
  auto describe = [&](const toml::parse_error& e) {
    const auto& b = e.source().begin;
    // toml++ may quote the bytes it saw; they reach a terminal.
    std::string what = escape_unsafe(e.description());
    return source + ':' + std::to_string(b.line == 0 ? 1 : b.line) + ':' +
           std::to_string(b.column == 0 ? 1 : b.column) + ": TOML syntax error: " + what;
  };
#if TOML_EXCEPTIONS
  try {
    doc.root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    doc.error = describe(e);
  }
#else
  toml::parse_result parsed = toml::parse(text, source);
  if (!parsed) {
    doc.error = describe(parsed.error());
  } else {
    doc.root = std::move(parsed).table();
  }
#endif
  return doc;
}

/// Reads typed fields out of TOML tables and remembers the first failure. Each accessor
/// returns false once something failed, so a reader can chain them and report only the
/// first problem (the one the user fixes first).
class TomlFieldReader {
 public:
  explicit TomlFieldReader(std::string source) : source_(std::move(source)) {}

  /// The first failure ("" while everything read fine).
  const std::string& error() const noexcept { return error_; }
  /// True while nothing failed.
  bool ok() const noexcept { return error_.empty(); }

  /// `source:line:column` of a region (line 1 when toml++ has no position for it).
  std::string where(const toml::source_region& r) const {
    const auto line = r.begin.line == 0 ? 1u : r.begin.line;
    std::string out = source_ + ':' + std::to_string(line);
    if (r.begin.column != 0) out += ':' + std::to_string(r.begin.column);
    return out;
  }

  /// Records `where: key "key": what` (only the first failure is kept); returns false. The key
  /// can come from the file, so it is quoted and escaped (`quote`, up to 200 bytes).
  bool fail(const toml::source_region& r, const std::string& key, const std::string& what) {
    if (error_.empty()) error_ = where(r) + ": key " + quote(key, 200) + ": " + what;
    return false;
  }

  /// Refuses keys of `table` that are not in `allowed` (typos must not be ignored silently).
  bool only_keys(const toml::table& table, const std::string& prefix,
                 std::initializer_list<std::string_view> allowed) {
    return only_keys_in(table, prefix, allowed);
  }

  /// The same for any range of `std::string_view` (an array, a vector: readers that extend
  /// another reader's list of keys).
  template <class Range>
  bool only_keys_in(const toml::table& table, const std::string& prefix, const Range& allowed) {
    for (auto&& [k, node] : table) {
      bool known = false;
      for (std::string_view a : allowed) known = known || k.str() == a;
      if (!known) {
        std::string list;
        for (std::string_view a : allowed) {
          if (!list.empty()) list += ", ";
          list += a;
        }
        (void)node;
        return fail(k.source(), join(prefix, k.str()),
                    "unknown key; the keys allowed here are " + list);
      }
    }
    return ok();
  }

  /// A number (TOML integer or float) as Scalar; `required` makes a missing key an error,
  /// otherwise `value` keeps its default. Non-finite values are refused.
  template <class Scalar>
  bool number(const toml::table& t, std::string_view name, const std::string& prefix, Scalar& value,
              bool required) {
    const toml::node* n = t.get(name);
    if (n == nullptr) return missing(t, prefix, name, required, "a number");
    return number_node(*n, join(prefix, name), value);
  }

  /// A TOML integer.
  bool integer(const toml::table& t, std::string_view name, const std::string& prefix,
               std::int64_t& value, bool required) {
    const toml::node* n = t.get(name);
    if (n == nullptr) return missing(t, prefix, name, required, "an integer");
    const auto* i = n->as_integer();
    if (i == nullptr) {
      return fail(n->source(), join(prefix, name),
                  std::string("expected an integer, found ") + toml_kind(*n));
    }
    value = i->get();
    return true;
  }

  /// A TOML string.
  bool string(const toml::table& t, std::string_view name, const std::string& prefix,
              std::string& value, bool required) {
    const toml::node* n = t.get(name);
    if (n == nullptr) return missing(t, prefix, name, required, "a string");
    const auto* s = n->as_string();
    if (s == nullptr) {
      return fail(n->source(), join(prefix, name),
                  std::string("expected a string, found ") + toml_kind(*n));
    }
    value = s->get();
    return true;
  }

  /// An array of exactly N numbers into `out[0..N)`.
  template <class Scalar, std::size_t N>
  bool numbers(const toml::table& t, std::string_view name, const std::string& prefix,
               Scalar (&out)[N], bool required) {
    const toml::node* n = t.get(name);
    if (n == nullptr) return missing(t, prefix, name, required, "an array of numbers");
    return numbers_node(*n, join(prefix, name), out);
  }

  /// The elements of `node` (an array of exactly N numbers) into `out`.
  template <class Scalar, std::size_t N>
  bool numbers_node(const toml::node& node, const std::string& key, Scalar (&out)[N]) {
    const toml::array* a = node.as_array();
    if (a == nullptr || a->size() != N) {
      return fail(node.source(), key,
                  "expected an array of " + std::to_string(N) + " numbers, found " +
                      (a == nullptr ? std::string(toml_kind(node))
                                    : std::to_string(a->size()) + " entries"));
    }
    for (std::size_t i = 0; i < N; ++i) {
      if (!number_node((*a)[i], key + '[' + std::to_string(i + 1) + ']', out[i])) return false;
    }
    return true;
  }

  /// One node as a finite number.
  template <class Scalar>
  bool number_node(const toml::node& n, const std::string& key, Scalar& value) {
    double v = 0.0;
    if (const auto* i = n.as_integer()) {
      v = static_cast<double>(i->get());
    } else if (const auto* f = n.as_floating_point()) {
      v = f->get();
    } else {
      return fail(n.source(), key, std::string("expected a number, found ") + toml_kind(n));
    }
    if (!std::isfinite(v)) return fail(n.source(), key, "must be finite");
    const auto s = static_cast<Scalar>(v);
    if (!std::isfinite(static_cast<double>(s))) {
      return fail(n.source(), key,
                  std::string("number is out of range for ") + scalar_name<Scalar>());
    }
    value = s;
    return true;
  }

  /// The dotted key of `name` inside `prefix` ("vehicle" + "mass" -> "vehicle.mass").
  static std::string join(const std::string& prefix, std::string_view name) {
    return prefix.empty() ? std::string(name) : prefix + '.' + std::string(name);
  }

 private:
  bool missing(const toml::table& t, const std::string& prefix, std::string_view name,
               bool required, const char* what) {
    if (!required) return true;
    return fail(t.source(), join(prefix, name),
                std::string("missing; give ") + what + " (required)");
  }

  std::string source_;
  std::string error_;
};

}  // namespace tiltctl::io::detail
