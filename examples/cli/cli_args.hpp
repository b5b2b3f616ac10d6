#pragma once

// How the `tiltctl` tool reads number lists from its options (--tilt, --attitude, --wrench,
// --thrust): comma-separated, spaces around entries allowed, every entry a finite number in any
// C format. Shared by the subcommands so that they refuse the same inputs with the same words.

#include <cmath>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include <tiltctl/io/detail/text_reader.hpp>

namespace tiltctl_cli {

/// Parses `text`, the value of `option` (e.g. "--wrench"), into `values`. `expected` > 0 also
/// requires that many entries, and `what` names them in the message ("Mx,My,Mz,Fx,Fy,Fz").
/// \return "" or the one-line error: "--wrench: entry 3 \"x\" is not a finite number [N m]".
inline std::string parse_number_list(const std::string& option, std::string_view text,
                                     std::size_t expected, const std::string& what,
                                     const char* unit, std::vector<double>& values) {
  values.clear();
  std::string_view rest = text;
  while (true) {
    const std::size_t comma = rest.find(',');
    std::string_view item = rest.substr(0, comma);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
    double x = 0.0;
    if (tiltctl::io::detail::parse_number(item, x) != tiltctl::io::detail::NumberStatus::Ok ||
        !std::isfinite(x)) {
      return option + ": entry " + std::to_string(values.size() + 1) + " " +
             tiltctl::io::detail::quote(item) + " is not a finite number [" + unit + "]";
    }
    values.push_back(x);
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
  if (expected > 0 && values.size() != expected) {
    return option + ": expected " + std::to_string(expected) + " values (" + what + "), found " +
           std::to_string(values.size());
  }
  return {};
}

}  // namespace tiltctl_cli
