// `tiltctl qp FILE [--json] [--max-iterations N]`: reads a QP file in any of the three formats
// of docs/qp-files.md — told apart by content, not by extension — and solves it with
// tiltctl::qp::ActiveSetSolver:
//   - a `.qp` problem ("n m" first) or a standard QPS file (NAME, ROWS or a `*` comment
//     first): one QP; prints
//     {"status": "Ok", "objective": f (incl. c0), "iterations": N, "x": [...], "solve_time_us": t}
//   - a `.qps` sequence ("n m K" first): the K QPs in order, warm-started as in MPC; prints
//     {"problems": K, "status": {"Ok": K}, "iterations": {"min", "mean", "max"},
//      "solve_time_us": {"median", "p99", "max"}}
// Exit 0 when every QP is solved (status Ok), 1 on any other solver status, 2 on bad input
// (docs/exit-codes.md).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <tiltctl/io/detail/text_reader.hpp>
#include <tiltctl/io/mps_qp_file.hpp>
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

enum class QpFileKind { Problem, Sequence, StandardQps, Unknown };

/// The format of a QP file from its first line holding data: a standard QPS file starts with
/// a `*` comment or a section name (NAME, ROWS); a `.qp` with "n m"; a sequence with "n m K"
/// (`#` comments and blank lines before it are skipped). `line` is set to that line (0: the
/// text holds no data).
QpFileKind detect_kind(std::string_view text, std::size_t& line) {
  tiltctl::io::detail::LineCursor cursor(text);
  std::string_view l;
  std::vector<tiltctl::io::detail::Token> tokens;
  while (cursor.next_line(l)) {
    tokens.clear();
    tiltctl::io::detail::split_tokens(tiltctl::io::detail::strip_comment(l), cursor.line_number(),
                                      tokens);
    if (tokens.empty() && (l.empty() || l[0] != '*')) continue;
    line = cursor.line_number();
    if (l[0] == '*') return QpFileKind::StandardQps;
    if (tokens[0].text == "NAME" || tokens[0].text == "ROWS") return QpFileKind::StandardQps;
    if (tokens.size() == 2) return QpFileKind::Problem;
    if (tokens.size() == 3) return QpFileKind::Sequence;
    return QpFileKind::Unknown;
  }
  return QpFileKind::Unknown;
}

int bad_input(const std::string& message) {
  std::fprintf(stderr, "tiltctl qp: %s\n", message.c_str());
  return kExitBadInput;
}

/// Sets the solver up on (H, A); false (exit 2) when the solver refuses the data itself.
bool setup_solver(tiltctl::qp::ActiveSetSolver<double>& solver, const Eigen::MatrixXd& H,
                  const Eigen::MatrixXd& A, const QpOptions& opt, tiltctl::Status& setup) {
  tiltctl::qp::ActiveSetSolver<double>::Settings settings;
  settings.max_iterations = opt.max_iterations;
  setup = solver.setup(H, A, settings);
  if (setup == tiltctl::Status::InvalidArgument) {
    bad_input(opt.file + ": section \"H\"/\"A\": the solver rejects the data (" +
              tiltctl::to_string(setup) + ")");
    return false;
  }
  return true;
}

double solve_timed(tiltctl::qp::ActiveSetSolver<double>& solver,
                   const tiltctl::io::QpVectors<double>& v, tiltctl::Status& status) {
  const auto t0 = std::chrono::steady_clock::now();
  status = solver.solve(v.f, v.lb, v.ub, v.lbA, v.ubA);
  const auto t1 = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::micro>(t1 - t0).count();
}

int run_problem(const tiltctl::io::QpProblem<double>& q, const QpOptions& opt) {
  tiltctl::qp::ActiveSetSolver<double> solver;
  tiltctl::Status setup = tiltctl::Status::Ok;
  if (!setup_solver(solver, q.H, q.A, opt, setup)) return kExitBadInput;
  tiltctl::Status status = setup;
  double solve_us = 0.0;
  if (setup == tiltctl::Status::Ok) solve_us = solve_timed(solver, q, status);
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

/// Median (mean of the two middle values for an even count) and nearest-rank p99 of a sorted,
/// non-empty sample.
double median(const std::vector<double>& s) {
  const std::size_t k = s.size() / 2;
  return s.size() % 2 == 1 ? s[k] : 0.5 * (s[k - 1] + s[k]);
}
double p99(const std::vector<double>& s) {
  const auto rank = static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(s.size())));
  return s[std::max<std::size_t>(rank, 1) - 1];
}

int run_sequence(const tiltctl::io::QpSequence<double>& seq, const QpOptions& opt) {
  tiltctl::qp::ActiveSetSolver<double> solver;
  tiltctl::Status setup = tiltctl::Status::Ok;
  if (!setup_solver(solver, seq.H, seq.A, opt, setup)) return kExitBadInput;
  std::map<std::string, std::size_t> counts;  // sorted by name: stable output
  std::vector<double> iterations, times;
  for (const auto& v : seq.qps) {
    tiltctl::Status status = setup;
    if (setup == tiltctl::Status::Ok) {
      times.push_back(solve_timed(solver, v, status));
      iterations.push_back(solver.iterations());
    }
    ++counts[tiltctl::to_string(status)];
  }
  const bool all_ok = counts.size() <= 1 && (counts.empty() || counts.count("Ok") == 1);
  std::sort(times.begin(), times.end());
  double it_min = std::nan(""), it_mean = std::nan(""), it_max = std::nan("");
  if (!iterations.empty()) {
    it_min = *std::min_element(iterations.begin(), iterations.end());
    it_max = *std::max_element(iterations.begin(), iterations.end());
    double sum = 0.0;  // integers: exact
    for (const double i : iterations) sum += i;
    it_mean = sum / static_cast<double>(iterations.size());
  }
  const double t_med = times.empty() ? std::nan("") : median(times);
  const double t_p99 = times.empty() ? std::nan("") : p99(times);
  const double t_max = times.empty() ? std::nan("") : times.back();
  if (opt.json) {
    std::string out = "{\"problems\": " + std::to_string(seq.qps.size()) + ", \"status\": {";
    bool first = true;
    for (const auto& [name, count] : counts) {
      out += (first ? "\"" : ", \"") + name + "\": " + std::to_string(count);
      first = false;
    }
    out += "}, \"iterations\": {\"min\": " + json_number(it_min) +
           ", \"mean\": " + json_number(it_mean) + ", \"max\": " + json_number(it_max) +
           "}, \"solve_time_us\": {\"median\": " + json_number(t_med) +
           ", \"p99\": " + json_number(t_p99) + ", \"max\": " + json_number(t_max) + "}}\n";
    std::fputs(out.c_str(), stdout);
  } else {
    std::printf("problems:    %zu (n = %ld, m = %ld)\n", seq.qps.size(),
                static_cast<long>(seq.H.rows()), static_cast<long>(seq.A.rows()));
    for (const auto& [name, count] : counts)
      std::printf("status:      %s %zu\n", name.c_str(), count);
    std::printf("iterations:  min %g, mean %.3f, max %g\n", it_min, it_mean, it_max);
    std::printf("solve time:  median %.3f us, p99 %.3f us, max %.3f us\n", t_med, t_p99, t_max);
  }
  return all_ok ? kExitOk : kExitFailure;
}

int run_qp(const QpOptions& given) {
  const auto text = tiltctl::io::detail::read_text_file(given.file, tiltctl::io::kQpFileLimit);
  if (!text.ok()) return bad_input(text.message());
  QpOptions opt = given;  // from here on, messages show the path with its control bytes escaped
  opt.file = tiltctl::io::detail::escape_unsafe(given.file);
  std::size_t line = 0;
  switch (detect_kind(text.value(), line)) {
    case QpFileKind::Problem: {
      const auto q = tiltctl::io::parse_qp<double>(text.value(), opt.file);
      return q.ok() ? run_problem(q.value(), opt) : bad_input(q.message());
    }
    case QpFileKind::StandardQps: {
      tiltctl::io::MpsQpInfo info;
      const auto q = tiltctl::io::parse_mps_qp<double>(text.value(), opt.file, &info);
      if (!q.ok()) return bad_input(q.message());
      if (info.integer_columns > 0) {
        std::fprintf(stderr, "tiltctl qp: %s: note: %zu integer columns read as continuous\n",
                     opt.file.c_str(), info.integer_columns);
      }
      return run_problem(q.value(), opt);
    }
    case QpFileKind::Sequence: {
      const auto s = tiltctl::io::parse_qps<double>(text.value(), opt.file);
      return s.ok() ? run_sequence(s.value(), opt) : bad_input(s.message());
    }
    case QpFileKind::Unknown:
      break;
  }
  if (line == 0) return bad_input(opt.file + ": empty file: expected a QP");
  return bad_input(opt.file + ":" + std::to_string(line) +
                   ": not a QP file: expected \"n m\" (.qp), \"n m K\" (.qps sequence), or a "
                   "standard QPS file (NAME, ROWS or a '*' comment first)");
}

}  // namespace

void add_qp_command(CLI::App& app, Runner& run) {
  auto opt = std::make_shared<QpOptions>();
  CLI::App* cmd =
      app.add_subcommand("qp",
                         "Solve a QP file (.qp, .qps sequence or standard QPS) with the dense dual "
                         "active-set solver");
  cmd->add_option("file", opt->file,
                  "the QP file, told apart by content: .qp, .qps sequence or standard QPS "
                  "(formats: docs/qp-files.md)")
      ->required();
  cmd->add_flag("--json", opt->json, "print one JSON object on stdout");
  cmd->add_option("--max-iterations", opt->max_iterations, "iteration cap of the solver")
      ->check(CLI::NonNegativeNumber);
  cmd->callback([opt, &run] { run = [opt] { return run_qp(*opt); }; });
}

}  // namespace tiltctl_cli
