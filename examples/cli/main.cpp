// tiltctl: the command-line front end of the library. Subcommands live in cmd_*.cpp and
// register themselves through commands.hpp.

#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include <tiltctl/version.hpp>

#include "cli_output.hpp"
#include "common/parse_command_line.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"tiltctl: dynamics and control of tilt-rotor multicopters", "tiltctl"};
  app.set_version_flag("--version", std::string(tiltctl::version_string()));
  app.require_subcommand(1);
  tiltctl_cli::Runner run;
  tiltctl_cli::add_qp_command(app, run);
  tiltctl_cli::add_vehicle_command(app, run);
  tiltctl_cli::add_allocate_command(app, run);
  tiltctl_cli::add_simulate_command(app, run);
  tiltctl_cli::add_sweep_command(app, run);
  // The first word that is not an option names the subcommand: an unknown one is named back
  // (CLI11 would only say that an argument was not expected).
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word.empty() || word[0] == '-') continue;
    bool known = false;
    std::string names;
    const auto subs = app.get_subcommands({});
    for (std::size_t k = 0; k < subs.size(); ++k) {
      known = known || subs[k]->check_name(word);
      names += (k == 0 ? "" : k + 1 == subs.size() ? " or " : ", ") + subs[k]->get_name();
    }
    if (!known) {
      std::fprintf(stderr, "tiltctl: unknown subcommand %s; give %s (see --help)\n",
                   tiltctl_cli::json_string(word).c_str(), names.c_str());
      return tiltctl_cli::kExitBadInput;
    }
    break;
  }
  if (const auto exit_code = tiltctl_examples::parse_command_line(app, argc, argv, "tiltctl",
                                                                    tiltctl_cli::kExitBadInput))
    return *exit_code;
  return run ? run() : tiltctl_cli::kExitBadInput;
}
