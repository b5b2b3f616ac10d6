#pragma once

// How the `tiltctl` tool writes its outputs: JSON numbers and strings, CSV fields, files, and
// PNG plots through gnuplot. Shared by every subcommand (cmd_*.cpp), so that they all print the
// same JSON, quote the same way and report a failed plot the same way.

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>

#include <unistd.h>

#include <tiltctl/io/detail/display_text.hpp>
#include <tiltctl/io/detail/quoted_string.hpp>

namespace tiltctl_cli {

/// %.17g, or null for a non-finite value (JSON has no inf/nan). -0 stays "-0".
inline std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

/// A JSON string: quotes and backslashes escaped, control bytes and DEL (0x7f) as \u00XX;
/// other bytes (UTF-8) as they are — the same escaping as TOML's basic strings.
inline std::string json_string(const std::string& s) { return tiltctl::io::detail::quoted_string(s); }

/// `s` between two `quote` characters, each `quote` inside doubled (the quoting of CSV and of
/// gnuplot single-quoted strings).
inline std::string quote_doubling(const std::string& s, char quote) {
  std::string out(1, quote);
  for (const char c : s) {
    out += c;
    if (c == quote) out += quote;
  }
  return out + quote;
}

/// A CSV field, quoted when it holds a comma, a quote or a line break (RFC 4180).
inline std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  return quote_doubling(s, '"');
}

/// `s` as a gnuplot single-quoted string ('' stands for '), its unsafe characters escaped
/// first (io/detail/display_text.hpp): a line break would end the string and run the rest of
/// the line as gnuplot commands (`system(...)`). The readers already refuse names with them;
/// this keeps every other string (paths, titles) from doing so too.
inline std::string gnuplot_quote(const std::string& s) {
  return quote_doubling(tiltctl::io::detail::escape_unsafe(s), '\'');
}

/// `s` safe to print on the terminal (unsafe characters escaped, as in gnuplot_quote).
inline std::string printable(const std::string& s) { return tiltctl::io::detail::escape_unsafe(s); }

/// `s` in single quotes for /bin/sh.
inline std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (const char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

/// Writes `text` to `path`; "" or the error ("PATH: cannot write (reason)").
inline std::string write_file(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return path + ": cannot write (" + std::strerror(errno) + ")";
  const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const bool closed = std::fclose(f) == 0;
  if (!written || !closed) return path + ": cannot write (" + std::strerror(errno) + ")";
  return {};
}

/// True when gnuplot is on PATH.
inline bool have_gnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

/// Writes a gnuplot script to a temporary file and runs gnuplot on it, which must write the PNG
/// `png`: first `cairo_script` (pngcairo terminal), then, if that fails, `gd_script` (the libgd
/// png terminal). "" or the error (the first line gnuplot printed). Check have_gnuplot() first.
inline std::string run_gnuplot(const std::string& cairo_script, const std::string& gd_script,
                               const std::string& png) {
  const char* tmpdir = std::getenv("TMPDIR");
  std::string path =
      std::string(tmpdir != nullptr && *tmpdir != '\0' ? tmpdir : "/tmp") + "/tiltctl_plot_XXXXXX";
  const int fd = ::mkstemp(&path[0]);
  if (fd < 0) return std::string("cannot create a temporary file (") + std::strerror(errno) + ")";
  ::close(fd);
  std::string last_error;
  for (const std::string* script : {&cairo_script, &gd_script}) {
    const std::string werr = write_file(path, *script);
    if (!werr.empty()) {
      last_error = werr;
      break;
    }
    std::remove(png.c_str());
    const std::string cmd = "gnuplot " + shell_quote(path) + " 2>&1";
    std::FILE* p = ::popen(cmd.c_str(), "r");
    if (p == nullptr) {
      last_error = "cannot run gnuplot";
      break;
    }
    std::string output;
    char buf[512];
    while (std::fgets(buf, sizeof buf, p) != nullptr) output += buf;
    const int rc = ::pclose(p);
    std::error_code ec;
    const auto size = std::filesystem::file_size(png, ec);
    if (rc == 0 && !ec && size > 0) {
      last_error.clear();
      break;
    }
    const std::size_t nl = output.find_first_of("\r\n");
    last_error = "gnuplot failed to write " + png + " (" +
                 (output.empty() ? std::string("no output") : output.substr(0, nl)) + ")";
  }
  std::remove(path.c_str());
  return last_error;
}

}  // namespace tiltctl_cli
