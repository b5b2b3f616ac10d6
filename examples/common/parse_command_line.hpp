#pragma once
// The command-line parsing of the project's programs (tiltctl, trbc-bench): CLI11's help and
// version requests print and exit 0; a parse error becomes one line on stderr,
// "<program>: <what> (see --help)", and the programs' bad-input exit code.
#include <cstdio>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace tiltctl_examples {

/// Parses argv into `app`. \return nothing when the program should go on, otherwise the exit
/// code to return from main (0 after --help/--version, `bad_input_code` after an error).
inline std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv,
                                             const char* program, int bad_input_code) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string what = e.what();  // one line, like every other bad-input message
    for (char& c : what)
      if (c == '\n') c = ' ';
    std::fprintf(stderr, "%s: %s (see --help)\n", program, what.c_str());
    return bad_input_code;
  }
  return std::nullopt;
}

}  // namespace tiltctl_examples
