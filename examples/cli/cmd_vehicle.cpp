// `tiltctl vehicle FILE.toml [--json] [--tilt q1,q2,...] [--attitude roll,pitch,yaw]
// [--frame flu|frd] [--plot out.png]`: reads a vehicle file (docs/dynamics.md "Vehicle files"),
// and prints the effectiveness matrix at the given tilt, its rank and the hover trim (with
// --attitude: the trim that hovers in place at that attitude):
//   {"rotors": n, "wrench_order": ["Mx","My","Mz","Fx","Fy","Fz"], "effectiveness": [6 rows],
//    "rank": r, "hover": {"feasible": b, "thrust": [...], "tilt": [...], "roll": φ, "pitch": θ,
//    "reason": s (only when not feasible: the binding limit, or the attitude it cannot hold)}}
// Exit 0 when the vehicle can hover (at that attitude) within its limits, 1 when it cannot (or
// the plot failed), 2 on bad input (one line naming the file, line and key, or the option).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/SVD>

#include <tiltctl/dynamics/frames.hpp>
#include <tiltctl/dynamics/hover_trim.hpp>
#include <tiltctl/dynamics/rotor_kinematics.hpp>
#include <tiltctl/dynamics/trim.hpp>
#include <tiltctl/dynamics/wrench.hpp>
#include <tiltctl/dynamics/wrench_jacobians.hpp>
#include <tiltctl/io/vehicle_file.hpp>

#include "cli_args.hpp"
#include "cli_output.hpp"
#include "commands.hpp"

namespace tiltctl_cli {
namespace {

/// Largest rotor count the tool instantiates (each count is a separate Vehicle<double, Nr>).
constexpr int kMaxRotors = 8;

struct VehicleOptions {
  std::string file;
  bool json = false;
  std::string tilt;  // "q1,q2,..." [rad], one per tilt joint in file order
  bool tilt_given = false;
  std::string frame = "flu";
  std::string plot;  // PNG path, empty: no plot
  std::string attitude;  // "roll,pitch,yaw" [rad] in the --frame convention
  bool attitude_given = false;
};

/// The "hover" object: the level (or free roll/pitch) hover trim, or with --attitude the trim
/// that holds that attitude in place.
struct HoverReport {
  bool found = false;     // thrust and tilt hold a trim (inside the limits or not)
  bool feasible = false;  // inside every limit, and the commanded attitude held
  bool level = false;     // hover_trim imposed roll = pitch = 0
  std::vector<double> thrust, tilt;
  double roll = std::nan(""), pitch = std::nan("");  // FLU
  std::string reason;     // why not feasible ("" when feasible)
};

/// Hover trim without --attitude: level, or roll/pitch free where no level trim exists.
template <int Nr>
HoverReport hover_report(const tiltctl::Vehicle<double, Nr>& v) {
  HoverReport h;
  const auto trim = tiltctl::hover_trim(v);
  if (!trim.ok()) {
    h.reason = trim.message();
    return h;
  }
  const auto& t = trim.value();
  h.found = true;
  h.feasible = t.feasible;
  h.level = t.level;
  h.reason = t.limits_note;
  for (int i = 0; i < Nr; ++i) h.thrust.push_back(t.f(i));
  for (int i = 0; i < Nr; ++i) {
    for (int j = 0; j < v.rotors[static_cast<std::size_t>(i)].num_joints; ++j) h.tilt.push_back(t.q(i, j));
  }
  h.roll = t.roll;
  h.pitch = t.pitch;
  return h;
}

/// The trim in place (no acceleration, no external force) at roll, pitch, yaw [rad, FLU/ENU].
/// An underactuated vehicle holds only the attitude its thrust direction needs: when that is not
/// the commanded one, the report says so and is not feasible.
template <int Nr>
HoverReport attitude_report(const tiltctl::Vehicle<double, Nr>& v, double roll, double pitch,
                            double yaw) {
  HoverReport h;
  tiltctl::TrimSettings settings;
  settings.allow_limit_violation = true;  // print what the limits would have to allow
  const auto trim = tiltctl::trim(v, tiltctl::TrimTarget::attitude(roll, pitch, yaw), settings);
  if (!trim.ok()) {
    h.reason = trim.message();
    return h;
  }
  const auto& t = trim.value();
  h.found = true;
  for (int i = 0; i < Nr; ++i) h.thrust.push_back(t.f(i));
  for (int i = 0; i < Nr; ++i) {
    for (int j = 0; j < v.rotors[static_cast<std::size_t>(i)].num_joints; ++j) h.tilt.push_back(t.q(i, j));
  }
  h.roll = t.roll;
  h.pitch = t.pitch;
  // The needed attitude of an underactuated vehicle may still be the commanded one (level
  // hover of a quad): judged on the angles, to well below any attitude a user would command.
  const bool held = t.attitude_held || (std::abs(t.roll - roll) <= 1e-9 && std::abs(t.pitch - pitch) <= 1e-9);
  h.feasible = t.feasible && held;
  if (!t.feasible) {
    h.reason = t.note;
  } else if (!held) {
    h.reason = tiltctl::detail::format(
        "underactuated: the vehicle cannot hold roll %.6g rad, pitch %.6g rad in place; its "
        "thrust direction needs roll %.6g rad, pitch %.6g rad",
        roll, pitch, t.roll, t.pitch);
  }
  return h;
}

/// The tool's JSON number (cli_output.hpp), but -0 written as 0: no "-0" from the sign flips
/// of the FRD rows.
std::string vehicle_json_number(double v) { return json_number(v == 0.0 ? 0.0 : v); }

/// The tilt angles of --tilt (or 0 clamped into each joint's limits), as an Nr×2 matrix.
/// Returns "" or the one-line error.
template <int Nr>
std::string tilt_matrix(const tiltctl::Vehicle<double, Nr>& v, const VehicleOptions& opt,
                        tiltctl::Matrix<double, Nr, 2>& q) {
  q.setZero();
  std::vector<double> values;
  if (opt.tilt_given) {
    const std::string e =
        parse_number_list("--tilt", opt.tilt, static_cast<std::size_t>(v.num_tilt_joints()),
                          "one per [[rotor.tilt]], in file order", "rad", values);
    if (!e.empty()) return printable(opt.file) + ": " + e;
  }
  std::size_t k = 0;
  for (int i = 0; i < Nr; ++i) {
    const auto& r = v.rotors[static_cast<std::size_t>(i)];
    for (int j = 0; j < r.num_joints; ++j) {
      const auto& t = r.joints[static_cast<std::size_t>(j)];
      if (!opt.tilt_given) {
        q(i, j) = std::min(std::max(0.0, t.q_min), t.q_max);
        continue;
      }
      const double x = values[k++];
      if (x < t.q_min || x > t.q_max) {
        return tiltctl::detail::format(
            "%s: key \"rotor[%d].tilt[%d]\": --tilt entry %zu = %g rad is outside [min, max] = "
            "[%g, %g]",
            printable(opt.file).c_str(), i + 1, j + 1, k, x, t.q_min, t.q_max);
      }
      q(i, j) = x;
    }
  }
  return {};
}

/// The gnuplot script of the top and side views (body FLU, whatever --frame says).
template <int Nr>
std::string plot_script(const tiltctl::Vehicle<double, Nr>& v,
                        const tiltctl::Matrix<double, Nr, 2>& q, const std::string& title,
                        const std::string& terminal, const std::string& out) {
  using V3 = tiltctl::Vector<double, 3>;
  std::array<tiltctl::RotorKinematics<double>, static_cast<std::size_t>(Nr)> k{};
  double reach = 0.0;
  for (int i = 0; i < Nr; ++i) {
    const auto& r = v.rotors[static_cast<std::size_t>(i)];
    tiltctl::rotor_kinematics(r, q(i, 0), q(i, 1), k[static_cast<std::size_t>(i)]);
    reach = std::max(reach, k[static_cast<std::size_t>(i)].d.norm());
    reach = std::max(reach, r.position.norm());
  }
  if (!(reach > 0.0)) reach = 0.25;
  const double disc = 0.3 * reach, arrow = 0.6 * reach, lim = 1.45 * reach;
  std::string s;
  auto add = [&s](const char* fmt, auto... args) {
    s += tiltctl::detail::format(fmt, args...);
    s += '\n';
  };
  auto line = [&s](const char* text) {
    s += text;
    s += '\n';
  };
  s += "set terminal " + terminal + " size 800,400 font ',9' noenhanced\n";
  s += "set output " + gnuplot_quote(out) + "\n";
  s += "set multiplot layout 1,2 title " + gnuplot_quote(title) + "\n";
  line("set size ratio -1");
  line("set grid");
  add("set xrange [%.6g:%.6g]", -lim, lim);
  add("set yrange [%.6g:%.6g]", -lim, lim);
  for (int view = 0; view < 2; ++view) {
    const bool top = view == 0;
    // Top view (from above): x right, y up. Side view (from the right, -y): x right, z up.
    auto px = [](const V3& p) { return p.x(); };
    auto py = [top](const V3& p) { return top ? p.y() : p.z(); };
    add("set title '%s'", top ? "top view (from above)" : "side view (from the right)");
    line("set xlabel 'x forward [m]'");
    add("set ylabel '%s'", top ? "y left [m]" : "z up [m]");
    line(top ? "unset key" : "set key top right opaque box");
    int obj = 1;
    for (int i = 0; i < Nr; ++i) {
      const auto& r = v.rotors[static_cast<std::size_t>(i)];
      const auto& ki = k[static_cast<std::size_t>(i)];
      // Seen from above, the spin is CCW when the spin vector sigma a points up.
      const bool ccw = r.sigma * ki.a.z() >= 0.0;
      const char* colour = ccw ? "#1a9850" : "#d73027";
      add("set arrow from 0,0 to %.6g,%.6g nohead lc rgb '#888888' lw 3", px(r.position),
          py(r.position));
      if ((ki.d - r.position).norm() > 1e-9) {
        add("set arrow from %.6g,%.6g to %.6g,%.6g nohead lc rgb '#888888' lw 2", px(r.position),
            py(r.position), px(ki.d), py(ki.d));
      }
      if (top) {
        add("set object %d circle at %.6g,%.6g size %.6g fc rgb '%s' fs transparent solid 0.25 "
            "border lc rgb '%s'",
            obj++, px(ki.d), py(ki.d), disc, colour, colour);
      } else {
        // The disc edge-on: a segment through the rotor, perpendicular to the thrust axis.
        double ux = ki.a.z(), uz = -ki.a.x();
        const double n = std::hypot(ux, uz);
        if (n > 1e-9) {
          ux /= n;
          uz /= n;
        } else {
          ux = 1.0;
          uz = 0.0;
        }
        add("set arrow from %.6g,%.6g to %.6g,%.6g nohead lc rgb '%s' lw 4", ki.d.x() - disc * ux,
            ki.d.z() - disc * uz, ki.d.x() + disc * ux, ki.d.z() + disc * uz, colour);
      }
      const double ax = arrow * px(ki.a), ay = arrow * py(ki.a);
      if (std::hypot(ax, ay) > 1e-3 * reach) {
        add("set arrow from %.6g,%.6g to %.6g,%.6g head filled size screen 0.015,20 lc rgb "
            "'#2166ac' lw 2",
            px(ki.d), py(ki.d), px(ki.d) + ax, py(ki.d) + ay);
      }
      if (top) {
        add("set label '%d %s' at %.6g,%.6g center front tc rgb '%s'", i + 1, ccw ? "CCW" : "CW",
            px(ki.d), py(ki.d) - 1.35 * disc, colour);
      } else {
        add("set label '%d' at %.6g,%.6g center front", i + 1, px(ki.d), py(ki.d) - 0.35 * disc);
      }
    }
    line("set label 'CG' at 0,0 point pt 7 ps 1.2 lc rgb 'black' offset 0.8,0.8 front");
    line(
        "plot NaN w l lw 4 lc rgb '#1a9850' title 'CCW seen from above', "
        "NaN w l lw 4 lc rgb '#d73027' title 'CW', NaN w l lw 2 lc rgb '#2166ac' title 'thrust "
        "axis'");
    line("unset object");
    line("unset arrow");
    line("unset label");
  }
  line("unset multiplot");
  return s;
}

template <int Nr>
int report_vehicle(const tiltctl::Vehicle<double, Nr>& v, const std::string& name,
                   const VehicleOptions& opt) {
  tiltctl::Matrix<double, Nr, 2> q;
  const std::string tilt_error = tilt_matrix(v, opt, q);
  if (!tilt_error.empty()) {
    std::fprintf(stderr, "tiltctl vehicle: %s\n", tilt_error.c_str());
    return kExitBadInput;
  }
  const bool frd = opt.frame == "frd";
  tiltctl::Matrix<double, 6, Nr> B;
  tiltctl::effectiveness(v, q, B);
  // "rank": how many wrench directions thrust and tilt can command together, i.e. the rank of
  // the actuation matrix [dw/df, dw/dq (present joints)] at the given tilt with f = m g / Nr
  // each (docs/model.md T6: Ryll quad 6, bi-copter 4); for fixed rotors it is the rank of B.
  // The tolerance is relative to the largest singular value.
  tiltctl::RotorState<double, Nr> state;
  state.q = q;
  for (int i = 0; i < Nr; ++i) {
    state.Omega(i) = tiltctl::rotor_speed_for_thrust(v.rotors[static_cast<std::size_t>(i)],
                                                     v.mass * v.gravity / Nr);
  }
  tiltctl::WrenchJacobians<double, Nr> jac;
  tiltctl::wrench_jacobians(v, tiltctl::WrenchTerms::static_only(), state,
                            tiltctl::Vector<double, 3>::Zero().eval(), jac);
  Eigen::MatrixXd actuation(6, Nr + v.num_tilt_joints());
  actuation.leftCols(Nr) = B;
  Eigen::Index col = Nr;
  for (int i = 0; i < Nr; ++i) {
    for (int j = 0; j < v.rotors[static_cast<std::size_t>(i)].num_joints; ++j) {
      actuation.col(col++) = jac.J_w_q.col(2 * i + j);
    }
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(actuation);
  const auto& sv = svd.singularValues();
  int rank = 0;
  for (Eigen::Index i = 0; i < sv.size(); ++i) rank += sv(i) > 1e-9 * sv(0) ? 1 : 0;
  if (frd) B = tiltctl::wrench_frd_from_flu(B);
  HoverReport hover;
  if (opt.attitude_given) {
    std::vector<double> att;
    const std::string e = parse_number_list("--attitude", opt.attitude, 3, "roll,pitch,yaw", "rad", att);
    if (!e.empty()) {
      std::fprintf(stderr, "tiltctl vehicle: %s: %s\n", printable(opt.file).c_str(), e.c_str());
      return kExitBadInput;
    }
    // FRD/NED: roll is the same angle, pitch changes sign, and the heading is measured from
    // north clockwise: ψ_ENU = π/2 − ψ_NED (docs/conventions.md).
    const double yaw = frd ? 0.5 * tiltctl::detail::pi<double>() - att[2] : att[2];
    hover = attitude_report(v, att[0], frd ? -att[1] : att[1], yaw);
  } else {
    hover = hover_report(v);
  }
  const bool found = hover.found;
  const bool feasible = hover.feasible;
  // FRD shares x with FLU: roll is the same angle, pitch changes sign (nose up is positive).
  const double roll = hover.roll;
  const double pitch = frd ? -hover.pitch : hover.pitch;
  const std::vector<double>& hover_tilt = hover.tilt;
  static const char* const rows[6] = {"Mx", "My", "Mz", "Fx", "Fy", "Fz"};
  if (opt.json) {
    std::string out = "{\"rotors\": " + std::to_string(Nr) +
                      ", \"wrench_order\": [\"Mx\", \"My\", \"Mz\", \"Fx\", \"Fy\", \"Fz\"], "
                      "\"effectiveness\": [";
    for (int r = 0; r < 6; ++r) {
      out += r > 0 ? ", [" : "[";
      for (int c = 0; c < Nr; ++c) out += (c > 0 ? ", " : "") + vehicle_json_number(B(r, c));
      out += "]";
    }
    out += "], \"rank\": " + std::to_string(rank) + ", \"hover\": {\"feasible\": ";
    out += feasible ? "true" : "false";
    out += ", \"thrust\": [";
    for (std::size_t i = 0; i < hover.thrust.size(); ++i) {
      out += (i > 0 ? ", " : "") + vehicle_json_number(hover.thrust[i]);
    }
    out += "], \"tilt\": [";
    for (std::size_t i = 0; i < hover_tilt.size(); ++i) {
      out += (i > 0 ? ", " : "") + vehicle_json_number(hover_tilt[i]);
    }
    out += "], \"roll\": " + vehicle_json_number(roll) + ", \"pitch\": " + vehicle_json_number(pitch);
    if (!feasible) out += ", \"reason\": " + json_string(hover.reason);
    out += "}}\n";
    std::fputs(out.c_str(), stdout);
  } else {
    std::printf("vehicle:   %s (%s), %d rotors, %d tilt joints, mass %g kg, output frame %s\n",
                printable(name).c_str(), printable(opt.file).c_str(), Nr, v.num_tilt_joints(),
                v.mass, opt.frame.c_str());
    std::printf("tilt:     ");
    for (int i = 0; i < Nr; ++i) {
      for (int j = 0; j < v.rotors[static_cast<std::size_t>(i)].num_joints; ++j) {
        std::printf(" %.6g", q(i, j));
      }
    }
    std::printf("%s\n", v.num_tilt_joints() > 0 ? " rad" : " (no tilt joints)");
    std::printf("effectiveness (wrench per newton of thrust; moments in N m/N):\n");
    for (int r = 0; r < 6; ++r) {
      std::printf("  %s", rows[r]);
      for (int c = 0; c < Nr; ++c) std::printf(" %12.6f", B(r, c) == 0.0 ? 0.0 : B(r, c));
      std::printf("\n");
    }
    std::printf("rank:      %d of 6 (thrust and tilt together)\n", rank);
    const char* what = opt.attitude_given ? "trim:     " : "hover:    ";
    if (!found) {
      std::printf("%s no equilibrium (%s)\n", what, printable(hover.reason).c_str());
    } else {
      std::printf("%s %s, roll %.6g deg, pitch %.6g deg%s\n", what,
                  feasible ? "feasible" : "not feasible", roll * 180.0 / tiltctl::detail::pi<double>(),
                  pitch * 180.0 / tiltctl::detail::pi<double>(), hover.level ? " (level)" : "");
      if (!feasible) std::printf("           %s\n", printable(hover.reason).c_str());
      std::printf("  thrust:  ");
      for (const double f : hover.thrust) std::printf(" %.6g", f);
      std::printf(" N\n");
      if (!hover_tilt.empty()) {
        std::printf("  tilt:    ");
        for (const double x : hover_tilt) std::printf(" %.6g", x);
        std::printf(" rad\n");
      }
    }
  }
  if (!opt.plot.empty()) {
    const std::string title = name + " (body FLU)";
    if (!have_gnuplot()) {
      std::fprintf(stderr,
                   "tiltctl vehicle: --plot: gnuplot not found on PATH; install it (Debian: "
                   "gnuplot-nox) or omit --plot\n");
      return kExitFailure;
    }
    const std::string err = run_gnuplot(plot_script(v, q, title, "pngcairo", opt.plot),
                                        plot_script(v, q, title, "png", opt.plot), opt.plot);
    if (!err.empty()) {
      std::fprintf(stderr, "tiltctl vehicle: --plot: %s\n", err.c_str());
      return kExitFailure;
    }
    if (!opt.json) std::printf("plot:      %s\n", opt.plot.c_str());  // checked in run_vehicle
  }
  return feasible ? kExitOk : kExitFailure;
}

int run_vehicle(const VehicleOptions& opt) {
  // The PNG path goes into the gnuplot script (`set output '...'`), where gnuplot_quote would
  // escape a control character, i.e. write another file: refuse it instead.
  if (opt.plot != printable(opt.plot)) {
    std::fprintf(stderr, "tiltctl vehicle: --plot %s: the path has control characters\n",
                 printable(opt.plot).c_str());
    return kExitBadInput;
  }
  const auto file = tiltctl::io::read_vehicle_file<double>(opt.file);
  if (!file.ok()) {
    std::fprintf(stderr, "tiltctl vehicle: %s\n", file.message());
    return kExitBadInput;
  }
  const auto& d = file.value();
  std::string name = d.name;
  if (name.empty()) {
    const std::size_t slash = opt.file.find_last_of('/');
    name = slash == std::string::npos ? opt.file : opt.file.substr(slash + 1);
  }
  const auto rc = tiltctl::io::visit_vehicle<kMaxRotors>(
      d, [&](const auto& v) { return report_vehicle(v, name, opt); });
  if (!rc.ok()) {
    std::fprintf(stderr, "tiltctl vehicle: %s: key \"rotor\": %s\n", printable(opt.file).c_str(),
                 rc.message());
    return kExitBadInput;
  }
  return rc.value();
}

}  // namespace

void add_vehicle_command(CLI::App& app, Runner& run) {
  auto opt = std::make_shared<VehicleOptions>();
  CLI::App* cmd = app.add_subcommand(
      "vehicle", "Effectiveness matrix, rank and hover trim of a vehicle file (TOML)");
  cmd->add_option("file", opt->file, "the vehicle file (format: docs/dynamics.md)")->required();
  cmd->add_flag("--json", opt->json, "print one JSON object on stdout");
  cmd->add_option("--tilt", opt->tilt,
                  "tilt angles q1,q2,... [rad], one per [[rotor.tilt]] in file order "
                  "(default: 0, or the limit nearest to 0)");
  cmd->add_option("--frame", opt->frame, "frame of the effectiveness rows and the attitude")
      ->check(CLI::IsMember({"flu", "frd"}));
  cmd->add_option("--plot", opt->plot, "draw top and side views into this PNG (needs gnuplot)");
  cmd->add_option("--attitude", opt->attitude,
                  "roll,pitch,yaw [rad] (in the --frame convention): report the trim that "
                  "hovers in place at that attitude instead of the level hover");
  cmd->callback([opt, cmd, &run] {
    opt->tilt_given = cmd->count("--tilt") > 0;
    opt->attitude_given = cmd->count("--attitude") > 0;
    run = [opt] { return run_vehicle(*opt); };
  });
}

}  // namespace tiltctl_cli
