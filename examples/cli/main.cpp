// tiltctl: the command-line front end of the library. Subcommands live in cmd_*.cpp and
// register themselves through commands.hpp.

#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include <tiltctl/version.hpp>

#include "common/parse_command_line.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"tiltctl: dynamics and control of tilt-rotor multicopters", "tiltctl"};
  app.set_version_flag("--version", std::string(tiltctl::version_string()));
  app.require_subcommand(1);
  tiltctl_cli::Runner run;
  tiltctl_cli::add_qp_command(app, run);
  tiltctl_cli::add_vehicle_command(app, run);
  tiltctl_cli::add_simulate_command(app, run);
  tiltctl_cli::add_sweep_command(app, run);
  if (const auto exit_code = tiltctl_examples::parse_command_line(app, argc, argv, "tiltctl",
                                                                    tiltctl_cli::kExitBadInput))
    return *exit_code;
  return run ? run() : tiltctl_cli::kExitBadInput;
}
