#pragma once

/// \file
/// Experiment files (TOML): one closed-loop experiment on the simulated TRBC bench (thesis
/// ch. IV–VIII), read into a `bench::ExperimentSpec` that `bench::run_experiment` runs and
/// `tiltctl simulate FILE.toml` runs from the command line. Angles and rates are written in
/// degrees (keys ending in `_deg`, `_dps`) and converted to radians; everything else is SI.
///
/// ```toml
/// [experiment]
/// name = "sec8_5_2_mpc_full"  # required, [A-Za-z0-9_-]+, at most 100 characters
/// description = "..."         # optional, one line of printable UTF-8, <= 500 bytes
/// duration = 20.0             # s, required, > 0 and <= 3600
/// Ts = 0.02                   # s, > 0, <= duration, duration / Ts <= 1e7 (default 0.02)
/// substeps = 20               # RK4 steps per sample, 1..1000 (default 20)
/// seed = 1                    # sensor noise seed, integer >= 0 (default 1)
///
/// [plant]
/// parameters = "identified"   # required: "identified" | "calculated" | "lqt_design"
/// tilt = "servo"              # "ideal" | "servo" (default "servo")
/// lateral = "physical"        # "physical" | "third_order_6_11" (default "physical")
/// motor_lag = false           # clamp_tilt = true, clamp_thrust = true (defaults)
/// servo_speed = 1.0           # > 0: omega_n *= s (zeta kept) on both servos
/// # overrides of single BenchParameters fields (bench/parameters.hpp), in its units:
/// # a41, c (finite), mu1, mu2, mu4 (>= 0), b2, f_hover (> 0), e_tilt, L, motor_pole (2 entries
/// # > 0), f_min (2 entries >= 0), f_max (2 entries > f_min), alpha_min_deg < alpha_max_deg
/// # (each in [-90, 90])
///
/// [initial]                   # optional, added to the hover state: theta1_deg, theta2_deg,
///                             # theta4_deg (in [-180, 180]), theta1_dot_dps, theta2_dot_dps,
///                             # theta4_dot_dps (finite)
/// [sensors]                   # optional: encoder_counts_per_rev (0..1e9, 0 = exact; default
///                             # 4000), theta4_noise_deg, gyro_noise_dps (>= 0),
///                             # theta4_bias_deg, gyro_bias_dps (finite)
/// [controller]
/// type = "decoupled"          # required: "attitude_lqr" | "lqt_fixed" | "lqt_tilt" | "decoupled"
/// design_parameters = "identified"  # default "lqt_design" for lqt_*, "identified" otherwise
/// # attitude_lqr: Q [2], R [2];  lqt_fixed: Q [8], R [2];  lqt_tilt: Q [8], R [4]
/// # decoupled: attitude_Q [2], attitude_R [2], altitude_Q [3], altitude_R [2],
/// #   prediction = "eq8_14" | "eq8_10", mpc_Q [2], mpc_R [2], horizon (1..500),
/// #   control_horizon (1..horizon), tilt_min_deg < tilt_max_deg (each in [-90, 90]),
/// #   tilt_rate_max_deg (> 0, per sample),
/// #   state = "observer" | "observer_predictor" | "measured", observer_Q [10], observer_R [6]
/// # Q entries finite and >= 0, R entries finite and > 0; defaults: bench/lqt_controllers.hpp,
/// # bench/decoupled_controller.hpp (§7.2.2, §7.3.3, §8.5.2).
///
/// [reference]                 # steps [t s, value deg]: t >= 0, strictly ascending; values in
/// theta1_deg = [[0.0, 0.0], [10.0, 10.0]]   # [-180, 180]; 0 before the first step.
/// theta2_deg = [[0.0, 20.0]]                # Not for attitude_lqr (it holds θ4 at 0).
/// ```
///
/// The controller is designed at the experiment's Ts; `lqt.tilting` follows the type; the
/// initial state is `hover_state(plant)` (after the overrides) plus [initial].
///
/// Every error is one line naming the file, the line, the column and the dotted key, and says
/// what to give:
/// ```
/// exp.toml:5:6: key "experiment.Ts": value -0.02 must be > 0 [s]; give the sample time in s
/// exp.toml:8:1: key "plant.parameters": missing; give "identified", "calculated" or ... (required)
/// exp.toml:21:1: key "controller.horizon": only for type = "decoupled" (type is "lqt_tilt")
/// ```
/// Requires toml++ (CMake target `tiltctl::vehicle_io`); not part of `tiltctl.hpp`.
/// Design-time code: allocates, never throws, never prints.

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tiltctl/bench/experiment.hpp"
#include "tiltctl/core/result.hpp"
#include "tiltctl/io/detail/display_text.hpp"
#include "tiltctl/io/detail/text_reader.hpp"
#include "tiltctl/io/detail/toml_reader.hpp"

namespace tiltctl::io {

/// Parses experiment-file text. `file_name` names the text in messages (usually its path).
/// \return the experiment (angles in rad), or `InvalidArgument` with one located line (see
///         the file comment). Design time.
inline Result<bench::ExperimentSpec> parse_experiment(std::string_view text,
                                                      std::string_view file_name);

/// Reads and parses the experiment file at `path` (messages start with `path`). Design time.
inline Result<bench::ExperimentSpec> read_experiment_file(const std::string& path);

/// How experiment files spell a controller type: "attitude_lqr", "lqt_fixed", "lqt_tilt" or
/// "decoupled" (key `controller.type`).
constexpr const char* controller_type_name(bench::ControllerKind kind) noexcept {
  switch (kind) {
    case bench::ControllerKind::AttitudeLqr:
      return "attitude_lqr";
    case bench::ControllerKind::LqtFixed:
      return "lqt_fixed";
    case bench::ControllerKind::LqtTilt:
      return "lqt_tilt";
    case bench::ControllerKind::Decoupled:
      return "decoupled";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------

namespace detail {

/// Radians per degree (files write angles in degrees).
inline constexpr double kExperimentRadPerDeg = 3.14159265358979323846 / 180.0;

/// The values a number key accepts: [min, max], either end open, with the unit for messages.
struct ExperimentRange {
  double min = -std::numeric_limits<double>::infinity();
  bool min_open = false;  ///< v > min (true) or v >= min (false)
  double max = std::numeric_limits<double>::infinity();
  bool max_open = false;  ///< v < max (true) or v <= max (false)
  const char* unit = "";

  static ExperimentRange any(const char* u) { return {-kInf(), false, kInf(), false, u}; }
  static ExperimentRange positive(const char* u) { return {0.0, true, kInf(), false, u}; }
  static ExperimentRange non_negative(const char* u) { return {0.0, false, kInf(), false, u}; }
  static ExperimentRange closed(double lo, double hi, const char* u) {
    return {lo, false, hi, false, u};
  }
  static constexpr double kInf() noexcept { return std::numeric_limits<double>::infinity(); }

  /// "" when v is accepted, else what is wrong ("value -1 must be > 0 [s]").
  std::string violation(double v) const {
    const bool low = min_open ? !(v > min) : !(v >= min);
    const bool high = max_open ? !(v < max) : !(v <= max);
    if (!low && !high) return {};
    const std::string unit_text = unit[0] != '\0' ? std::string(" [") + unit + "]" : "";
    if (std::isfinite(min) && std::isfinite(max)) {
      return tiltctl::detail::format("value %g must be in %c%g, %g%c", v, min_open ? '(' : '[', min,
                                     max, max_open ? ')' : ']') +
             unit_text;
    }
    if (low) {
      return tiltctl::detail::format("value %g must be %s %g", v, min_open ? ">" : ">=", min) +
             unit_text;
    }
    return tiltctl::detail::format("value %g must be %s %g", v, max_open ? "<" : "<=", max) +
           unit_text;
  }
};

/// One table of an experiment file: typed, range-checked keys under a dotted prefix. Every
/// accessor returns false once something failed (the reader keeps the first failure).
class ExperimentTable {
 public:
  ExperimentTable(TomlFieldReader& rd, const toml::table& t, std::string prefix)
      : rd_(rd), t_(t), prefix_(std::move(prefix)) {}

  const toml::table& table() const noexcept { return t_; }
  const toml::node* node(std::string_view name) const { return t_.get(name); }
  bool has(std::string_view name) const { return t_.get(name) != nullptr; }
  std::string key(std::string_view name) const { return TomlFieldReader::join(prefix_, name); }

  /// Fails at the key's value when it is present, at the table otherwise.
  bool fail(std::string_view name, const std::string& what) {
    const toml::node* n = node(name);
    return rd_.fail(n != nullptr ? n->source() : t_.source(), key(name), what);
  }

  /// Fails with "missing; give <give> (required)".
  bool missing(std::string_view name, const std::string& give) {
    return rd_.fail(t_.source(), key(name), "missing; give " + give + " (required)");
  }

  /// A finite number in `range`; a missing key keeps `value` unless `required`. `give` says
  /// what to give ("the sample time in s").
  bool number(std::string_view name, double& value, const ExperimentRange& range, bool required,
              const std::string& give) {
    const toml::node* n = node(name);
    if (n == nullptr) return required ? missing(name, give) : true;
    double v = 0.0;
    if (!rd_.number_node(*n, key(name), v)) return false;
    const std::string bad = range.violation(v);
    if (!bad.empty()) return rd_.fail(n->source(), key(name), bad + "; give " + give);
    value = v;
    return true;
  }

  /// A number written in degrees (or deg/s) and checked in those units; stored in radians.
  bool degrees(std::string_view name, double& radians, const ExperimentRange& range_deg,
               bool required, const std::string& give) {
    double deg = radians / kExperimentRadPerDeg;
    if (!number(name, deg, range_deg, required, give)) return false;
    if (has(name)) radians = deg * kExperimentRadPerDeg;
    return true;
  }

  /// Two angles in degrees within `range_deg` that must form a non-empty interval lo < hi
  /// (either key may be left out and keep its default); stored in radians. `what` names the
  /// interval in the message, e.g. "the tilt limits".
  bool degree_interval(std::string_view lo_name, double& lo, std::string_view hi_name, double& hi,
                       const ExperimentRange& range_deg, const char* what) {
    const std::string lo_give = std::string("the lower end of ") + what + " in deg";
    const std::string hi_give = std::string("the upper end of ") + what + " in deg";
    if (!degrees(lo_name, lo, range_deg, false, lo_give) ||
        !degrees(hi_name, hi, range_deg, false, hi_give))
      return false;
    if (lo < hi) return true;
    return fail(has(hi_name) ? hi_name : lo_name,
                tiltctl::detail::format("%s [%g, %g] deg form an empty interval; give %.*s < %.*s",
                                        what, lo / kExperimentRadPerDeg, hi / kExperimentRadPerDeg,
                                        static_cast<int>(lo_name.size()), lo_name.data(),
                                        static_cast<int>(hi_name.size()), hi_name.data()));
  }

  /// A TOML integer in [min, max].
  bool integer(std::string_view name, std::int64_t& value, std::int64_t min, std::int64_t max,
               bool required, const std::string& give) {
    const toml::node* n = node(name);
    if (n == nullptr) return required ? missing(name, give) : true;
    std::int64_t v = 0;
    if (!rd_.integer(t_, name, prefix_, v, true)) return false;
    if (v < min || v > max) {
      return rd_.fail(n->source(), key(name),
                      tiltctl::detail::format(
                          "value %lld must be in [%lld, %lld]; give ", static_cast<long long>(v),
                          static_cast<long long>(min), static_cast<long long>(max)) +
                          give);
    }
    value = v;
    return true;
  }

  /// A TOML boolean (optional).
  bool flag(std::string_view name, bool& value) {
    const toml::node* n = node(name);
    if (n == nullptr) return true;
    const auto* b = n->as_boolean();
    if (b == nullptr) {
      return rd_.fail(n->source(), key(name),
                      std::string("expected a boolean (true or false), found ") + toml_kind(*n));
    }
    value = b->get();
    return true;
  }

  /// A TOML string.
  bool text(std::string_view name, std::string& value, bool required, const std::string& give) {
    if (!has(name)) return required ? missing(name, give) : true;
    return rd_.string(t_, name, prefix_, value, true);
  }

  /// A string that must be one of `options` (file spelling, value).
  template <class E>
  bool choice(std::string_view name, E& value,
              std::initializer_list<std::pair<std::string_view, E>> options, bool required) {
    return choice_of(name, value, options.begin(), options.end(), required);
  }
  template <class E, std::size_t N>
  bool choice(std::string_view name, E& value,
              const std::array<std::pair<std::string_view, E>, N>& options, bool required) {
    return choice_of(name, value, options.begin(), options.end(), required);
  }

  /// An array of exactly `count` finite numbers into out[0..count), each in `range`.
  template <std::size_t N>
  bool numbers(std::string_view name, std::array<double, N>& out, std::size_t count,
               const ExperimentRange& range, const std::string& give) {
    const toml::node* n = node(name);
    if (n == nullptr) return true;
    const toml::array* a = n->as_array();
    if (a == nullptr || a->size() != count) {
      return rd_.fail(
          n->source(), key(name),
          "expected an array of " + std::to_string(count) + " numbers, found " +
              (a == nullptr ? std::string(toml_kind(*n)) : std::to_string(a->size()) + " entries") +
              "; give " + give);
    }
    std::array<double, N> v = out;
    for (std::size_t i = 0; i < count; ++i) {
      const std::string k = key(name) + '[' + std::to_string(i + 1) + ']';
      if (!rd_.number_node((*a)[i], k, v[i])) return false;
      const std::string bad = range.violation(v[i]);
      if (!bad.empty()) return rd_.fail((*a)[i].source(), k, bad + "; give " + give);
    }
    out = v;
    return true;
  }

  /// Diagonal weights: Q entries finite and >= 0, R entries (`positive`) finite and > 0.
  template <std::size_t N>
  bool weights(std::string_view name, std::array<double, N>& out, std::size_t count,
               bool positive) {
    const std::string give = std::to_string(count) + (positive ? " weights > 0" : " weights >= 0");
    return numbers(name, out, count,
                   positive ? ExperimentRange::positive("") : ExperimentRange::non_negative(""),
                   give);
  }

 private:
  template <class E>
  bool choice_of(std::string_view name, E& value, const std::pair<std::string_view, E>* first,
                 const std::pair<std::string_view, E>* last, bool required) {
    std::string list;
    for (const auto* o = first; o != last; ++o) {
      if (o != first) list += o + 1 == last ? " or " : ", ";
      list += '"';
      list += o->first;
      list += '"';
    }
    std::string s;
    if (!text(name, s, required, list)) return false;
    if (!has(name)) return true;
    for (const auto* o = first; o != last; ++o) {
      if (o->first == s) {
        value = o->second;
        return true;
      }
    }
    return fail(name, "must be " + list + ", found " + quote(s));
  }

  TomlFieldReader& rd_;
  const toml::table& t_;
  std::string prefix_;
};

/// The table `name` of the root (nullptr when absent, or on a failure recorded in `rd`).
inline const toml::table* experiment_section(TomlFieldReader& rd, const toml::table& root,
                                             std::string_view name, bool required,
                                             const char* needs) {
  const toml::node* n = root.get(name);
  if (n == nullptr) {
    if (required) {
      toml::source_region first_line;
      first_line.begin = toml::source_position{1, 1};
      rd.fail(first_line, std::string(name),
              std::string("missing; the file needs a [") + std::string(name) + "] table " + needs);
    }
    return nullptr;
  }
  const toml::table* t = n->as_table();
  if (t == nullptr) {
    rd.fail(n->source(), std::string(name),
            "expected a [" + std::string(name) + "] table, found " + toml_kind(*n));
  }
  return t;
}

/// A named parameter set of bench/parameters.hpp.
enum class ExperimentParameterSet { Identified, Calculated, LqtDesign };

inline bench::BenchParameters<double> experiment_parameters(ExperimentParameterSet set) {
  switch (set) {
    case ExperimentParameterSet::Calculated:
      return bench::calculated_parameters<double>();
    case ExperimentParameterSet::LqtDesign:
      return bench::lqt_design_parameters<double>();
    case ExperimentParameterSet::Identified:
      break;
  }
  return bench::identified_parameters<double>();
}

/// The file spellings of the parameter sets.
inline constexpr std::array<std::pair<std::string_view, ExperimentParameterSet>, 3>
    kExperimentParameterNames{{{"identified", ExperimentParameterSet::Identified},
                               {"calculated", ExperimentParameterSet::Calculated},
                               {"lqt_design", ExperimentParameterSet::LqtDesign}}};

/// [experiment]: name, description, duration, Ts, substeps, seed.
inline bool read_experiment_table(TomlFieldReader& rd, const toml::table& t,
                                  bench::ExperimentSpec& out) {
  if (!rd.only_keys(t, "experiment",
                    {"name", "description", "duration", "Ts", "substeps", "seed"})) {
    return false;
  }
  ExperimentTable e(rd, t, "experiment");
  const char* name_give =
      "the experiment's name, 1 to 100 of [A-Za-z0-9_-] (it names the output "
      "files)";
  if (!e.text("name", out.name, true, name_give)) return false;
  bool name_ok = !out.name.empty() && out.name.size() <= 100;
  for (const char c : out.name) {
    name_ok = name_ok && ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                          (c >= '0' && c <= '9') || c == '_' || c == '-');
  }
  if (!name_ok) return e.fail("name", quote(out.name) + " is not a name; give " + name_give);
  if (!e.text("description", out.description, false, "")) return false;
  // It is printed on the terminal: the rule of detail/display_text.hpp (as a vehicle's name).
  const std::string description_problem = display_text_problem(out.description);
  if (!description_problem.empty()) return e.fail("description", description_problem);
  if (!e.number("duration", out.duration, {0.0, true, 3600.0, false, "s"}, true,
                "the experiment's length in s, > 0 and <= 3600") ||
      !e.number("Ts", out.Ts, ExperimentRange::positive("s"), false,
                "the sample time in s (default 0.02)")) {
    return false;
  }
  if (out.Ts > out.duration) {
    return e.fail("Ts", tiltctl::detail::format("Ts = %g s is longer than duration = %g s; give "
                                                "Ts <= duration",
                                                out.Ts, out.duration));
  }
  if (out.duration / out.Ts > 1e7) {
    return e.fail(e.has("Ts") ? "Ts" : "duration",
                  tiltctl::detail::format("duration / Ts = %g samples is above 1e7; give a "
                                          "longer Ts or a shorter duration",
                                          out.duration / out.Ts));
  }
  std::int64_t substeps = out.substeps;
  std::int64_t seed = static_cast<std::int64_t>(out.seed);
  if (!e.integer("substeps", substeps, 1, 1000, false, "the RK4 steps per sample (default 20)") ||
      !e.integer("seed", seed, 0, std::numeric_limits<std::int64_t>::max(), false,
                 "the noise seed, an integer >= 0")) {
    return false;
  }
  out.substeps = static_cast<int>(substeps);
  out.seed = static_cast<std::uint64_t>(seed);
  return true;
}

/// A 2-entry override of BenchParameters (e_tilt, L, f_min, f_max, motor_pole).
inline bool read_parameter_pair(ExperimentTable& p, std::string_view name,
                                std::array<double, 2>& field, const ExperimentRange& range,
                                const char* give) {
  return p.numbers(name, field, 2, range, give);
}

/// [plant]: the parameter set, its overrides and the actuator options.
inline bool read_plant_table(TomlFieldReader& rd, const toml::table& t,
                             bench::BenchPlant<double>& plant) {
  if (!rd.only_keys(t, "plant",
                    {"parameters",   "tilt",        "lateral",    "motor_lag", "clamp_tilt",
                     "clamp_thrust", "servo_speed", "a41",        "c",         "mu4",
                     "mu1",          "mu2",         "b2",         "e_tilt",    "L",
                     "f_min",        "f_max",       "motor_pole", "f_hover",   "alpha_min_deg",
                     "alpha_max_deg"})) {
    return false;
  }
  ExperimentTable p(rd, t, "plant");
  ExperimentParameterSet set = ExperimentParameterSet::Identified;
  if (!p.choice("parameters", set, kExperimentParameterNames, true)) return false;
  plant.p = experiment_parameters(set);
  bench::PlantOptions& o = plant.options;
  if (!p.choice("tilt", o.tilt,
                {{"ideal", bench::TiltActuator::Ideal}, {"servo", bench::TiltActuator::Servo}},
                false) ||
      !p.choice("lateral", o.lateral,
                {{"physical", bench::LateralResponse::Physical},
                 {"third_order_6_11", bench::LateralResponse::ThirdOrderFit}},
                false) ||
      !p.flag("motor_lag", o.motor_lag) || !p.flag("clamp_tilt", o.clamp_tilt) ||
      !p.flag("clamp_thrust", o.clamp_thrust)) {
    return false;
  }
  double servo_speed = 1.0;
  if (!p.number("servo_speed", servo_speed, ExperimentRange::positive(""), false,
                "the factor on the servo natural frequency, > 0 (default 1)")) {
    return false;
  }
  plant.p = bench::with_servo_speed(plant.p, servo_speed);
  bench::BenchParameters<double>& b = plant.p;
  using R = ExperimentRange;
  if (!p.number("a41", b.a41, R::any("1/s^2"), false, "a finite number [1/s^2]") ||
      !p.number("c", b.c, R::any("1/s^2"), false, "a finite number [1/s^2]") ||
      !p.number("mu4", b.mu4, R::non_negative("1/s"), false, "a friction >= 0 [1/s]") ||
      !p.number("mu1", b.mu1, R::non_negative("1/s"), false, "a friction >= 0 [1/s]") ||
      !p.number("mu2", b.mu2, R::non_negative("1/s"), false, "a friction >= 0 [1/s]") ||
      !p.number("b2", b.b2, R::positive("1/(N s^2)"), false, "an effectiveness > 0 [1/(N s^2)]") ||
      !p.number("f_hover", b.f_hover, R::positive("N"), false, "the trim thrust > 0 [N]") ||
      !read_parameter_pair(p, "e_tilt", b.e_tilt, R::positive("rad/s^2 per rad"),
                           "2 tilt effectivenesses > 0 [rad/s^2 per rad]") ||
      !read_parameter_pair(p, "L", b.L, R::positive("1/(N s^2)"),
                           "2 thrust torque coefficients > 0 [1/(N s^2)]") ||
      !read_parameter_pair(p, "motor_pole", b.motor_pole, R::positive("1/s"),
                           "2 motor poles > 0 [1/s]") ||
      !read_parameter_pair(p, "f_min", b.f_min, R::non_negative("N"),
                           "2 minimum thrusts >= 0 [N]") ||
      !read_parameter_pair(p, "f_max", b.f_max, R::positive("N"),
                           "2 maximum thrusts > f_min [N]")) {
    return false;
  }
  for (std::size_t i = 0; i < 2; ++i) {
    if (!(b.f_min[i] < b.f_max[i])) {
      return p.fail(p.has("f_max") ? "f_max" : "f_min",
                    tiltctl::detail::format("motor %zu: f_min = %g N is not below f_max = %g N; "
                                            "give f_min < f_max",
                                            i + 1, b.f_min[i], b.f_max[i]));
    }
  }
  const R excursion = R::closed(-90.0, 90.0, "deg");
  if (!p.degree_interval("alpha_min_deg", b.alpha_min, "alpha_max_deg", b.alpha_max, excursion,
                         "the tilt excursion"))
    return false;
  return true;
}

/// [initial]: offsets from the hover state (deg, deg/s).
inline bool read_initial_table(TomlFieldReader& rd, const toml::table& t,
                               bench::PlantVector<double>& x) {
  if (!rd.only_keys(t, "initial",
                    {"theta1_deg", "theta2_deg", "theta4_deg", "theta1_dot_dps", "theta2_dot_dps",
                     "theta4_dot_dps"})) {
    return false;
  }
  ExperimentTable in(rd, t, "initial");
  struct Offset {
    const char* name;
    int state;
    bool angle;
  };
  for (const Offset o : {Offset{"theta1_deg", bench::kPlantTheta1, true},
                         Offset{"theta2_deg", bench::kPlantTheta2, true},
                         Offset{"theta4_deg", bench::kPlantTheta4, true},
                         Offset{"theta1_dot_dps", bench::kPlantTheta1Dot, false},
                         Offset{"theta2_dot_dps", bench::kPlantTheta2Dot, false},
                         Offset{"theta4_dot_dps", bench::kPlantTheta4Dot, false}}) {
    double offset = 0.0;
    const ExperimentRange range =
        o.angle ? ExperimentRange::closed(-180.0, 180.0, "deg") : ExperimentRange::any("deg/s");
    if (!in.degrees(o.name, offset, range, false,
                    o.angle ? "an angle in deg" : "a rate in deg/s")) {
      return false;
    }
    x(o.state) += offset;
  }
  return true;
}

/// [sensors]: encoder resolution, IMU noise and biases.
inline bool read_sensors_table(TomlFieldReader& rd, const toml::table& t,
                               bench::SensorSpec& sensors) {
  if (!rd.only_keys(t, "sensors",
                    {"encoder_counts_per_rev", "theta4_noise_deg", "theta4_bias_deg",
                     "gyro_noise_dps", "gyro_bias_dps"})) {
    return false;
  }
  ExperimentTable s(rd, t, "sensors");
  std::int64_t counts = sensors.encoder_counts_per_rev;
  if (!s.integer("encoder_counts_per_rev", counts, 0, 1000000000, false,
                 "the encoder counts per revolution (4 x lines; 0 = exact angles)")) {
    return false;
  }
  sensors.encoder_counts_per_rev = static_cast<int>(counts);
  using R = ExperimentRange;
  return s.degrees("theta4_noise_deg", sensors.theta4_noise, R::non_negative("deg"), false,
                   "the std of the theta4 angle noise in deg") &&
         s.degrees("theta4_bias_deg", sensors.theta4_bias, R::any("deg"), false,
                   "the theta4 angle bias in deg") &&
         s.degrees("gyro_noise_dps", sensors.gyro_noise, R::non_negative("deg/s"), false,
                   "the std of the gyro noise in deg/s") &&
         s.degrees("gyro_bias_dps", sensors.gyro_bias, R::any("deg/s"), false,
                   "the gyro bias in deg/s");
}

/// Refuses [controller] keys that are unknown, or that belong to another controller type.
inline bool check_controller_keys(TomlFieldReader& rd, const toml::table& t,
                                  bench::ControllerKind kind) {
  static constexpr std::string_view kCommon[] = {"type", "design_parameters"};
  static constexpr std::string_view kWeights[] = {"Q", "R"};  // attitude_lqr, lqt_*
  static constexpr std::string_view kDecoupled[] = {
      "attitude_Q",      "attitude_R",   "altitude_Q",   "altitude_R",
      "prediction",      "mpc_Q",        "mpc_R",        "horizon",
      "control_horizon", "tilt_min_deg", "tilt_max_deg", "tilt_rate_max_deg",
      "state",           "observer_Q",   "observer_R"};
  auto in = [](const auto& list, std::string_view k) {
    for (std::string_view a : list) {
      if (a == k) return true;
    }
    return false;
  };
  const bool decoupled = kind == bench::ControllerKind::Decoupled;
  const std::string type = quote(controller_type_name(kind));
  for (auto&& [k, node] : t) {
    (void)node;
    const std::string_view name = k.str();
    const std::string key = TomlFieldReader::join("controller", name);
    if (in(kCommon, name) || (decoupled ? in(kDecoupled, name) : in(kWeights, name))) continue;
    if (in(kDecoupled, name)) {
      return rd.fail(k.source(), key,
                     "only for type = \"decoupled\" (type is " + type + "); remove it");
    }
    if (in(kWeights, name)) {
      return rd.fail(k.source(), key,
                     "only for type = \"attitude_lqr\", \"lqt_fixed\" or \"lqt_tilt\" (type is "
                     "\"decoupled\", whose weights are attitude_Q/R, altitude_Q/R, mpc_Q/R, "
                     "observer_Q/R)");
    }
    std::string list = "type, design_parameters";
    if (decoupled) {
      for (std::string_view a : kDecoupled) list += ", " + std::string(a);
    } else {
      list += ", Q, R";
    }
    return rd.fail(k.source(), key,
                   "unknown key; the keys allowed here (type = " + type + ") are " + list);
  }
  return true;
}

/// The decoupled controller's keys (Fig 8.1, §8.5).
inline bool read_decoupled_keys(ExperimentTable& c, bench::DecoupledDesign& d) {
  if (!c.weights("attitude_Q", d.attitude.Q, 2, false) ||
      !c.weights("attitude_R", d.attitude.R, 2, true) ||
      !c.weights("altitude_Q", d.altitude_Q, 3, false) ||
      !c.weights("altitude_R", d.altitude_R, 2, true) ||
      !c.choice("prediction", d.prediction,
                {{"eq8_14", bench::LateralPrediction::WithTiltDynamics},
                 {"eq8_10", bench::LateralPrediction::WithoutTiltDynamics}},
                false) ||
      !c.weights("mpc_Q", d.mpc_Q, 2, false) || !c.weights("mpc_R", d.mpc_R, 2, true) ||
      !c.choice("state", d.state,
                {{"observer", bench::StateSource::Observer},
                 {"observer_predictor", bench::StateSource::ObserverPredictor},
                 {"measured", bench::StateSource::Measured}},
                false) ||
      !c.weights("observer_Q", d.observer_Q, 10, false) ||
      !c.weights("observer_R", d.observer_R, 6, true)) {
    return false;
  }
  std::int64_t horizon = d.Nx, control_horizon = d.Nu;
  if (!c.integer("horizon", horizon, 1, 500, false, "the prediction horizon Nx (samples)") ||
      !c.integer("control_horizon", control_horizon, 1, 500, false,
                 "the control horizon Nu, 1..horizon (samples)")) {
    return false;
  }
  if (control_horizon > horizon) {
    return c.fail(c.has("control_horizon") ? "control_horizon" : "horizon",
                  tiltctl::detail::format("control_horizon = %lld is above horizon = %lld; give "
                                          "1 <= control_horizon <= horizon",
                                          static_cast<long long>(control_horizon),
                                          static_cast<long long>(horizon)));
  }
  d.Nx = static_cast<int>(horizon);
  d.Nu = static_cast<int>(control_horizon);
  const ExperimentRange tilt = ExperimentRange::closed(-90.0, 90.0, "deg");
  if (!c.degree_interval("tilt_min_deg", d.alpha_min, "tilt_max_deg", d.alpha_max, tilt,
                         "the tilt limits"))
    return false;
  return c.degrees("tilt_rate_max_deg", d.dalpha_max, ExperimentRange::positive("deg"), false,
                   "the largest tilt change per sample in deg, > 0 (default unlimited)");
}

/// [controller]: the type, the parameter set it is designed on, and its weights.
inline bool read_controller_table(TomlFieldReader& rd, const toml::table& t,
                                  bench::ExperimentSpec& out) {
  ExperimentTable c(rd, t, "controller");
  using K = bench::ControllerKind;
  if (!c.choice("type", out.controller,
                {{"attitude_lqr", K::AttitudeLqr},
                 {"lqt_fixed", K::LqtFixed},
                 {"lqt_tilt", K::LqtTilt},
                 {"decoupled", K::Decoupled}},
                true) ||
      !check_controller_keys(rd, t, out.controller)) {
    return false;
  }
  const bool lqt = out.controller == K::LqtFixed || out.controller == K::LqtTilt;
  ExperimentParameterSet set =
      lqt ? ExperimentParameterSet::LqtDesign : ExperimentParameterSet::Identified;
  if (!c.choice("design_parameters", set, kExperimentParameterNames, false)) return false;
  out.design_parameters = experiment_parameters(set);
  out.attitude.Ts = out.lqt.Ts = out.decoupled.attitude.Ts = out.Ts;
  if (lqt) out.lqt.tilting = out.controller == K::LqtTilt;
  switch (out.controller) {
    case K::AttitudeLqr:
      return c.weights("Q", out.attitude.Q, 2, false) && c.weights("R", out.attitude.R, 2, true);
    case K::LqtFixed:
    case K::LqtTilt:
      return c.weights("Q", out.lqt.Q, 8, false) &&
             c.weights("R", out.lqt.R, out.lqt.tilting ? 4 : 2, true);
    case K::Decoupled:
      return read_decoupled_keys(c, out.decoupled);
  }
  return true;
}

/// One reference list: [[t s, value deg], ...], t >= 0 and strictly ascending.
inline bool read_reference_steps(TomlFieldReader& rd, const toml::table& t, std::string_view name,
                                 std::vector<bench::ReferenceStep>& steps) {
  const toml::node* n = t.get(name);
  if (n == nullptr) return true;
  const std::string key = TomlFieldReader::join("reference", name);
  const toml::array* a = n->as_array();
  if (a == nullptr) {
    return rd.fail(
        n->source(), key,
        std::string("expected an array of steps [[t s, value deg], ...], found ") + toml_kind(*n));
  }
  steps.clear();
  for (std::size_t i = 0; i < a->size(); ++i) {
    const std::string k = key + '[' + std::to_string(i + 1) + ']';
    double step[2] = {};
    if (!rd.numbers_node((*a)[i], k, step)) return false;
    const toml::source_region& where = (*a)[i].source();
    if (!(step[0] >= 0.0)) {
      return rd.fail(
          where, k,
          tiltctl::detail::format("time %g s must be >= 0; give [t s, value deg]", step[0]));
    }
    if (!steps.empty() && !(step[0] > steps.back().t)) {
      return rd.fail(where, k,
                     tiltctl::detail::format("time %g s is not after the previous step's %g s; "
                                             "give the steps in ascending time",
                                             step[0], steps.back().t));
    }
    const std::string bad = ExperimentRange::closed(-180.0, 180.0, "deg").violation(step[1]);
    if (!bad.empty()) return rd.fail(where, k, bad + "; give [t s, value deg]");
    steps.push_back(bench::ReferenceStep{step[0], step[1] * kExperimentRadPerDeg});
  }
  return true;
}

/// [reference]: theta1_deg, theta2_deg.
inline bool read_reference_table(TomlFieldReader& rd, const toml::table& t,
                                 bench::ExperimentSpec& out) {
  if (!rd.only_keys(t, "reference", {"theta1_deg", "theta2_deg"})) return false;
  if (out.controller == bench::ControllerKind::AttitudeLqr && !t.empty()) {
    const auto first = t.begin();
    return rd.fail(first->first.source(), TomlFieldReader::join("reference", first->first.str()),
                   "type = \"attitude_lqr\" tracks no reference (it holds theta4 at 0); remove "
                   "it");
  }
  return read_reference_steps(rd, t, "theta1_deg", out.theta1_reference) &&
         read_reference_steps(rd, t, "theta2_deg", out.theta2_reference);
}

/// The top-level tables of an experiment file.
inline constexpr std::array<std::string_view, 6> kExperimentSections = {
    {"experiment", "plant", "initial", "sensors", "controller", "reference"}};

/// Reads the experiment tables ([experiment], [plant], [initial], [sensors], [controller],
/// [reference]) of a parsed document into `out`; other top-level keys are the caller's to
/// check (parse_experiment refuses them, the bench firmware's configuration adds its own
/// tables). \return false with the first failure in `rd`. Design time.
inline bool read_experiment_sections(TomlFieldReader& rd, const toml::table& root,
                                     bench::ExperimentSpec& out) {
  const toml::table* experiment =
      experiment_section(rd, root, "experiment", true, "with name and duration");
  if (experiment == nullptr || !read_experiment_table(rd, *experiment, out)) return false;
  const toml::table* plant = experiment_section(
      rd, root, "plant", true,
      "with parameters = \"identified\", \"calculated\" or \"lqt_design\"");
  if (plant == nullptr || !read_plant_table(rd, *plant, out.plant)) return false;
  out.initial_state = bench::hover_state(out.plant);
  if (const toml::table* t = experiment_section(rd, root, "initial", false, "")) {
    if (!read_initial_table(rd, *t, out.initial_state)) return false;
  }
  if (!rd.ok()) return false;
  if (const toml::table* t = experiment_section(rd, root, "sensors", false, "")) {
    if (!read_sensors_table(rd, *t, out.sensors)) return false;
  }
  if (!rd.ok()) return false;
  const toml::table* controller = experiment_section(
      rd, root, "controller", true,
      "with type = \"attitude_lqr\", \"lqt_fixed\", \"lqt_tilt\" or \"decoupled\"");
  if (controller == nullptr || !read_controller_table(rd, *controller, out)) return false;
  if (const toml::table* t = experiment_section(rd, root, "reference", false, "")) {
    if (!read_reference_table(rd, *t, out)) return false;
  }
  return rd.ok();
}

}  // namespace detail

// ---------------------------------------------------------------------------------------------

inline Result<bench::ExperimentSpec> parse_experiment(std::string_view text,
                                                      std::string_view file_name) {
  using Out = Result<bench::ExperimentSpec>;
  const std::string source(file_name);
  auto bad = [](const std::string& m) { return Out::failure(Status::InvalidArgument, m); };
  const detail::TomlDocument doc = detail::parse_toml(text, source);
  if (!doc.error.empty()) return bad(doc.error);
  detail::TomlFieldReader rd(source);
  if (!rd.only_keys_in(doc.root, "", detail::kExperimentSections)) return bad(rd.error());
  bench::ExperimentSpec out;
  if (!detail::read_experiment_sections(rd, doc.root, out)) return bad(rd.error());
  return out;
}

inline Result<bench::ExperimentSpec> read_experiment_file(const std::string& path) {
  const Result<std::string> text = detail::read_text_file(path, kExperimentFileLimit);
  if (!text.ok()) return tiltctl::detail::forward_failure<bench::ExperimentSpec>(text);
  return parse_experiment(text.value(), detail::escape_unsafe(path));  
}

}  // namespace tiltctl::io
