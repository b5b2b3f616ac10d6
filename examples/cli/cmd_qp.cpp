// `tiltctl qp FILE.qp [--json]`: reads a .qp file (format in API.md / docs/qp.md), solves it
// with tiltctl::qp::ActiveSetSolver and prints the result:
//   {"status": "Ok", "objective": f (incl. c0), "iterations": N, "x": [...], "solve_time_us": t}
// Exit 0 when the status is Ok, 1 on any other solver status, 2 on bad input.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <tiltctl/io/qp_file.hpp>
#include <tiltctl/qp.hpp>

#include "cli_output.hpp"
#include "commands.hpp"

namespace tiltctl_cli {
namespace {

struct QpOptions {
  std::string file;
  bool json = false;
  int max_iterations = 10000;
};

int run_qp(const QpOptions& opt) {
  const auto file = tiltctl::io::read_qp<double>(opt.file);
  if (!file.ok()) {
    std::fprintf(stderr, "tiltctl qp: %s\n", file.message());
    return kExitBadInput;
  }
  const auto& q = file.value();
  tiltctl::qp::ActiveSetSolver<double> solver;
  tiltctl::qp::ActiveSetSolver<double>::Settings settings;
  settings.max_iterations = opt.max_iterations;
  const tiltctl::Status setup = solver.setup(q.H, q.A, settings);
  tiltctl::Status status = setup;
  double solve_us = 0.0;
  if (setup == tiltctl::Status::InvalidArgument) {
    std::fprintf(stderr, "tiltctl qp: %s: section \"H\"/\"A\": the solver rejects the data (%s)\n",
                 opt.file.c_str(), tiltctl::to_string(setup));
    return kExitBadInput;
  }
  if (setup == tiltctl::Status::Ok) {
    const auto t0 = std::chrono::steady_clock::now();
    status = solver.solve(q.f, q.lb, q.ub, q.lbA, q.ubA);
    const auto t1 = std::chrono::steady_clock::now();
    solve_us = std::chrono::duration<double, std::micro>(t1 - t0).count();
  }
  const bool solved = setup == tiltctl::Status::Ok;
  const double objective = solved ? solver.objective() + q.c0 : std::nan("");
  const int iterations = solved ? solver.iterations() : 0;
  if (opt.json) {
    std::string out = "{\"status\": \"";
    out += tiltctl::to_string(status);
    out += "\", \"objective\": " +
           json_number(status == tiltctl::Status::Ok ? objective : std::nan(""));
    out += ", \"iterations\": " + std::to_string(iterations) + ", \"x\": [";
    for (Eigen::Index i = 0; solved && i < solver.x().size(); ++i) {
      if (i > 0) out += ", ";
      out += json_number(solver.x()(i));
    }
    out += "], \"solve_time_us\": " + json_number(solve_us) + "}\n";
    std::fputs(out.c_str(), stdout);
  } else {
    std::printf("status:      %s\n", tiltctl::to_string(status));
    if (status == tiltctl::Status::Ok) std::printf("objective:   %.17g\n", objective);
    std::printf("iterations:  %d\n", iterations);
    std::printf("solve time:  %.3f us\n", solve_us);
    if (solved) {
      std::printf("x:          ");
      for (Eigen::Index i = 0; i < solver.x().size(); ++i) std::printf(" %.17g", solver.x()(i));
      std::printf("\n");
    }
  }
  return status == tiltctl::Status::Ok ? kExitOk : kExitFailure;
}

}  // namespace

void add_qp_command(CLI::App& app, Runner& run) {
  auto opt = std::make_shared<QpOptions>();
  CLI::App* cmd =
      app.add_subcommand("qp", "Solve the QP of a .qp file with the dense dual active-set solver");
  cmd->add_option("file", opt->file, "the .qp file (format: docs/qp.md)")->required();
  cmd->add_flag("--json", opt->json, "print one JSON object on stdout");
  cmd->add_option("--max-iterations", opt->max_iterations, "iteration cap of the solver")
      ->check(CLI::NonNegativeNumber);
  cmd->callback([opt, &run] { run = [opt] { return run_qp(*opt); }; });
}

}  // namespace tiltctl_cli
