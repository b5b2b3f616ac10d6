#pragma once

// The subcommands of the `tiltctl` tool. Each one registers itself on the parent app and
// stores in `run` the function that executes it and returns the process exit code:
// 0 success, 1 solver/design failure, 2 bad input (one-line message on stderr naming the file,
// the line and the field).

#include <functional>

#include <CLI/CLI.hpp>

namespace tiltctl_cli {

/// Exit codes shared by every subcommand.
enum ExitCode : int { kExitOk = 0, kExitFailure = 1, kExitBadInput = 2 };

using Runner = std::function<int()>;

/// `tiltctl qp FILE [--json]`: solves a .qp, .qps sequence or standard QPS file (cmd_qp.cpp).
void add_qp_command(CLI::App& app, Runner& run);

/// `tiltctl vehicle FILE.toml [--json] [--tilt q1,...] [--attitude r,p,y] [--frame flu|frd]
/// [--plot out.png]`: effectiveness, rank and hover trim (at an attitude) of a vehicle file
/// (cmd_vehicle.cpp).
void add_vehicle_command(CLI::App& app, Runner& run);

/// `tiltctl allocate FILE.toml --wrench Mx,My,Mz,Fx,Fy,Fz [--tilt q1,...] [--thrust f1,...]
/// [--dt s] [--frame flu|frd] [--json]`: prioritised allocation of one wrench (cmd_allocate.cpp).
void add_allocate_command(CLI::App& app, Runner& run);

/// `tiltctl simulate FILE.toml [--json] [--out DIR]`: runs the closed-loop experiment of an
/// experiment file on the simulated bench; CSV, PNG plots and metrics (cmd_simulate.cpp).
void add_simulate_command(CLI::App& app, Runner& run);

/// `tiltctl sweep FILE.toml [--json] [--out DIR] [--threads N]`: the experiment rerun on the
/// robustness cases (plant variants); table, CSV and Markdown (cmd_simulate.cpp).
void add_sweep_command(CLI::App& app, Runner& run);

}  // namespace tiltctl_cli
