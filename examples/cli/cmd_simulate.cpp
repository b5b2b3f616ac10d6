// `tiltctl simulate FILE.toml [--json] [--out DIR]`: runs the closed-loop experiment of an
// experiment file (tiltctl/io/experiment_file.hpp) on the simulated TRBC bench, writes
// DIR/<name>.csv (one row per sample) and the plots DIR/<name>_states.png and
// DIR/<name>_inputs.png (gnuplot), and prints the metrics (docs/experiment-files.md):
//   {"experiment": name, "samples": N, "rms_error": {"theta1": rad, "theta2": rad},
//    "settled": b, "tilt_command_range": [min, max] (rad; when the controller commands tilts),
//    "max_constraint_violation": rad, "qp_failures": n,
//    "step_time_us": {"median": t, "p99": t, "max": t}, ...more fields after these}
// `tiltctl sweep FILE.toml [--json] [--out DIR] [--threads N]`: reruns the experiment on the
// plant variants of bench::robustness_cases (in parallel), prints one row per case and writes
// DIR/<name>_sweep.csv and DIR/<name>_sweep.md.
// Exit 0 on success, 1 when the controller cannot be designed, the loop diverged (the state
// left the bench's envelope, bench/run_experiment.hpp, or stopped being finite; for sweep: any
// case), a case could not run, an output cannot be written or gnuplot is missing (after
// writing the CSV), 2 on bad input (one line naming the file, line and key). On a terminal,
// both print their progress on stderr (nothing when stderr is not a terminal).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include <unistd.h>

#include <tiltctl/bench/robustness.hpp>
#include <tiltctl/bench/run_experiment.hpp>
#include <tiltctl/io/experiment_file.hpp>

#include "cli_output.hpp"
#include "commands.hpp"

namespace tiltctl_cli {
namespace {

using tiltctl::bench::ExperimentMetrics;
using tiltctl::bench::ExperimentResult;
using tiltctl::bench::ExperimentSpec;

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

struct SimulateOptions {
  std::string file;
  bool json = false;
  std::string out = "out";
};

struct SweepOptions {
  std::string file;
  bool json = false;
  std::string out = "out";
  unsigned threads = 1;
};

// ---- formatting ------------------------------------------------------------------------------

/// A number for the text tables: %.4g, "-" for NaN. Magnitudes below 1e-9 print as 0: in
/// degrees they are the rounding noise of the QP (tilts of -1e-14 deg at a 0 deg bound); the
/// JSON and CSV outputs keep every digit.
std::string sim_text_number(double v, const char* fmt = "%.4g") {
  if (std::isnan(v)) return "-";
  if (std::abs(v) < 1e-9) v = 0.0;
  char buf[32];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

/// A plant state's value in the tool's units (deg, deg/s, N) and the unit's name.
double plant_state_display(int state, double v, const char*& unit) {
  using namespace tiltctl::bench;
  switch (state) {
    case kPlantTheta1: case kPlantTheta2: case kPlantTheta4: case kPlantAlpha1: case kPlantAlpha2:
      unit = "deg";
      return v * kDegPerRad;
    case kPlantTheta1Dot: case kPlantTheta2Dot: case kPlantTheta4Dot: case kPlantAlpha1Dot:
    case kPlantAlpha2Dot:
      unit = "deg/s";
      return v * kDegPerRad;
    case kPlantF1: case kPlantF2:
      unit = "N";
      return v;
    default:
      unit = "";
      return v;
  }
}

/// Why and when a diverged run ended, one clause: "theta1 = 97.3 deg left the bench's envelope
/// [-90, 90] deg at t = 3.2 s" or "the plant state stopped being finite after t = 0.04 s".
std::string divergence_text(const ExperimentMetrics& m) {
  const tiltctl::bench::Divergence& d = m.divergence;
  char buf[256];
  if (!d.left_envelope) {
    std::snprintf(buf, sizeof buf, "the plant state stopped being finite after t = %g s", d.t);
    return buf;
  }
  const char* unit = "";
  const double v = plant_state_display(d.state, d.value, unit);
  const double lo = plant_state_display(d.state, d.lower, unit);
  const double hi = plant_state_display(d.state, d.upper, unit);
  std::snprintf(buf, sizeof buf, "%s = %.4g %s left the bench's envelope [%.4g, %.4g] %s at t = %g s",
                tiltctl::bench::plant_state_name(d.state), v, unit, lo, hi, unit, d.t);
  return buf;
}

/// Progress of a long run on stderr, one line rewritten in place, only when stderr is a
/// terminal (so that redirected and CI output stay unchanged). Cleared by finish().
class TerminalProgress {
 public:
  explicit TerminalProgress(std::string label) : label_(std::move(label)), on_(::isatty(2) == 1) {}
  TerminalProgress(const TerminalProgress&) = delete;
  TerminalProgress& operator=(const TerminalProgress&) = delete;
  ~TerminalProgress() { finish(); }

  /// `done` of `total` (samples or cases); redraws when the percentage changes.
  void update(long long done, long long total, const char* what) {
    if (!on_ || total <= 0) return;
    const int pct = static_cast<int>(100 * done / total);
    if (pct == last_) return;
    last_ = pct;
    const int n = std::fprintf(stderr, "\r%s: %3d %% (%lld of %lld %s)", label_.c_str(), pct, done,
                               total, what);
    width_ = std::max(width_, n);
    std::fflush(stderr);
  }
  /// Blanks the progress line (before the results and messages are printed).
  void finish() {
    if (!on_ || width_ == 0) return;
    std::fprintf(stderr, "\r%*s\r", width_, "");
    std::fflush(stderr);
    width_ = 0;
    last_ = -1;
  }

 private:
  std::string label_;
  bool on_ = false;
  int last_ = -1;
  int width_ = 0;
};

// ---- output files ----------------------------------------------------------------------------

/// Creates `dir` and its parents; "" or the error.
std::string sim_make_directory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return "--out " + dir + ": cannot create the directory (" + ec.message() + ")";
  if (!std::filesystem::is_directory(dir, ec)) return "--out " + dir + ": is not a directory";
  return {};
}

/// The columns of the trace CSV, in order (names carry the units).
const char* const kTraceColumns[] = {
    "t_s",                  // 1
    "theta1_deg",           // 2
    "theta2_deg",           // 3
    "theta4_deg",           // 4
    "theta1_dot_dps",       // 5
    "theta2_dot_dps",       // 6
    "theta4_dot_dps",       // 7
    "theta1_ref_deg",       // 8
    "theta2_ref_deg",       // 9
    "theta1_meas_deg",      // 10
    "theta2_meas_deg",      // 11
    "theta4_meas_deg",      // 12
    "theta1_dot_meas_dps",  // 13
    "theta2_dot_meas_dps",  // 14
    "theta4_dot_meas_dps",  // 15
    "f1_cmd_N",             // 16
    "f2_cmd_N",             // 17
    "alpha1_cmd_deg",       // 18
    "alpha2_cmd_deg",       // 19
    "f1_applied_N",         // 20
    "f2_applied_N",         // 21
    "alpha1_applied_deg",   // 22
    "alpha2_applied_deg",   // 23
    "alpha_ef1_deg",        // 24
    "alpha_ef2_deg",        // 25
    "qp_iterations",        // 26
    "fallback",             // 27
    "step_time_us",         // 28
};

/// 1-based gnuplot column of a trace CSV column.
int trace_column(const char* name) {
  int i = 1;
  for (const char* c : kTraceColumns) {
    if (std::strcmp(c, name) == 0) return i;
    ++i;
  }
  return 0;
}

/// The trace as CSV: a header row naming each column and its unit, then one row per sample.
std::string trace_csv(const tiltctl::bench::ExperimentTrace& tr) {
  std::string s;
  for (const char* c : kTraceColumns) {
    if (!s.empty()) s += ',';
    s += c;
  }
  s += '\n';
  char buf[64];
  auto add = [&](double v, bool first = false) {
    if (!first) s += ',';
    std::snprintf(buf, sizeof buf, "%.9g", v);
    s += buf;
  };
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    add(tr.t[k], true);
    for (int j = 0; j < 3; ++j) add(tr.joints[k](j) * kDegPerRad);
    for (int j = 3; j < 6; ++j) add(tr.joints[k](j) * kDegPerRad);
    add(tr.theta1_ref[k] * kDegPerRad);
    add(tr.theta2_ref[k] * kDegPerRad);
    for (int j = 0; j < 6; ++j) add(tr.measured[k](j) * kDegPerRad);
    add(tr.command[k](0));
    add(tr.command[k](1));
    add(tr.command[k](2) * kDegPerRad);
    add(tr.command[k](3) * kDegPerRad);
    add(tr.applied[k](0));
    add(tr.applied[k](1));
    add(tr.applied[k](2) * kDegPerRad);
    add(tr.applied[k](3) * kDegPerRad);
    add(tr.tilt[k](0) * kDegPerRad);
    add(tr.tilt[k](1) * kDegPerRad);
    s += ',' + std::to_string(tr.qp_iterations[k]);
    s += ',' + std::to_string(static_cast<int>(tr.fallback[k]));
    add(tr.step_time_us[k]);
    s += '\n';
  }
  return s;
}

// ---- plots -----------------------------------------------------------------------------------

/// `plot` clause for one trace column.
std::string plot_column(const std::string& csv, const char* column, const char* style,
                        const std::string& title) {
  return gnuplot_quote(csv) + " skip 1 using 1:" + std::to_string(trace_column(column)) +
         " with lines " + style + " title " + gnuplot_quote(title);
}

/// A horizontal line at `value`.
std::string plot_level(double value, const char* style, const std::string& title) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "(%.9g) with lines ", value);
  return buf + std::string(style) + (title.empty() ? " notitle" : " title " + gnuplot_quote(title));
}

/// The common head of both scripts: terminal, output, CSV reading, layout.
std::string plot_head(const ExperimentResult& r, const std::string& png,
                      const std::string& terminal, int panels, const std::string& what) {
  const double t_end = r.trace.t.empty() ? r.spec.duration : std::max(r.trace.t.back(), r.spec.Ts);
  std::string s = "set terminal " + terminal + " size 1000," + std::to_string(300 * panels + 60) +
                  " font ',10' noenhanced\n";
  s += "set output " + gnuplot_quote(png) + "\n";
  s += "set datafile separator comma\n";
  s += "set multiplot layout " + std::to_string(panels) + ",1 title " +
       gnuplot_quote(r.spec.name + ": " + what) + "\n";
  // Fixed margins keep the panels aligned whatever their legends; the legend sits on the right.
  s += "set grid\nset lmargin 12\nset rmargin 40\nset key outside right top Left reverse\n";
  char buf[64];
  std::snprintf(buf, sizeof buf, "set xrange [0:%.9g]\n", t_end);
  s += buf;
  s += "set xlabel 't [s]'\n";
  return s;
}

/// θ1, θ2 and θ4 against t, references dashed (thesis Figs 7.6, 7.8, 8.2, 8.4).
std::string states_script(const ExperimentResult& r, const std::string& csv, const std::string& png,
                          const std::string& terminal) {
  std::string s = plot_head(r, png, terminal, 3, "joint angles (reference dashed)");
  s += "set ylabel 'theta1 (lateral) [deg]'\n";
  s += "plot " + plot_column(csv, "theta1_deg", "lw 2 lc rgb '#1f77b4'", "theta1") + ", " +
       plot_column(csv, "theta1_ref_deg", "lw 1.5 dt 2 lc rgb '#1f77b4'", "theta1 reference") +
       "\n";
  s += "set ylabel 'theta2 (vertical) [deg]'\n";
  s += "plot " + plot_column(csv, "theta2_deg", "lw 2 lc rgb '#d62728'", "theta2") + ", " +
       plot_column(csv, "theta2_ref_deg", "lw 1.5 dt 2 lc rgb '#d62728'", "theta2 reference") +
       "\n";
  s += "set ylabel 'theta4 (attitude) [deg]'\n";
  s += "plot " + plot_column(csv, "theta4_deg", "lw 2 lc rgb '#2ca02c'", "theta4") + ", " +
       plot_column(csv, "theta4_meas_deg", "lw 1 lc rgb '#aaaaaa'", "theta4 measured");
  if (r.spec.controller == tiltctl::bench::ControllerKind::AttitudeLqr) {
    s += ", " + plot_level(0.0, "lw 1.5 dt 2 lc rgb '#2ca02c'", "theta4 reference");
  }
  s += "\nunset multiplot\n";
  return s;
}

/// Thrusts, tilt commands and effective tilts with the tilt limits (Figs 7.7, 7.12, 8.3, 8.6).
std::string inputs_script(const ExperimentResult& r, const std::string& csv, const std::string& png,
                          const std::string& terminal, double controller_tilt_min,
                          double controller_tilt_max) {
  std::string s = plot_head(r, png, terminal, 2, "inputs");
  s += "set ylabel 'thrust [N]'\n";
  s += "plot " + plot_column(csv, "f1_cmd_N", "lw 2 lc rgb '#1f77b4'", "f1 command") + ", " +
       plot_column(csv, "f2_cmd_N", "lw 2 lc rgb '#d62728'", "f2 command") + ", " +
       plot_column(csv, "f1_applied_N", "lw 1.5 dt 2 lc rgb '#1f77b4'", "f1 applied") + ", " +
       plot_column(csv, "f2_applied_N", "lw 1.5 dt 2 lc rgb '#d62728'", "f2 applied") + "\n";
  s += "set ylabel 'tilt [deg]'\n";
  const double lo = r.spec.plant.p.alpha_min * kDegPerRad;
  const double hi = r.spec.plant.p.alpha_max * kDegPerRad;
  char limits[96];
  std::snprintf(limits, sizeof limits, "mechanism limits [%.5g, %.5g] deg", lo, hi);
  s += "plot " + plot_column(csv, "alpha1_cmd_deg", "lw 1.5 lc rgb '#1f77b4'", "alpha1 command") +
       ", " + plot_column(csv, "alpha2_cmd_deg", "lw 1.5 lc rgb '#d62728'", "alpha2 command") +
       ", " +
       plot_column(csv, "alpha_ef1_deg", "lw 2.5 dt 2 lc rgb '#17becf'", "alpha_ef1 (effective)") +
       ", " +
       plot_column(csv, "alpha_ef2_deg", "lw 2.5 dt 2 lc rgb '#ff7f0e'", "alpha_ef2 (effective)") +
       ", " + plot_level(lo, "lw 1.5 dt 4 lc rgb 'black'", limits) + ", " +
       plot_level(hi, "lw 1.5 dt 4 lc rgb 'black'", "");
  const double clo = controller_tilt_min * kDegPerRad, chi = controller_tilt_max * kDegPerRad;
  if (tiltctl::bench::commands_tilt(r.spec.controller) &&
      (std::abs(clo - lo) > 1e-9 || std::abs(chi - hi) > 1e-9)) {
    std::snprintf(limits, sizeof limits, "controller limits [%.5g, %.5g] deg", clo, chi);
    s += ", " + plot_level(clo, "lw 1.5 dt 3 lc rgb '#9467bd'", limits) + ", " +
         plot_level(chi, "lw 1.5 dt 3 lc rgb '#9467bd'", "");
  }
  s += "\nunset multiplot\n";
  return s;
}

// ---- metrics ---------------------------------------------------------------------------------

/// The tilt limits the controller declares (those max_constraint_violation is measured against).
void declared_tilt_limits(const ExperimentSpec& s, double& lo, double& hi) {
  if (s.controller == tiltctl::bench::ControllerKind::Decoupled) {
    lo = s.decoupled.alpha_min;
    hi = s.decoupled.alpha_max;
  } else {
    lo = s.design_parameters.alpha_min;
    hi = s.design_parameters.alpha_max;
  }
}

/// The fields of one run's metrics as JSON members (no braces), the fixed ones first.
std::string metrics_json_members(const ExperimentMetrics& m) {
  std::string out = "\"samples\": " + std::to_string(m.samples) + ", \"rms_error\": {";
  for (std::size_t i = 0; i < m.tracked.size(); ++i) {
    out += (i > 0 ? ", " : "") + json_string(m.tracked[i].output) + ": " +
           json_number(m.tracked[i].rms);
  }
  out += "}, \"settled\": ";
  out += m.settled ? "true" : "false";
  if (m.commands_tilt) {
    out += ", \"tilt_command_range\": [" + json_number(m.tilt_command_min) + ", " +
           json_number(m.tilt_command_max) + "]";
  }
  out += ", \"max_constraint_violation\": " + json_number(m.max_constraint_violation);
  out += ", \"qp_failures\": " + std::to_string(m.qp_failures);
  out += ", \"step_time_us\": {\"median\": " + json_number(m.step_time_median_us) +
         ", \"p99\": " + json_number(m.step_time_p99_us) +
         ", \"max\": " + json_number(m.step_time_max_us) + "}";
  // After the fixed keys (docs/experiment-files.md).
  out += ", \"planned_samples\": " + std::to_string(m.planned_samples);
  out += ", \"final_error\": {";
  for (std::size_t i = 0; i < m.tracked.size(); ++i) {
    out += (i > 0 ? ", " : "") + json_string(m.tracked[i].output) + ": " +
           json_number(m.tracked[i].final_error);
  }
  out += "}, \"settled_outputs\": {";
  for (std::size_t i = 0; i < m.tracked.size(); ++i) {
    out += (i > 0 ? ", " : "") + json_string(m.tracked[i].output) + ": " +
           (m.tracked[i].settled ? "true" : "false");
  }
  out += "}, \"diverged\": ";
  out += m.diverged ? "true" : "false";
  out += ", \"divergence\": ";
  if (!m.diverged) {
    out += "null";
  } else {
    const tiltctl::bench::Divergence& d = m.divergence;
    out += "{\"reason\": ";
    out += d.left_envelope ? "\"envelope\"" : "\"non-finite\"";
    out += ", \"t\": " + json_number(d.t);
    if (d.left_envelope) {
      out += ", \"state\": " + json_string(tiltctl::bench::plant_state_name(d.state)) +
             ", \"value\": " + json_number(d.value) + ", \"bounds\": [" + json_number(d.lower) +
             ", " + json_number(d.upper) + "]";
    }
    out += "}";
  }
  out += ", \"theta1_oscillation\": " + json_number(m.theta1_oscillation);
  out += ", \"invalid_measurements\": " + std::to_string(m.invalid_measurements);
  return out;
}

void print_metrics_text(const ExperimentResult& r, const std::string& file,
                        const std::vector<std::string>& written) {
  const ExperimentSpec& s = r.spec;
  const ExperimentMetrics& m = r.metrics;
  std::printf("experiment:  %s (%s)\n", s.name.c_str(), file.c_str());
  if (!s.description.empty()) std::printf("             %s\n", s.description.c_str());
  std::printf("controller:  %s\n", tiltctl::io::controller_type_name(s.controller));
  std::printf("samples:     %d of %d (Ts %g s)%s%s\n", m.samples, m.planned_samples, s.Ts,
              m.diverged ? "  DIVERGED: " : "", m.diverged ? divergence_text(m).c_str() : "");
  std::printf("tracking:    %-8s %12s %18s  %s\n", "output", "rms [deg]", "final error [deg]",
              "settled (0.5 deg, last 2 s)");
  for (const auto& e : m.tracked) {
    std::printf("             %-8s %12s %18s  %s\n", e.output.c_str(),
                sim_text_number(e.rms * kDegPerRad).c_str(),
                sim_text_number(e.final_error * kDegPerRad).c_str(), e.settled ? "yes" : "no");
  }
  std::printf("settled:     %s\n", m.settled ? "yes" : "no");
  if (m.commands_tilt) {
    double lo = 0, hi = 0;
    declared_tilt_limits(s, lo, hi);
    std::printf("tilt cmd:    %s .. %s deg (controller limits %.4g .. %.4g deg)\n",
                sim_text_number(m.tilt_command_min * kDegPerRad).c_str(),
                sim_text_number(m.tilt_command_max * kDegPerRad).c_str(), lo * kDegPerRad,
                hi * kDegPerRad);
  } else {
    std::printf("tilt cmd:    none (the controller holds the rotors vertical)\n");
  }
  std::printf("violation:   %s deg (largest excess of a tilt command over its limits)\n",
              sim_text_number(m.max_constraint_violation * kDegPerRad).c_str());
  std::printf("qp failures: %d\n", m.qp_failures);
  std::printf("bad input:   %d samples with a non-finite measurement\n", m.invalid_measurements);
  std::printf("theta1 osc.: %s deg (half peak-to-peak over the last 5 s)\n",
              sim_text_number(m.theta1_oscillation * kDegPerRad).c_str());
  std::printf("step time:   median %s us, p99 %s us, max %s us\n",
              sim_text_number(m.step_time_median_us, "%.3g").c_str(),
              sim_text_number(m.step_time_p99_us, "%.3g").c_str(),
              sim_text_number(m.step_time_max_us, "%.3g").c_str());
  for (std::size_t i = 0; i < written.size(); ++i) {
    std::printf("%s%s\n", i == 0 ? "wrote:       " : "             ", written[i].c_str());
  }
}

// ---- simulate --------------------------------------------------------------------------------

int run_simulate(const SimulateOptions& opt) {
  const auto spec = tiltctl::io::read_experiment_file(opt.file);
  if (!spec.ok()) {
    std::fprintf(stderr, "tiltctl simulate: %s\n", spec.message());
    return kExitBadInput;
  }
  TerminalProgress progress("tiltctl simulate: " + spec.value().name);
  const auto run = tiltctl::bench::run_experiment(
      spec.value(), [&](int done, int planned) { progress.update(done, planned, "samples"); });
  progress.finish();
  if (!run.ok()) {
    std::fprintf(stderr, "tiltctl simulate: %s: %s\n", opt.file.c_str(), run.message());
    return kExitFailure;
  }
  const ExperimentResult& r = run.value();
  const std::string dir_error = sim_make_directory(opt.out);
  if (!dir_error.empty()) {
    std::fprintf(stderr, "tiltctl simulate: %s\n", dir_error.c_str());
    return kExitFailure;
  }
  const std::string base = (std::filesystem::path(opt.out) / r.spec.name).string();
  const std::string csv = base + ".csv";
  const std::string csv_error = write_file(csv, trace_csv(r.trace));
  if (!csv_error.empty()) {
    std::fprintf(stderr, "tiltctl simulate: %s\n", csv_error.c_str());
    return kExitFailure;
  }
  std::vector<std::string> written{csv};
  std::string plot_error;
  if (!have_gnuplot()) {
    plot_error =
        "gnuplot not found on PATH, so no plots (install it, Debian: gnuplot-nox); the "
        "CSV is written: " +
        csv;
  } else {
    double lo = 0, hi = 0;
    declared_tilt_limits(r.spec, lo, hi);
    const std::string states = base + "_states.png", inputs = base + "_inputs.png";
    plot_error = run_gnuplot(states_script(r, csv, states, "pngcairo"),
                             states_script(r, csv, states, "png"), states);
    if (plot_error.empty()) {
      written.push_back(states);
      plot_error = run_gnuplot(inputs_script(r, csv, inputs, "pngcairo", lo, hi),
                               inputs_script(r, csv, inputs, "png", lo, hi), inputs);
      if (plot_error.empty()) written.push_back(inputs);
    }
  }
  if (opt.json) {
    std::string out = "{\"experiment\": " + json_string(r.spec.name) + ", " +
                      metrics_json_members(r.metrics) + ", \"files\": [";
    for (std::size_t i = 0; i < written.size(); ++i) {
      out += (i > 0 ? ", " : "") + json_string(written[i]);
    }
    out += "]}\n";
    std::fputs(out.c_str(), stdout);
  } else {
    print_metrics_text(r, opt.file, written);
  }
  std::fflush(stdout);
  int rc = kExitOk;
  if (!plot_error.empty()) {
    std::fprintf(stderr, "tiltctl simulate: %s\n", plot_error.c_str());
    rc = kExitFailure;
  }
  if (r.metrics.diverged) {
    std::fprintf(stderr, "tiltctl simulate: %s: the closed loop diverged: %s; the outputs end there\n",
                 opt.file.c_str(), divergence_text(r.metrics).c_str());
    rc = kExitFailure;
  }
  return rc;
}

// ---- sweep -----------------------------------------------------------------------------------

bool ran_ok(const tiltctl::bench::SweepOutcome& o) { return o.status == tiltctl::Status::Ok; }

/// The sweep's rows as CSV (angles in deg; empty cells for a case that could not run).
std::string sweep_csv(const std::vector<tiltctl::bench::SweepOutcome>& outcomes,
                      const std::vector<std::string>& outputs) {
  std::string s = "label,status,message,settled,diverged";
  for (const auto& o : outputs) s += ",rms_" + o + "_deg,final_error_" + o + "_deg";
  s += ",theta1_oscillation_deg,tilt_command_min_deg,tilt_command_max_deg,"
       "max_constraint_violation_deg,qp_failures,invalid_measurements,samples,planned_samples,"
       "step_time_median_us,step_time_p99_us,step_time_max_us,divergence\n";
  auto num = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return std::string(buf);
  };
  for (const auto& o : outcomes) {
    const ExperimentMetrics& m = o.metrics;
    const bool ran = o.status == tiltctl::Status::Ok;
    s += csv_field(o.label) + ',' + tiltctl::to_string(o.status) + ',' + csv_field(o.message) + ',';
    s += ran ? (m.settled ? "true" : "false") : "";
    s += ',';
    s += ran ? (m.diverged ? "true" : "false") : "";
    for (std::size_t i = 0; i < outputs.size(); ++i) {
      const bool have = ran && i < m.tracked.size();
      s += ',' + (have ? num(m.tracked[i].rms * kDegPerRad) : std::string());
      s += ',' + (have ? num(m.tracked[i].final_error * kDegPerRad) : std::string());
    }
    if (ran) {
      s += ',' + num(m.theta1_oscillation * kDegPerRad);
      s += ',' + (m.commands_tilt ? num(m.tilt_command_min * kDegPerRad) : std::string());
      s += ',' + (m.commands_tilt ? num(m.tilt_command_max * kDegPerRad) : std::string());
      s += ',' + num(m.max_constraint_violation * kDegPerRad);
      s += ',' + std::to_string(m.qp_failures) + ',' + std::to_string(m.invalid_measurements) +
           ',' + std::to_string(m.samples) + ',' + std::to_string(m.planned_samples);
      s += ',' + num(m.step_time_median_us) + ',' + num(m.step_time_p99_us) + ',' +
           num(m.step_time_max_us);
      s += ',' + (m.diverged ? csv_field(divergence_text(m)) : std::string());
    } else {
      s += ",,,,,,,,,,,,";
    }
    s += '\n';
  }
  return s;
}

/// One row of the sweep table, as cells (angles in deg).
std::vector<std::string> sweep_row(const tiltctl::bench::SweepOutcome& o, std::size_t outputs) {
  const ExperimentMetrics& m = o.metrics;
  const bool ran = o.status == tiltctl::Status::Ok;
  std::vector<std::string> row{o.label,
                               ran ? (m.settled ? "yes" : "no") : tiltctl::to_string(o.status),
                               ran ? (m.diverged ? "yes" : "no") : "-"};
  for (std::size_t i = 0; i < outputs; ++i) {
    row.push_back(ran && i < m.tracked.size() ? sim_text_number(m.tracked[i].rms * kDegPerRad)
                                              : "-");
  }
  row.push_back(ran ? sim_text_number(m.theta1_oscillation * kDegPerRad) : "-");
  row.push_back(ran && m.commands_tilt ? sim_text_number(m.tilt_command_min * kDegPerRad) + " .. " +
                                             sim_text_number(m.tilt_command_max * kDegPerRad)
                                       : "-");
  row.push_back(ran ? std::to_string(m.qp_failures) : "-");
  return row;
}

std::vector<std::string> sweep_header(const std::vector<std::string>& outputs) {
  std::vector<std::string> h{"case", "settled", "diverged"};
  for (const auto& o : outputs) h.push_back("rms " + o + " [deg]");
  h.push_back("theta1 osc. [deg]");
  h.push_back("tilt cmd [deg]");
  h.push_back("qp failures");
  return h;
}

/// The sweep as a Markdown table (`|` in labels escaped).
std::string sweep_markdown(const ExperimentSpec& spec, const std::string& file,
                           const std::vector<tiltctl::bench::SweepOutcome>& outcomes,
                           const std::vector<std::string>& outputs) {
  auto cell = [](const std::string& c) {
    std::string out;
    for (const char ch : c) {
      if (ch == '|') out += '\\';
      out += ch == '\n' ? ' ' : ch;
    }
    return out;
  };
  std::string s = "# Robustness sweep: " + spec.name + "\n\n";
  if (!spec.description.empty()) s += spec.description + "\n\n";
  s += "Experiment file `" + file + "`; controller `" +
       tiltctl::io::controller_type_name(spec.controller) +
       "`, designed on its own parameter set; each case changes the simulated plant only. "
       "Settled: every tracked output within 0.5 deg of its reference over the last 2 s; "
       "theta1 oscillation: half peak-to-peak over the last 5 s.\n\n";
  const auto header = sweep_header(outputs);
  s += "|";
  for (const auto& h : header) s += " " + cell(h) + " |";
  s += "\n|";
  for (std::size_t i = 0; i < header.size(); ++i) s += i == 0 ? " --- |" : " ---: |";
  s += '\n';
  for (const auto& o : outcomes) {
    s += "|";
    for (const auto& c : sweep_row(o, outputs.size())) s += " " + cell(c) + " |";
    s += '\n';
  }
  bool failed = false;
  for (const auto& o : outcomes) failed = failed || o.status != tiltctl::Status::Ok;
  if (failed) {
    s += "\nCases that could not run:\n\n";
    for (const auto& o : outcomes) {
      if (o.status != tiltctl::Status::Ok)
        s += "- " + cell(o.label) + ": " + cell(o.message) + "\n";
    }
  }
  bool diverged = false;
  for (const auto& o : outcomes) diverged = diverged || (ran_ok(o) && o.metrics.diverged);
  if (diverged) {
    s += "\nCases that diverged (the run ends there):\n\n";
    for (const auto& o : outcomes) {
      if (ran_ok(o) && o.metrics.diverged)
        s += "- " + cell(o.label) + ": " + cell(divergence_text(o.metrics)) + "\n";
    }
  }
  return s;
}

void print_sweep_table(const std::vector<tiltctl::bench::SweepOutcome>& outcomes,
                       const std::vector<std::string>& outputs) {
  std::vector<std::vector<std::string>> rows{sweep_header(outputs)};
  for (const auto& o : outcomes) rows.push_back(sweep_row(o, outputs.size()));
  std::vector<std::size_t> width(rows[0].size(), 0);
  for (const auto& row : rows) {
    for (std::size_t i = 0; i < row.size(); ++i) width[i] = std::max(width[i], row[i].size());
  }
  for (const auto& row : rows) {
    std::string line;
    for (std::size_t i = 0; i < row.size(); ++i) {
      const std::string pad(width[i] - row[i].size(), ' ');
      line += i == 0 ? row[i] + pad : "  " + pad + row[i];
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    std::printf("%s\n", line.c_str());
  }
}

int run_sweep_command(const SweepOptions& opt) {
  const auto spec = tiltctl::io::read_experiment_file(opt.file);
  if (!spec.ok()) {
    std::fprintf(stderr, "tiltctl sweep: %s\n", spec.message());
    return kExitBadInput;
  }
  const std::string dir_error = sim_make_directory(opt.out);
  if (!dir_error.empty()) {
    std::fprintf(stderr, "tiltctl sweep: %s\n", dir_error.c_str());
    return kExitFailure;
  }
  const auto cases = tiltctl::bench::robustness_cases(spec.value());
  TerminalProgress progress("tiltctl sweep: " + spec.value().name);
  const auto outcomes = tiltctl::bench::run_sweep(
      cases, opt.threads, [&](std::size_t done, std::size_t total) {
        progress.update(static_cast<long long>(done), static_cast<long long>(total), "cases");
      });
  progress.finish();
  const std::vector<std::string> outputs = tiltctl::bench::tracked_outputs(spec.value().controller);
  const std::string base =
      (std::filesystem::path(opt.out) / (spec.value().name + "_sweep")).string();
  for (const auto& [path, text] :
       {std::pair<std::string, std::string>{base + ".csv", sweep_csv(outcomes, outputs)},
        std::pair<std::string, std::string>{
            base + ".md", sweep_markdown(spec.value(), opt.file, outcomes, outputs)}}) {
    const std::string err = write_file(path, text);
    if (!err.empty()) {
      std::fprintf(stderr, "tiltctl sweep: %s\n", err.c_str());
      return kExitFailure;
    }
  }
  if (opt.json) {
    std::string out = "[";
    for (std::size_t i = 0; i < outcomes.size(); ++i) {
      const auto& o = outcomes[i];
      out += i > 0 ? ",\n " : "";
      out += "{\"label\": " + json_string(o.label) +
             ", \"status\": " + json_string(tiltctl::to_string(o.status)) +
             ", \"message\": " + json_string(o.message);
      if (o.status == tiltctl::Status::Ok) out += ", " + metrics_json_members(o.metrics);
      out += "}";
    }
    out += "]\n";
    std::fputs(out.c_str(), stdout);
  } else {
    std::printf("sweep:  %s (%s), %zu cases on %u thread%s\n", spec.value().name.c_str(),
                opt.file.c_str(), outcomes.size(), opt.threads, opt.threads == 1 ? "" : "s");
    print_sweep_table(outcomes, outputs);
    std::printf("wrote:  %s.csv\n        %s.md\n", base.c_str(), base.c_str());
  }
  std::fflush(stdout);
  int rc = kExitOk;
  for (const auto& o : outcomes) {
    if (o.status != tiltctl::Status::Ok) {
      std::fprintf(stderr, "tiltctl sweep: %s: case \"%s\" could not run: %s\n", opt.file.c_str(),
                   o.label.c_str(), o.message.c_str());
      rc = kExitFailure;
    } else if (o.metrics.diverged) {
      std::fprintf(stderr, "tiltctl sweep: %s: case \"%s\" diverged: %s\n", opt.file.c_str(),
                   o.label.c_str(), divergence_text(o.metrics).c_str());
      rc = kExitFailure;
    }
  }
  return rc;
}

}  // namespace

void add_simulate_command(CLI::App& app, Runner& run) {
  auto opt = std::make_shared<SimulateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Run a closed-loop experiment on the simulated TRBC bench (experiment file, "
      "TOML): CSV, plots and metrics");
  cmd->add_option("file", opt->file,
                  "the experiment file (format: tiltctl/io/experiment_file.hpp; thesis "
                  "experiments in examples/reproduction/)")
      ->required();
  cmd->add_flag("--json", opt->json, "print the metrics as one JSON object on stdout (rad)");
  cmd->add_option("--out", opt->out,
                  "directory for <name>.csv, <name>_states.png and <name>_inputs.png (created "
                  "if missing)")
      ->capture_default_str();
  cmd->callback([opt, &run] { run = [opt] { return run_simulate(*opt); }; });
}

void add_sweep_command(CLI::App& app, Runner& run) {
  auto opt = std::make_shared<SweepOptions>();
  opt->threads = std::max(1u, std::thread::hardware_concurrency());
  CLI::App* cmd = app.add_subcommand(
      "sweep",
      "Rerun an experiment on plant variants (parameter sets, tilt effectiveness, "
      "servo speed) and tabulate whether it still settles");
  cmd->add_option("file", opt->file, "the experiment file (as for simulate)")->required();
  cmd->add_flag("--json", opt->json, "print a JSON array with one object per case (rad)");
  cmd->add_option("--out", opt->out, "directory for <name>_sweep.csv and <name>_sweep.md")
      ->capture_default_str();
  cmd->add_option("--threads", opt->threads, "cases run in parallel (default: hardware threads)")
      ->check(CLI::Range(1u, 1024u))
      ->capture_default_str();
  cmd->callback([opt, &run] { run = [opt] { return run_sweep_command(*opt); }; });
}

}  // namespace tiltctl_cli
