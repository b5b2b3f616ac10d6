#pragma once
/// \file
/// The firmware's configuration file (TOML): the experiment (the tables of an experiment file,
/// read by the library's own reader, tiltctl/io/experiment_file.hpp: controller kind and
/// weights, design parameter set, references, Ts and duration; [plant] and [sensors] are what
/// the sim backend simulates) plus the bench's own tables:
///
/// ```toml
/// [pins]                        # docs/board.md §2
/// esc_epwmss = "48302000"       # EHRPWM1: ESC 1 on P9_14 (A), ESC 2 on P9_16 (B)
/// esc_channels = [0, 1]         # 0 = A, 1 = B
/// servo_epwmss = "48304000"     # EHRPWM2: servo 1 on P8_19 (A), servo 2 on P8_13 (B)
/// servo_channels = [0, 1]
/// eqep = "counter"              # "counter" (counter subsystem, 5.x) | "legacy" (tieqep, 4.x)
/// encoder_devices = ["48302180", "48304180"]   # eQEP1 (θ1), eQEP2 (θ2)
/// encoder_signs = [1, 1]        # -1 reverses a count (A and B swapped)
/// i2c_adapter = "4819c000.i2c"  # I2C2 (P9_19/P9_20), or "/dev/i2c-N"
/// i2c_timeout_ms = 20
/// [esc]                         # both ESCs; pulses in µs, 900..2100
/// period_ns = 3333333           # 300 Hz (1000000..25000000)
/// min_pulse_us = 1000           # < max_pulse_us; the thrust fit covers 1000..1700
/// max_pulse_us = 1700           # <= period
/// idle_pulse_us = 1000          # <= min_pulse_us
/// [servo]                       # both tilt servos
/// period_ns = 20000000          # 50 Hz
/// pulse_at_zero_us = [1500, 1500]   # pulse at tilt 0 (the neutral pulse)
/// us_per_deg = [10, 10]         # non-zero; < 0 reverses
/// min_angle_deg = 0             # the mechanism: 0..20 deg (eq 8.34)
/// max_angle_deg = 20
/// min_pulse_us = 900            # 500..2500, < max_pulse_us <= period
/// max_pulse_us = 2100
/// [imu]                         # MPU-6050
/// address = 0x68                # 0x68 (AD0 low) | 0x69
/// dlpf_cfg = 3                  # 0..6 (3: 44/42 Hz)
/// gyro_range_dps = 250          # 250 | 500 | 1000 | 2000
/// accel_range_g = 2             # 2 | 4 | 8 | 16
/// sample_rate_div = 0           # 0..255
/// who_am_i = [0x68, 0x70]       # accepted WHO_AM_I values
/// retries = 2                   # per read, 0..10
/// axis = "x"                    # the IMU axis θ4 turns about: "x" | "y"
/// sign = 1                      # -1: the IMU is mounted reversed
/// q_angle = 0.001               # Kalman tuning (> 0)
/// q_bias = 0.003
/// r_measure = 0.03
/// [run]
/// trim_thrust_N = 1.7           # TRIM (ch. IV), inside the ESC's thrust range
/// arm_time_s = 3.0              # ESC idle before thrust, 0..30
/// trim_time_s = 1.0             # trim held before the warm-up, 0..30
/// warmup_samples = 100          # gyro offset, Kalman settling, encoder zero; 1..10000
/// fault_limit = 5               # K consecutive sensor/actuator faults → safe stop; 1..1000
/// lock_file = "/run/trbc-bench.pid"
/// log_file = "trbc-bench.csv"
/// sched_priority = 80           # SCHED_FIFO priority 1..99, 0 = do not ask
/// lock_memory = true            # mlockall
/// deadline_policy = "skip_ahead"   # "skip_ahead" (keep phase) | "rebase"
/// [gains]                       # optional thesis-style matrix files (io/matrix_io.hpp),
/// attitude_K = "K_att.txt"      # relative to this file; they replace the designed gains:
///                               # attitude_K (2x2), lqt_K_i (Nu x 2), lqt_K_x (Nu x 6),
///                               # altitude_K_i (2x1), altitude_K_x (2x2)
/// ```
///
/// Unknown keys are refused; every error is one line `file:line:col: key "...": what to give`,
/// like the tiltctl tool's. Design time: allocates, never throws, never prints.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <tiltctl/bench/experiment.hpp>
#include <tiltctl/core/result.hpp>
#include <tiltctl/io/detail/text_reader.hpp>
#include <tiltctl/io/detail/toml_reader.hpp>
#include <tiltctl/io/experiment_file.hpp>
#include <tiltctl/io/matrix_io.hpp>

#include "trbc/app/rt_loop.hpp"

namespace trbc::app {

/// One PWM output: EPWMSS base address (hex, "48302000") and channel (0 = A, 1 = B).
struct PwmPinConfig {
  std::string epwmss;
  int channel = 0;
};

/// Which eQEP driver the kernel has.
enum class EqepDriver : std::uint8_t { Counter, Legacy };

/// The pin and device plan (docs/board.md §2).
struct PinConfig {
  std::array<PwmPinConfig, 2> esc{{{"48302000", 0}, {"48302000", 1}}};
  std::array<PwmPinConfig, 2> servo{{{"48304000", 0}, {"48304000", 1}}};
  EqepDriver eqep = EqepDriver::Counter;
  std::array<std::string, 2> encoder{{"48302180", "48304180"}};  ///< θ1, θ2
  std::array<int, 2> encoder_sign{{1, 1}};
  std::string i2c_adapter = "4819c000.i2c";
  int i2c_timeout_ms = 20;
};

/// Both ESCs' frame and pulse limits [ns, µs].
struct EscLimits {
  std::uint64_t period_ns = 3'333'333;
  double min_pulse_us = 1000, max_pulse_us = 1700, idle_pulse_us = 1000;
};

/// Both tilt servos' frame, map and limits.
struct ServoLimits {
  std::uint64_t period_ns = 20'000'000;
  std::array<double, 2> pulse_at_zero_us{{1500, 1500}};   ///< [µs]
  std::array<double, 2> us_per_rad{{572.9578, 572.9578}};  ///< [µs/rad] (10 µs/deg)
  double min_angle = 0, max_angle = 0.3491;                ///< [rad]
  double min_pulse_us = 900, max_pulse_us = 2100;          ///< [µs]
};

/// The MPU-6050 and the θ4 angle filter.
struct ImuConfig {
  int address = 0x68;
  int dlpf_cfg = 3;
  int gyro_range_dps = 250;
  int accel_range_g = 2;
  int sample_rate_div = 0;
  std::vector<int> who_am_i{0x68};
  int retries = 2;
  char axis = 'x';  ///< 'x': θ4 = atan2(a_y, a_z), θ̇4 = g_x; 'y': atan2(−a_x, a_z), g_y
  int sign = 1;
  double q_angle = 0.001, q_bias = 0.003, r_measure = 0.03;
};

/// The run sequence.
struct RunConfig {
  double trim_thrust = 1.7;  ///< [N]
  double arm_time = 3.0;     ///< [s]
  double trim_time = 1.0;    ///< [s]
  int warmup_samples = 100;
  int fault_limit = 5;
  std::string lock_file = "/run/trbc-bench.pid";
  std::string log_file = "trbc-bench.csv";
  int sched_priority = 80;
  bool lock_memory = true;
  DeadlinePolicy deadline_policy = DeadlinePolicy::SkipAhead;
};

/// Gains read from thesis-style matrix files; empty matrices = keep the designed ones.
struct GainOverrides {
  Eigen::MatrixXd attitude_K, lqt_K_i, lqt_K_x, altitude_K_i, altitude_K_x;
  std::vector<std::string> files;  ///< the files read, for the report
};

/// Everything the firmware reads from its file.
struct FirmwareConfig {
  std::string source;                    ///< the file name (messages)
  tiltctl::bench::ExperimentSpec experiment;
  PinConfig pins;
  EscLimits esc;
  ServoLimits servo;
  ImuConfig imu;
  RunConfig run;
  GainOverrides gains;

  /// The RUN samples: duration / Ts, rounded.
  int samples() const noexcept {
    return static_cast<int>(std::lround(experiment.duration / experiment.Ts));
  }
  /// Ts [ns].
  std::int64_t period_ns() const noexcept {
    return static_cast<std::int64_t>(std::llround(experiment.Ts * 1e9));
  }
};

/// Parses configuration text; `file_name` names it in messages, and relative gain-file paths
/// are taken from its directory. \return the configuration, or `InvalidArgument` with one
/// located line. Design time.
inline tiltctl::Result<FirmwareConfig> parse_firmware_config(std::string_view text,
                                                             std::string_view file_name);

/// Configuration files: regular files of at most 1 MiB (tiltctl/io/detail/untrusted_file.hpp);
/// the [gains] matrix files are read as matrix files (64 MiB cap, finite entries).
inline constexpr tiltctl::io::FileLimit kFirmwareConfigLimit{std::size_t{1} << 20,
                                                            "configuration files"};

/// Reads and parses the file at `path` (a regular file within kFirmwareConfigLimit). Design
/// time.
inline tiltctl::Result<FirmwareConfig> read_firmware_config(const std::string& path);

// ---------------------------------------------------------------------------------------------

namespace detail {

namespace tio = tiltctl::io::detail;
using tio::ExperimentRange;
using tio::ExperimentTable;
using tio::TomlFieldReader;

/// The top-level tables of a firmware configuration: the experiment's and the bench's.
inline constexpr std::array<std::string_view, 12> kFirmwareSections = {
    {"experiment", "plant", "initial", "sensors", "controller", "reference", "pins", "esc",
     "servo", "imu", "run", "gains"}};

inline bool is_hex_address(const std::string& s) {
  std::size_t i = s.compare(0, 2, "0x") == 0 || s.compare(0, 2, "0X") == 0 ? 2 : 0;
  if (s.size() - i != 8) return false;
  for (; i < s.size(); ++i) {
    const char c = s[i];
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F')))
      return false;
  }
  return true;
}

/// The EPWMSS address without a 0x prefix, lower case.
inline std::string hex_address(std::string s) {
  if (s.compare(0, 2, "0x") == 0 || s.compare(0, 2, "0X") == 0) s.erase(0, 2);
  for (char& c : s)
    if (c >= 'A' && c <= 'F') c = static_cast<char>(c - 'A' + 'a');
  return s;
}

/// An array of `N` integers in [lo, hi] (any of `allowed` when given).
template <std::size_t N>
bool int_array(ExperimentTable& t, std::string_view name, std::array<int, N>& out, int lo, int hi,
               const std::string& give) {
  std::array<double, N> v{};
  for (std::size_t i = 0; i < N; ++i) v[i] = out[i];
  if (!t.numbers(name, v, N, ExperimentRange::closed(lo, hi, ""), give)) return false;
  for (std::size_t i = 0; i < N; ++i) {
    if (v[i] != std::floor(v[i])) return t.fail(name, "entries must be integers; give " + give);
    out[i] = static_cast<int>(v[i]);
  }
  return true;
}

/// An integer in [lo, hi].
inline bool int_key(ExperimentTable& t, std::string_view name, int& out, int lo, int hi,
                    const std::string& give) {
  std::int64_t v = out;
  if (!t.integer(name, v, lo, hi, false, give)) return false;
  out = static_cast<int>(v);
  return true;
}

/// An integer that must be one of `options`.
inline bool int_choice(ExperimentTable& t, std::string_view name, int& out,
                       std::initializer_list<int> options) {
  std::string list;
  for (const int o : options) list += (list.empty() ? "" : ", ") + std::to_string(o);
  std::int64_t v = out;
  if (!t.integer(name, v, -1000000, 1000000, false, list)) return false;
  for (const int o : options) {
    if (v == o) {
      out = o;
      return true;
    }
  }
  return t.fail(name, "value " + std::to_string(v) + " is not one of " + list);
}

/// A period in ns within [lo, hi].
inline bool period_key(ExperimentTable& t, std::string_view name, std::uint64_t& out,
                       std::int64_t lo, std::int64_t hi, const std::string& give) {
  std::int64_t v = static_cast<std::int64_t>(out);
  if (!t.integer(name, v, lo, hi, false, give)) return false;
  out = static_cast<std::uint64_t>(v);
  return true;
}

/// A PWM module key and its two channel numbers.
inline bool pwm_pair(ExperimentTable& p, const char* module_key, const char* channels_key,
                     std::array<PwmPinConfig, 2>& pins) {
  std::string module = pins[0].epwmss;
  if (!p.text(module_key, module, false, "")) return false;
  if (!is_hex_address(module)) {
    return p.fail(module_key, tiltctl::io::detail::quote(module) +
                                  " is not an EPWMSS address; give 8 hex digits such as "
                                  "\"48302000\" (EHRPWM1) or \"48304000\" (EHRPWM2)");
  }
  std::array<int, 2> ch{{pins[0].channel, pins[1].channel}};
  if (!int_array(p, channels_key, ch, 0, 1, "2 channels, 0 (A) or 1 (B)")) return false;
  if (ch[0] == ch[1])
    return p.fail(channels_key, "both outputs on channel " + std::to_string(ch[0]) +
                                    "; give two different channels, e.g. [0, 1]");
  for (std::size_t i = 0; i < 2; ++i) pins[i] = PwmPinConfig{hex_address(module), ch[i]};
  return true;
}

inline bool read_pins(TomlFieldReader& rd, const toml::table& t, PinConfig& pins) {
  if (!rd.only_keys(t, "pins",
                    {"esc_epwmss", "esc_channels", "servo_epwmss", "servo_channels", "eqep",
                     "encoder_devices", "encoder_signs", "i2c_adapter", "i2c_timeout_ms"}))
    return false;
  ExperimentTable p(rd, t, "pins");
  if (!pwm_pair(p, "esc_epwmss", "esc_channels", pins.esc) ||
      !pwm_pair(p, "servo_epwmss", "servo_channels", pins.servo))
    return false;
  if (pins.esc[0].epwmss == pins.servo[0].epwmss) {
    return p.fail(p.has("servo_epwmss") ? "servo_epwmss" : "esc_epwmss",
                  "ESCs (300 Hz) and servos (50 Hz) on the same EHRPWM module " +
                      pins.esc[0].epwmss +
                      ": both channels of a module share one period; give two modules");
  }
  if (!p.choice("eqep", pins.eqep, {{"counter", EqepDriver::Counter}, {"legacy", EqepDriver::Legacy}},
                false))
    return false;
  if (const toml::node* n = p.node("encoder_devices")) {
    const toml::array* a = n->as_array();
    if (a == nullptr || a->size() != 2 || !(*a)[0].is_string() || !(*a)[1].is_string()) {
      return p.fail("encoder_devices",
                    "expected 2 strings (the eQEP of θ1, of θ2), e.g. [\"48302180\", "
                    "\"48304180\"]");
    }
    for (std::size_t i = 0; i < 2; ++i) {
      pins.encoder[i] = *(*a)[i].value<std::string>();
      if (pins.encoder[i].empty())
        return p.fail("encoder_devices", "an empty device name; give the eQEP address");
    }
  }
  if (!int_array(p, "encoder_signs", pins.encoder_sign, -1, 1, "2 signs, 1 or -1")) return false;
  for (const int s : pins.encoder_sign)
    if (s == 0) return p.fail("encoder_signs", "a sign of 0; give 1 or -1");
  if (!p.text("i2c_adapter", pins.i2c_adapter, false, "")) return false;
  if (pins.i2c_adapter.empty())
    return p.fail("i2c_adapter", "empty; give \"4819c000.i2c\" (I2C2) or \"/dev/i2c-N\"");
  return int_key(p, "i2c_timeout_ms", pins.i2c_timeout_ms, 10, 1000,
                 "the I2C timeout in ms, 10..1000");
}

/// A pulse in µs within [900, 2100] (ESC) or the range given.
inline bool pulse_key(ExperimentTable& t, std::string_view name, double& us, double lo,
                      double hi) {
  return t.number(name, us, ExperimentRange::closed(lo, hi, "us"), false,
                  tiltctl::detail::format("a pulse in us within [%g, %g]", lo, hi));
}

// A pulse range [min, max] of an output: min < max, and max inside the PWM period.
inline bool pulse_range_fits(ExperimentTable& s, double min_us, double max_us,
                             std::uint64_t period_ns) {
  if (!(min_us < max_us)) {
    return s.fail(s.has("max_pulse_us") ? "max_pulse_us" : "min_pulse_us",
                  tiltctl::detail::format("min_pulse_us = %g is not below max_pulse_us = %g; give "
                                          "min < max",
                                          min_us, max_us));
  }
  if (max_us * 1000.0 > static_cast<double>(period_ns)) {
    return s.fail("max_pulse_us", tiltctl::detail::format(
                                      "max_pulse_us = %g is longer than the period (%g us); give "
                                      "a pulse <= period",
                                      max_us, static_cast<double>(period_ns) * 1e-3));
  }
  return true;
}

inline bool read_esc(TomlFieldReader& rd, const toml::table& t, EscLimits& e) {
  if (!rd.only_keys(t, "esc", {"period_ns", "min_pulse_us", "max_pulse_us", "idle_pulse_us"}))
    return false;
  ExperimentTable s(rd, t, "esc");
  if (!period_key(s, "period_ns", e.period_ns, 1'000'000, 25'000'000,
                  "the ESC frame in ns, 1000000..25000000 (3333333: 300 Hz)") ||
      !pulse_key(s, "min_pulse_us", e.min_pulse_us, 900, 2100) ||
      !pulse_key(s, "max_pulse_us", e.max_pulse_us, 900, 2100) ||
      !pulse_key(s, "idle_pulse_us", e.idle_pulse_us, 900, 2100))
    return false;
  if (!pulse_range_fits(s, e.min_pulse_us, e.max_pulse_us, e.period_ns)) return false;
  if (e.idle_pulse_us > e.min_pulse_us) {
    return s.fail("idle_pulse_us",
                  tiltctl::detail::format("idle_pulse_us = %g is above min_pulse_us = %g: idle "
                                          "would spin the motor; give idle <= min",
                                          e.idle_pulse_us, e.min_pulse_us));
  }
  return true;
}

inline bool read_servo(TomlFieldReader& rd, const toml::table& t, ServoLimits& v) {
  if (!rd.only_keys(t, "servo",
                    {"period_ns", "pulse_at_zero_us", "us_per_deg", "min_angle_deg",
                     "max_angle_deg", "min_pulse_us", "max_pulse_us"}))
    return false;
  ExperimentTable s(rd, t, "servo");
  constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;
  std::array<double, 2> us_per_deg{{v.us_per_rad[0] * kRadPerDeg, v.us_per_rad[1] * kRadPerDeg}};
  if (!period_key(s, "period_ns", v.period_ns, 2'600'000, 40'000'000,
                  "the servo frame in ns, 2600000..40000000 (20000000: 50 Hz)") ||
      !s.numbers("pulse_at_zero_us", v.pulse_at_zero_us, 2,
                 ExperimentRange::closed(500, 2500, "us"), "2 pulses in us within [500, 2500]") ||
      !s.numbers("us_per_deg", us_per_deg, 2, ExperimentRange::closed(-100, 100, "us/deg"),
                 "2 slopes in us/deg, non-zero, within [-100, 100]") ||
      !s.degree_interval("min_angle_deg", v.min_angle, "max_angle_deg", v.max_angle,
                         ExperimentRange::closed(-90, 90, "deg"), "the tilt range") ||
      !pulse_key(s, "min_pulse_us", v.min_pulse_us, 500, 2500) ||
      !pulse_key(s, "max_pulse_us", v.max_pulse_us, 500, 2500))
    return false;
  for (std::size_t i = 0; i < 2; ++i) {
    if (us_per_deg[i] == 0.0) return s.fail("us_per_deg", "a slope of 0; give a non-zero slope");
    v.us_per_rad[i] = us_per_deg[i] / kRadPerDeg;
  }
  if (!pulse_range_fits(s, v.min_pulse_us, v.max_pulse_us, v.period_ns)) return false;
  for (std::size_t i = 0; i < 2; ++i) {
    for (const double a : {v.min_angle, v.max_angle, 0.0}) {
      const double us = v.pulse_at_zero_us[i] + v.us_per_rad[i] * a;
      if (us < v.min_pulse_us - 1e-9 || us > v.max_pulse_us + 1e-9) {
        return s.fail(s.has("pulse_at_zero_us") ? "pulse_at_zero_us" : "us_per_deg",
                      tiltctl::detail::format(
                          "servo %zu: tilt %g deg needs a %g us pulse, outside [min_pulse_us, "
                          "max_pulse_us] = [%g, %g]; give a map and limits that agree",
                          i + 1, a / kRadPerDeg, us, v.min_pulse_us, v.max_pulse_us));
      }
    }
  }
  return true;
}

inline bool read_imu(TomlFieldReader& rd, const toml::table& t, ImuConfig& m) {
  if (!rd.only_keys(t, "imu",
                    {"address", "dlpf_cfg", "gyro_range_dps", "accel_range_g", "sample_rate_div",
                     "who_am_i", "retries", "axis", "sign", "q_angle", "q_bias", "r_measure"}))
    return false;
  ExperimentTable s(rd, t, "imu");
  if (!int_choice(s, "address", m.address, {0x68, 0x69}) ||
      !int_key(s, "dlpf_cfg", m.dlpf_cfg, 0, 6, "the DLPF_CFG value 0..6 (3: 44/42 Hz)") ||
      !int_choice(s, "gyro_range_dps", m.gyro_range_dps, {250, 500, 1000, 2000}) ||
      !int_choice(s, "accel_range_g", m.accel_range_g, {2, 4, 8, 16}) ||
      !int_key(s, "sample_rate_div", m.sample_rate_div, 0, 255, "SMPLRT_DIV 0..255") ||
      !int_key(s, "retries", m.retries, 0, 10, "the retries per read, 0..10"))
    return false;
  if (const toml::node* n = s.node("who_am_i")) {
    const toml::array* a = n->as_array();
    if (a == nullptr || a->empty() || a->size() > 8)
      return s.fail("who_am_i", "expected an array of 1..8 register values, e.g. [0x68, 0x70]");
    m.who_am_i.clear();
    for (std::size_t i = 0; i < a->size(); ++i) {
      const auto* v = (*a)[i].as_integer();
      if (v == nullptr || v->get() < 0 || v->get() > 255)
        return s.fail("who_am_i", "entries must be integers 0..255 (0x00..0xff)");
      m.who_am_i.push_back(static_cast<int>(v->get()));
    }
  }
  if (!s.choice("axis", m.axis, {{"x", 'x'}, {"y", 'y'}}, false)) return false;
  if (!int_choice(s, "sign", m.sign, {1, -1})) return false;
  const auto positive = ExperimentRange::positive("");
  return s.number("q_angle", m.q_angle, positive, false, "a process noise > 0") &&
         s.number("q_bias", m.q_bias, positive, false, "a process noise > 0") &&
         s.number("r_measure", m.r_measure, positive, false, "a measurement noise > 0");
}

inline bool read_run(TomlFieldReader& rd, const toml::table& t, RunConfig& r) {
  if (!rd.only_keys(t, "run",
                    {"trim_thrust_N", "arm_time_s", "trim_time_s", "warmup_samples",
                     "fault_limit", "lock_file", "log_file", "sched_priority", "lock_memory",
                     "deadline_policy"}))
    return false;
  ExperimentTable s(rd, t, "run");
  if (!s.number("trim_thrust_N", r.trim_thrust, {0.0, true, 5.0, false, "N"}, false,
                "the trim thrust per motor in N (ch. IV: 1.7)") ||
      !s.number("arm_time_s", r.arm_time, ExperimentRange::closed(0, 30, "s"), false,
                "the ESC idle time in s, 0..30") ||
      !s.number("trim_time_s", r.trim_time, ExperimentRange::closed(0, 30, "s"), false,
                "the trim time in s, 0..30") ||
      !int_key(s, "warmup_samples", r.warmup_samples, 1, 10000,
               "the warm-up samples, 1..10000 (ch. IV: 100)") ||
      !int_key(s, "fault_limit", r.fault_limit, 1, 1000,
               "the consecutive faults that stop the run, 1..1000") ||
      !s.text("lock_file", r.lock_file, false, "") || !s.text("log_file", r.log_file, false, "") ||
      !int_key(s, "sched_priority", r.sched_priority, 0, 99,
               "the SCHED_FIFO priority 1..99, or 0 for normal scheduling") ||
      !s.flag("lock_memory", r.lock_memory) ||
      !s.choice("deadline_policy", r.deadline_policy,
                {{"skip_ahead", DeadlinePolicy::SkipAhead}, {"rebase", DeadlinePolicy::Rebase}},
                false))
    return false;
  if (r.lock_file.empty()) return s.fail("lock_file", "empty; give the lock file's path");
  if (r.log_file.empty()) return s.fail("log_file", "empty; give the log file's path");
  return true;
}

/// A gain file key: reads the matrix (rows x cols) relative to `dir`.
inline bool read_gain(ExperimentTable& g, std::string_view name, const std::string& dir,
                      Eigen::Index rows, Eigen::Index cols, Eigen::MatrixXd& out,
                      std::vector<std::string>& files) {
  if (!g.has(name)) return true;
  std::string path;
  if (!g.text(name, path, false, "")) return false;
  if (path.empty()) return g.fail(name, "empty; give a matrix file's path");
  if (path[0] != '/' && !dir.empty()) path = dir + "/" + path;
  tiltctl::io::MatrixReadOptions opt;
  opt.expected_rows = rows;
  opt.expected_cols = cols;
  opt.allow_non_finite = false;
  const auto m = tiltctl::io::read_matrix<double>(path, opt);
  if (!m.ok()) return g.fail(name, m.message());
  out = m.value();
  files.push_back(path);
  return true;
}

inline bool read_gains(TomlFieldReader& rd, const toml::table& t, const std::string& dir,
                       tiltctl::bench::ControllerKind kind, GainOverrides& gains) {
  if (!rd.only_keys(t, "gains",
                    {"attitude_K", "lqt_K_i", "lqt_K_x", "altitude_K_i", "altitude_K_x"}))
    return false;
  ExperimentTable g(rd, t, "gains");
  using K = tiltctl::bench::ControllerKind;
  const bool lqt = kind == K::LqtFixed || kind == K::LqtTilt;
  const Eigen::Index nu = kind == K::LqtTilt ? 4 : 2;
  const std::string type = tiltctl::io::controller_type_name(kind);
  for (const char* k : {"lqt_K_i", "lqt_K_x"})
    if (!lqt && g.has(k)) return g.fail(k, "only for the LQT controllers (type is \"" + type + "\")");
  for (const char* k : {"altitude_K_i", "altitude_K_x"})
    if (kind != K::Decoupled && g.has(k))
      return g.fail(k, "only for type = \"decoupled\" (type is \"" + type + "\")");
  if (lqt && g.has("attitude_K"))
    return g.fail("attitude_K", "not for the LQT controllers (type is \"" + type + "\")");
  return read_gain(g, "attitude_K", dir, 2, 2, gains.attitude_K, gains.files) &&
         read_gain(g, "lqt_K_i", dir, nu, 2, gains.lqt_K_i, gains.files) &&
         read_gain(g, "lqt_K_x", dir, nu, 6, gains.lqt_K_x, gains.files) &&
         read_gain(g, "altitude_K_i", dir, 2, 1, gains.altitude_K_i, gains.files) &&
         read_gain(g, "altitude_K_x", dir, 2, 2, gains.altitude_K_x, gains.files);
}

/// The table `name` (nullptr when absent or not a table; the latter recorded in `rd`).
inline const toml::table* firmware_section(TomlFieldReader& rd, const toml::table& root,
                                           std::string_view name) {
  return tio::experiment_section(rd, root, name, false, "");
}

/// The bench cannot measure the servo states (§8.2): "measured" only exists in simulation.
inline bool check_bench_controller(TomlFieldReader& rd, const toml::table& root,
                                   const tiltctl::bench::ExperimentSpec& e) {
  if (e.controller == tiltctl::bench::ControllerKind::Decoupled &&
      e.decoupled.state == tiltctl::bench::StateSource::Measured) {
    const toml::node* n = root.at_path("controller.state").node();
    return rd.fail(n != nullptr ? n->source() : root.source(), "controller.state",
                   "\"measured\" needs the servo states, which the bench cannot measure (§8.2); "
                   "give \"observer\" or \"observer_predictor\"");
  }
  if (e.sensors.encoder_counts_per_rev == 0) {
    const toml::node* n = root.at_path("sensors.encoder_counts_per_rev").node();
    return rd.fail(n != nullptr ? n->source() : root.source(), "sensors.encoder_counts_per_rev",
                   "0 (exact angles) is for library simulations; the bench's encoders count: "
                   "give 4000 (1000 ppr x 4)");
  }
  return true;
}

/// The directory part of a path ("" for a bare file name).
inline std::string directory_of(std::string_view path) {
  const std::size_t slash = path.rfind('/');
  if (slash == std::string_view::npos) return {};
  return std::string(path.substr(0, slash == 0 ? 1 : slash));
}

}  // namespace detail

inline tiltctl::Result<FirmwareConfig> parse_firmware_config(std::string_view text,
                                                             std::string_view file_name) {
  using Out = tiltctl::Result<FirmwareConfig>;
  // Messages show the name escaped; gain paths are taken from the directory of `file_name`.
  const std::string source = tiltctl::io::detail::escape_unsafe(file_name);
  auto bad = [](const std::string& m) {
    return Out::failure(tiltctl::Status::InvalidArgument, m);
  };
  const tiltctl::io::detail::TomlDocument doc = tiltctl::io::detail::parse_toml(text, source);
  if (!doc.error.empty()) return bad(doc.error);
  const toml::table& root = doc.root;
  detail::TomlFieldReader rd(source);
  if (!rd.only_keys_in(root, "", detail::kFirmwareSections)) return bad(rd.error());
  FirmwareConfig out;
  out.source = source;
  if (!tiltctl::io::detail::read_experiment_sections(rd, root, out.experiment) ||
      !detail::check_bench_controller(rd, root, out.experiment))
    return bad(rd.error());
  if (const toml::table* t = detail::firmware_section(rd, root, "pins")) {
    if (!detail::read_pins(rd, *t, out.pins)) return bad(rd.error());
  }
  if (const toml::table* t = detail::firmware_section(rd, root, "esc")) {
    if (!detail::read_esc(rd, *t, out.esc)) return bad(rd.error());
  }
  if (const toml::table* t = detail::firmware_section(rd, root, "servo")) {
    if (!detail::read_servo(rd, *t, out.servo)) return bad(rd.error());
  }
  if (const toml::table* t = detail::firmware_section(rd, root, "imu")) {
    if (!detail::read_imu(rd, *t, out.imu)) return bad(rd.error());
  }
  if (const toml::table* t = detail::firmware_section(rd, root, "run")) {
    if (!detail::read_run(rd, *t, out.run)) return bad(rd.error());
  }
  if (const toml::table* t = detail::firmware_section(rd, root, "gains")) {
    if (!detail::read_gains(rd, *t, detail::directory_of(file_name), out.experiment.controller,
                            out.gains))
      return bad(rd.error());
  }
  if (!rd.ok()) return bad(rd.error());
  return out;
}

inline tiltctl::Result<FirmwareConfig> read_firmware_config(const std::string& path) {
  const tiltctl::Result<std::string> text =
      tiltctl::io::detail::read_text_file(path, kFirmwareConfigLimit);
  if (!text.ok()) return tiltctl::detail::forward_failure<FirmwareConfig>(text);
  return parse_firmware_config(text.value(), path);
}

}  // namespace trbc::app
