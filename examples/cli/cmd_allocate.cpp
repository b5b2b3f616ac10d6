// `tiltctl allocate VEHICLE.toml --wrench Mx,My,Mz,Fx,Fy,Fz [--tilt q1,...] [--thrust f1,...]
// [--dt SECONDS] [--frame flu|frd] [--json]`: allocates one wrench demand [N m, N; body frame,
// about the CG] to the thrusts and tilt actuators of a vehicle file with the prioritised
// allocator (docs/allocation.md): roll/pitch moments first, then yaw, then vertical force, then
// lateral force, each exact when the limits allow it. --tilt and --thrust give the actuators'
// present state (the first linearisation point and, with --dt, the reference of the per-sample
// rate limits; default: untilted, or the limit nearest to 0, and m g / Nr each).
//   {"thrust": [Nr], "tilt": [one per joint], "achieved": [6], "unallocated": [6],
//    "levels": [{"name": s, "achieved": b, "error": x}], "active_limits": [{"variable":
//    "thrust"|"tilt_actuator", "index": i (1-based), "bound": "lower"|"upper", "kind":
//    "position"|"rate"}], "iterations": n}
// Exit 0 when the whole wrench is achieved, 1 when it is not (the JSON still says what was),
// 2 on bad input (one line naming the file, line and key, or the option).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <tiltctl/allocation.hpp>
#include <tiltctl/io/vehicle_file.hpp>

#include "cli_args.hpp"
#include "cli_output.hpp"
#include "commands.hpp"

namespace tiltctl_cli {
namespace {

constexpr int kMaxRotors = 8;  // as `tiltctl vehicle`

struct AllocateOptions {
  std::string file;
  std::string wrench, tilt, thrust;
  bool tilt_given = false, thrust_given = false;
  double dt = 0.0;  // [s] sample time of the rate limits; 0: none
  std::string frame = "flu";
  bool json = false;
};

/// FLU ↔ FRD for a wrench [M; F]: both map by S = diag(1, -1, -1) (docs/dynamics.md).
tiltctl::Vector<double, 6> flip_frd(const tiltctl::Vector<double, 6>& w) {
  tiltctl::Vector<double, 6> out = w;
  out(1) = -out(1);
  out(2) = -out(2);
  out(4) = -out(4);
  out(5) = -out(5);
  return out;
}

std::string json_list(const double* v, std::size_t n) {
  std::string s = "[";
  for (std::size_t i = 0; i < n; ++i) s += (i > 0 ? ", " : "") + json_number(v[i] == 0.0 ? 0.0 : v[i]);
  return s + "]";
}

template <int Nr>
int allocate_vehicle(const tiltctl::Vehicle<double, Nr>& v, const AllocateOptions& opt) {
  const std::string where = printable(opt.file) + ": ";
  auto bad = [&](const std::string& e) {
    std::fprintf(stderr, "tiltctl allocate: %s%s\n", where.c_str(), e.c_str());
    return kExitBadInput;
  };
  std::vector<double> values;
  std::string e = parse_number_list("--wrench", opt.wrench, 6, "Mx,My,Mz,Fx,Fy,Fz", "N m, N", values);
  if (!e.empty()) return bad(e);
  tiltctl::Vector<double, 6> w;
  for (int k = 0; k < 6; ++k) w(k) = values[static_cast<std::size_t>(k)];
  const bool frd = opt.frame == "frd";
  if (frd) w = flip_frd(w);

  // The present state: thrusts and joint angles, each inside its limits.
  tiltctl::Vector<double, Nr> f_now;
  tiltctl::Matrix<double, Nr, 2> q_now = tiltctl::Matrix<double, Nr, 2>::Zero();
  if (opt.thrust_given) {
    e = parse_number_list("--thrust", opt.thrust, Nr, "one per [[rotor]], in file order", "N", values);
    if (!e.empty()) return bad(e);
  }
  for (int i = 0; i < Nr; ++i) {
    const auto& c = v.rotors[static_cast<std::size_t>(i)].coefficients;
    const double lo = c.k_f * c.omega_min * c.omega_min, hi = c.k_f * c.omega_max * c.omega_max;
    const double fi = opt.thrust_given ? values[static_cast<std::size_t>(i)] : v.mass * v.gravity / Nr;
    if (opt.thrust_given && (fi < lo || fi > hi)) {
      return bad(tiltctl::detail::format(
          "key \"rotor[%d]\": --thrust entry %d = %g N is outside the rotor's thrust range [%g, "
          "%g] N (k_f omega_min^2, k_f omega_max^2)",
          i + 1, i + 1, fi, lo, hi));
    }
    f_now(i) = std::min(std::max(fi, lo), hi);
  }
  if (opt.tilt_given) {
    e = parse_number_list("--tilt", opt.tilt, static_cast<std::size_t>(v.num_tilt_joints()),
                          "one per [[rotor.tilt]], in file order", "rad", values);
    if (!e.empty()) return bad(e);
  }
  std::size_t k = 0;
  for (int i = 0; i < Nr; ++i) {
    const auto& r = v.rotors[static_cast<std::size_t>(i)];
    for (int j = 0; j < r.num_joints; ++j) {
      const auto& t = r.joints[static_cast<std::size_t>(j)];
      const double x = opt.tilt_given ? values[k] : std::min(std::max(0.0, t.q_min), t.q_max);
      ++k;
      if (opt.tilt_given && (x < t.q_min || x > t.q_max)) {
        return bad(tiltctl::detail::format(
            "key \"rotor[%d].tilt[%d]\": --tilt entry %zu = %g rad is outside [min, max] = [%g, %g]",
            i + 1, j + 1, k, x, t.q_min, t.q_max));
      }
      q_now(i, j) = x;
    }
  }

  tiltctl::PriorityAllocatorSettings<double> settings;
  settings.sample_time = opt.dt;
  const auto al = tiltctl::make_priority_allocator(v, settings);
  if (!al.ok()) return bad(std::string("key \"rotor\": ") + al.message());
  auto ws = tiltctl::make_priority_workspace(al.value());
  if (!ws.ok()) {
    std::fprintf(stderr, "tiltctl allocate: %s%s\n", where.c_str(), ws.message());
    return kExitFailure;
  }
  tiltctl::PriorityAllocation<double, Nr> out;
  const tiltctl::Status st = tiltctl::allocate(al.value(), ws.value(), w, f_now, q_now, out);

  std::vector<double> tilt;
  for (int i = 0; i < Nr; ++i) {
    for (int j = 0; j < v.rotors[static_cast<std::size_t>(i)].num_joints; ++j) tilt.push_back(out.q(i, j));
  }
  const tiltctl::Vector<double, 6> achieved = frd ? flip_frd(out.achieved) : out.achieved;
  const tiltctl::Vector<double, 6> unallocated = frd ? flip_frd(out.unallocated) : out.unallocated;
  const bool all = st == tiltctl::Status::Ok;
  if (opt.json) {
    std::string s = "{\"thrust\": " + json_list(out.f.data(), Nr) +
                    ", \"tilt\": " + json_list(tilt.data(), tilt.size()) +
                    ", \"achieved\": " + json_list(achieved.data(), 6) +
                    ", \"unallocated\": " + json_list(unallocated.data(), 6) + ", \"levels\": [";
    for (int l = 0; l < out.num_levels; ++l) {
      const auto& lv = out.levels[static_cast<std::size_t>(l)];
      s += (l > 0 ? ", " : "") + std::string("{\"name\": ") + json_string(lv.name) +
           ", \"achieved\": " + (lv.achieved ? "true" : "false") +
           ", \"error\": " + json_number(lv.error) + "}";
    }
    s += "], \"active_limits\": [";
    for (int a = 0; a < out.num_active_limits; ++a) {
      const auto& lim = out.active_limits[static_cast<std::size_t>(a)];
      s += (a > 0 ? ", " : "") + std::string("{\"variable\": ") +
           (lim.variable == tiltctl::LimitVariable::Thrust ? "\"thrust\"" : "\"tilt_actuator\"") +
           ", \"index\": " + std::to_string(lim.index + 1) +
           ", \"bound\": " + (lim.upper ? "\"upper\"" : "\"lower\"") +
           ", \"kind\": " + (lim.rate ? "\"rate\"" : "\"position\"") + "}";
    }
    s += "], \"iterations\": " + std::to_string(out.iterations) + "}\n";
    std::fputs(s.c_str(), stdout);
  } else {
    static const char* const axes[6] = {"Mx", "My", "Mz", "Fx", "Fy", "Fz"};
    std::printf("allocation: %s (frame %s, %d linearisations)\n",
                all ? "whole wrench achieved" : "not all of the wrench achieved", opt.frame.c_str(),
                out.iterations);
    std::printf("  thrust: ");
    for (int i = 0; i < Nr; ++i) std::printf(" %.6g", out.f(i));
    std::printf(" N\n");
    if (!tilt.empty()) {
      std::printf("  tilt:   ");
      for (const double x : tilt) std::printf(" %.6g", x);
      std::printf(" rad\n");
    }
    std::printf("  %-12s %14s %14s\n", "axis", "achieved", "unallocated");
    for (int a = 0; a < 6; ++a) std::printf("  %-12s %14.6g %14.6g\n", axes[a], achieved(a), unallocated(a));
    for (int l = 0; l < out.num_levels; ++l) {
      const auto& lv = out.levels[static_cast<std::size_t>(l)];
      std::printf("  level %d %-16s %s (error %.3g)\n", l + 1, lv.name,
                  lv.achieved ? "achieved" : "NOT achieved", lv.error);
    }
    for (int a = 0; a < out.num_active_limits; ++a) {
      const auto& lim = out.active_limits[static_cast<std::size_t>(a)];
      std::printf("  at limit: %s %d, %s %s\n",
                  lim.variable == tiltctl::LimitVariable::Thrust ? "thrust of rotor" : "tilt actuator",
                  lim.index + 1, lim.upper ? "upper" : "lower", lim.rate ? "rate limit" : "limit");
    }
  }
  return all ? kExitOk : kExitFailure;
}

int run_allocate(const AllocateOptions& opt) {
  if (!(std::isfinite(opt.dt) && opt.dt >= 0.0 && opt.dt <= 10.0)) {
    std::fprintf(stderr, "tiltctl allocate: --dt %g: the sample time must be in [0, 10] s (0: no "
                 "rate limits)\n", opt.dt);
    return kExitBadInput;
  }
  const auto file = tiltctl::io::read_vehicle_file<double>(opt.file);
  if (!file.ok()) {
    std::fprintf(stderr, "tiltctl allocate: %s\n", file.message());
    return kExitBadInput;
  }
  const auto rc = tiltctl::io::visit_vehicle<kMaxRotors>(
      file.value(), [&](const auto& v) { return allocate_vehicle(v, opt); });
  if (!rc.ok()) {
    std::fprintf(stderr, "tiltctl allocate: %s: key \"rotor\": %s\n", printable(opt.file).c_str(),
                 rc.message());
    return kExitBadInput;
  }
  return rc.value();
}

}  // namespace

void add_allocate_command(CLI::App& app, Runner& run) {
  auto opt = std::make_shared<AllocateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "allocate", "Prioritised allocation of one wrench demand to thrusts and tilts (vehicle file)");
  cmd->add_option("file", opt->file, "the vehicle file (format: docs/dynamics.md)")->required();
  cmd->add_option("--wrench", opt->wrench, "Mx,My,Mz,Fx,Fy,Fz [N m, N], body frame, about the CG")
      ->required();
  cmd->add_option("--tilt", opt->tilt,
                  "present tilt angles q1,q2,... [rad], one per [[rotor.tilt]] in file order "
                  "(default: 0, or the limit nearest to 0)");
  cmd->add_option("--thrust", opt->thrust,
                  "present thrusts f1,f2,... [N], one per [[rotor]] (default: m g / Nr each)");
  cmd->add_option("--dt", opt->dt,
                  "sample time [s] of the per-sample tilt and motor rate limits (default 0: none)");
  cmd->add_option("--frame", opt->frame, "frame of the wrench: flu (default) or frd")
      ->check(CLI::IsMember({"flu", "frd"}));
  cmd->add_flag("--json", opt->json, "print one JSON object on stdout");
  cmd->callback([opt, cmd, &run] {
    opt->tilt_given = cmd->count("--tilt") > 0;
    opt->thrust_given = cmd->count("--thrust") > 0;
    run = [opt] { return run_allocate(*opt); };
  });
}

}  // namespace tiltctl_cli
