// tiltctl: the command-line front end of the library. Subcommands live in cmd_*.cpp and
// register themselves through commands.hpp.

#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include <tiltctl/version.hpp>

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
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line, like every other bad-input message of the tool.
    std::string what = e.what();
    for (char& c : what)
      if (c == '\n') c = ' ';
    std::fprintf(stderr, "tiltctl: %s (see --help)\n", what.c_str());
    return tiltctl_cli::kExitBadInput;
  }
  return run ? run() : tiltctl_cli::kExitBadInput;
}
