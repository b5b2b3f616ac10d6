// trbc-bench: the firmware of the TRBC test bench (thesis ch. IV), on the BeagleBone or on a PC
// against the simulated bench. docs/firmware.md is the manual.
//
//   trbc-bench --config FILE [--backend linux|fake:DIR|sim] [--dry-run] [--self-test]
//              [--log FILE] [--lock FILE] [--duration S] [--realtime] [--json] [--force]
//
// Exit codes: 0 the run completed (or the self-test / dry run passed); 1 the run did not
// complete (fault stop, stop request, self-test failure, a device that cannot be opened, the
// lock held by another instance; the log is still written when the run had started);
// 2 bad configuration or command line (one line `file:line:col: key "...": ...`), a log file
// that cannot be opened for writing (found at start-up, before any device is touched; also
// with --dry-run), or gain files whose loop on the design model has spectral radius >= 1
// (trbc/app/gain_check.hpp; --force runs them with a warning).

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include <tiltctl/io/detail/quoted_string.hpp>
#include <tiltctl/version.hpp>

#include "common/parse_command_line.hpp"
#include "trbc/app/bench_app.hpp"
#include "trbc/app/bench_drivers.hpp"
#include "trbc/app/config.hpp"
#include "trbc/app/gain_check.hpp"
#include "trbc/app/pid_lock.hpp"
#include "trbc/app/realtime.hpp"
#include "trbc/app/signals.hpp"
#include "trbc/posix/i2c_dev.hpp"
#include "trbc/posix/posix_clock.hpp"
#include "trbc/posix/posix_sysfs.hpp"
#include "trbc/sim/sim_bench.hpp"
#include "trbc/sim/sim_mpu6050.hpp"

namespace {

enum ExitCode : int { kExitOk = 0, kExitFailure = 1, kExitBadInput = 2 };

struct Options {
  std::string config;
  std::string backend = "linux";
  bool dry_run = false;
  bool self_test = false;
  std::string log;
  std::string lock;
  double duration = 0;
  bool realtime = false;
  bool json = false;
  bool force = false;
};

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}
std::string json_string(const std::string& s) { return tiltctl::io::detail::quoted_string(s); }
const char* json_bool(bool b) { return b ? "true" : "false"; }

void error(const std::string& m) { std::fprintf(stderr, "trbc-bench: %s\n", m.c_str()); }
void warning(const std::string& m) { std::fprintf(stderr, "trbc-bench: warning: %s\n", m.c_str()); }

/// The backend's devices: a sysfs tree, an I2C bus, a clock (and the simulated bench).
struct Backend {
  std::string name;
  std::unique_ptr<trbc::sim::SimBench> sim;
  std::unique_ptr<trbc::posix::PosixSysfs> posix_sysfs;
  std::unique_ptr<trbc::posix::I2cDev> i2c;
  std::unique_ptr<trbc::sim::SimMpu6050> resting_imu;  // fake: an IMU at rest
  std::unique_ptr<trbc::posix::PosixClock> posix_clock;
  trbc::hal::Sysfs* sysfs = nullptr;
  trbc::hal::I2cBus* bus = nullptr;
  trbc::hal::Clock* clock = nullptr;
  std::chrono::milliseconds udev_delay{600};
};

/// Opens the backend; "" or the error.
std::string open_backend(const Options& o, const trbc::app::FirmwareConfig& cfg, Backend& b) {
  const auto* stop = trbc::app::stop_flag();
  if (o.backend == "sim") {
    trbc::sim::SimBenchOptions so;
    so.realtime = o.realtime;
    auto s = trbc::sim::SimBench::make(cfg, so, stop);
    if (!s.ok()) return s.message();
    b.sim = std::move(s.value());
    b.sysfs = &b.sim->sysfs();
    b.bus = &b.sim->imu();
    b.clock = &b.sim->clock();
    b.udev_delay = std::chrono::milliseconds(0);
    b.name = "sim";
    return {};
  }
  const bool fake = o.backend.compare(0, 5, "fake:") == 0;
  if (o.backend != "linux" && !fake) return {};
  const std::string root = fake ? o.backend.substr(5) : "/";
  b.posix_sysfs = std::make_unique<trbc::posix::PosixSysfs>(root);
  b.sysfs = b.posix_sysfs.get();
  b.posix_clock = std::make_unique<trbc::posix::PosixClock>(stop);
  b.clock = b.posix_clock.get();
  if (fake) {
    // A directory tree cannot hold an i2c-dev character device: the IMU is simulated at rest.
    b.resting_imu = std::make_unique<trbc::sim::SimMpu6050>(
        static_cast<std::uint8_t>(cfg.imu.address),
        static_cast<std::uint8_t>(cfg.imu.who_am_i.front()));
    trbc::devices::ImuSample rest;
    rest.accel[2] = trbc::devices::mpu6050_g;
    rest.temperature = 25;
    b.resting_imu->set_truth(rest);
    b.bus = b.resting_imu.get();
    b.udev_delay = std::chrono::milliseconds(0);
    b.name = "fake";
  } else {
    auto dev = trbc::posix::I2cDev::open(root, cfg.pins.i2c_adapter, cfg.pins.i2c_timeout_ms);
    if (!dev.ok()) return dev.message();
    b.i2c = std::make_unique<trbc::posix::I2cDev>(std::move(dev.value()));
    b.bus = b.i2c.get();
    b.name = "linux";
  }
  return {};
}

void print_plan(const trbc::app::FirmwareConfig& cfg, const tiltctl::bench::BenchController& c,
                const std::vector<trbc::app::GainLoopCheck>& gain_loops) {
  const auto& p = cfg.pins;
  std::printf("config %s: %s, Ts %.4g s, N %d samples (%.4g s)\n", cfg.source.c_str(),
              tiltctl::io::controller_type_name(c.kind), cfg.experiment.Ts, cfg.samples(),
              cfg.experiment.duration);
  std::printf("ESC   EHRPWM %s ch %d/%d, %llu ns, %g..%g us (idle %g us)\n", p.esc[0].epwmss.c_str(),
              p.esc[0].channel, p.esc[1].channel,
              static_cast<unsigned long long>(cfg.esc.period_ns), cfg.esc.min_pulse_us,
              cfg.esc.max_pulse_us, cfg.esc.idle_pulse_us);
  std::printf("servo EHRPWM %s ch %d/%d, %llu ns, %g..%g us\n", p.servo[0].epwmss.c_str(),
              p.servo[0].channel, p.servo[1].channel,
              static_cast<unsigned long long>(cfg.servo.period_ns), cfg.servo.min_pulse_us,
              cfg.servo.max_pulse_us);
  std::printf("eQEP  %s: %s, %s; IMU %s @0x%02x\n",
              p.eqep == trbc::app::EqepDriver::Counter ? "counter" : "legacy",
              p.encoder[0].c_str(), p.encoder[1].c_str(), p.i2c_adapter.c_str(), cfg.imu.address);
  std::printf("run   trim %.3g N, arm %.3g s, trim %.3g s, warm-up %d, fault limit %d, log %s, "
              "lock %s\n",
              cfg.run.trim_thrust, cfg.run.arm_time, cfg.run.trim_time, cfg.run.warmup_samples,
              cfg.run.fault_limit, cfg.run.log_file.c_str(), cfg.run.lock_file.c_str());
  for (const auto& f : cfg.gains.files) std::printf("gains %s\n", f.c_str());
  for (const auto& l : gain_loops)
    std::printf("gains %s loop: spectral radius %.6g on the design model (%s)\n", l.loop.c_str(),
                l.spectral_radius, l.stable() ? "stable" : "NOT STABLE");
}

/// RMS of the logged (encoder) θ − reference [rad]; index 0: θ1, 1: θ2.
double logged_rms(const trbc::app::RunLog& log, int which) {
  if (log.size() == 0) return 0;
  double s = 0;
  for (std::size_t i = 0; i < log.size(); ++i) {
    const auto& r = log[i];
    const double e = which == 0 ? r.theta1 - r.theta1_ref : r.theta2 - r.theta2_ref;
    s += e * e;
  }
  return std::sqrt(s / static_cast<double>(log.size()));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"trbc-bench: the TRBC test bench firmware (BeagleBone, or a simulated bench)",
               "trbc-bench"};
  app.set_version_flag("--version", std::string(tiltctl::version_string()));
  Options o;
  app.add_option("--config", o.config, "the configuration file (TOML, docs/firmware.md)")
      ->required();
  app.add_option("--backend", o.backend,
                 "linux (the board's /sys and /dev), fake:DIR (the drivers on a directory tree, "
                 "IMU simulated at rest) or sim (the simulated bench)")
      ->capture_default_str();
  app.add_flag("--dry-run", o.dry_run,
               "read the configuration, design the controller and print the plan; touch no "
               "device");
  app.add_flag("--self-test", o.self_test,
               "open the devices and run the self-test (outputs at idle/neutral, then off)");
  app.add_option("--log", o.log, "the CSV log (default: run.log_file)");
  app.add_option("--lock", o.lock, "the lock file (default: run.lock_file)");
  app.add_option("--duration", o.duration, "override experiment.duration [s]")
      ->check(CLI::Range(1e-6, 3600.0));
  app.add_flag("--realtime", o.realtime,
               "sim: pace the simulated bench on the wall clock (so signals can stop it)");
  app.add_flag("--json", o.json, "print the report as one JSON object on stdout");
  app.add_flag("--force", o.force,
               "run gain files even when their loop on the design model is not stable "
               "(spectral radius >= 1; a warning instead of exit 2)");
  if (const auto exit_code = tiltctl_examples::parse_command_line(app, argc, argv, "trbc-bench",
                                                                    kExitBadInput))
    return *exit_code;
  if (o.backend != "sim" && o.backend != "linux" &&
      !(o.backend.compare(0, 5, "fake:") == 0 && o.backend.size() > 5)) {
    error("--backend " + o.backend + ": give linux, fake:DIR or sim (see --help)");
    return kExitBadInput;
  }
  if (o.realtime && o.backend != "sim") {
    error("--realtime paces the simulated bench; it needs --backend sim");
    return kExitBadInput;
  }

  // Configuration.
  auto read = trbc::app::read_firmware_config(o.config);
  if (!read.ok()) {
    error(read.message());
    return kExitBadInput;
  }
  trbc::app::FirmwareConfig cfg = std::move(read.value());
  if (!o.log.empty()) cfg.run.log_file = o.log;
  if (!o.lock.empty()) cfg.run.lock_file = o.lock;
  if (o.duration > 0) {
    if (o.duration < cfg.experiment.Ts) {
      error("--duration " + json_number(o.duration) + " is shorter than Ts; give >= Ts");
      return kExitBadInput;
    }
    cfg.experiment.duration = o.duration;
  }

  // Start-up checks, before any device is touched. The controller as it will run: designed,
  // then the gain files applied; loaded gains must stabilise their design model.
  auto designed = tiltctl::bench::make_bench_controller(cfg.experiment);
  if (!designed.ok()) {
    error(o.config + ": " + designed.message());
    return kExitFailure;
  }
  trbc::app::detail::apply_gain_overrides(cfg.gains, designed.value());
  const auto gain_loops = trbc::app::check_loaded_gains(cfg, designed.value());
  if (const trbc::app::GainLoopCheck* bad_gain = trbc::app::first_unstable(gain_loops)) {
    if (!o.force) {
      error(trbc::app::unstable_gain_message(*bad_gain) + "; refused (--force runs them anyway)");
      return kExitBadInput;
    }
    warning(trbc::app::unstable_gain_message(*bad_gain) + "; running them (--force)");
  }

  if (o.dry_run) {
    const std::string log_error = trbc::app::LogFile::probe(cfg.run.log_file);
    if (!log_error.empty()) {
      error(log_error + "; give a writable --log or run.log_file");
      return kExitBadInput;
    }
    print_plan(cfg, designed.value(), gain_loops);
    std::printf("dry run: configuration and controller OK; no device touched\n");
    return kExitOk;
  }

  const auto installed = trbc::app::install_stop_signals();
  if (!installed.ok()) warning(installed.message());

  // One instance per set of outputs.
  auto lock = trbc::app::PidLock::acquire(cfg.run.lock_file);
  if (!lock.ok()) {
    error(lock.message());
    return kExitFailure;
  }

  // The log, opened (and its disk space reserved) before any device: a log that cannot be
  // written is found now, not after the run. The self-test writes none.
  trbc::app::LogFile log_file;
  if (!o.self_test) {
    const auto rows = static_cast<std::uint64_t>(cfg.samples());
    auto opened = trbc::app::LogFile::open(
        cfg.run.log_file, (rows + 1) * trbc::app::LogFile::kReserveBytesPerRow);
    if (!opened.ok()) {
      error(std::string(opened.message()) + "; give a writable --log or run.log_file");
      return kExitBadInput;
    }
    log_file = std::move(opened.value());
  }

  Backend backend;
  const std::string bad = open_backend(o, cfg, backend);
  if (!bad.empty()) {
    error("backend " + o.backend + ": " + bad);
    return kExitFailure;
  }
  auto drivers = trbc::app::open_bench_drivers(*backend.sysfs, cfg.pins, backend.udev_delay);
  if (!drivers.ok()) {
    error(drivers.message());
    return kExitFailure;
  }
  const trbc::app::BenchHardware hw =
      drivers.value()->hardware(*backend.bus, *backend.clock, trbc::app::stop_flag());
  auto made = trbc::app::BenchApp::make(cfg, hw);
  if (!made.ok()) {
    error(made.message());
    return kExitFailure;
  }
  trbc::app::BenchApp& bench = made.value();

  if (o.self_test) {
    const trbc::app::SelfTestReport st = bench.self_test();
    if (o.json) {
      std::string j = "{\"backend\":" + json_string(backend.name) + ",\"self_test\":" +
                      json_bool(st.ok()) + ",\"checks\":[";
      for (std::size_t i = 0; i < st.checks.size(); ++i) {
        const auto& c = st.checks[i];
        j += (i ? "," : "") + std::string("{\"name\":") + json_string(c.name) +
             ",\"ok\":" + json_bool(c.ok) + ",\"detail\":" + json_string(c.detail) + "}";
      }
      std::printf("%s]}\n", j.c_str());
    } else {
      for (const auto& c : st.checks)
        std::printf("%s %-16s %s\n", c.ok ? "ok  " : "FAIL", c.name.c_str(), c.detail.c_str());
      std::printf("self-test %s (%s backend)\n", st.ok() ? "passed" : "FAILED",
                  backend.name.c_str());
    }
    return st.ok() ? kExitOk : kExitFailure;
  }

  const trbc::app::RealtimeSetup rt =
      trbc::app::setup_realtime(cfg.run.sched_priority, cfg.run.lock_memory);
  for (const auto& w : rt.warnings) warning(w);

  const auto wall0 = std::chrono::steady_clock::now();
  const trbc::app::BenchReport r = bench.run(&log_file);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (!r.log_written) error(r.log_error);

  // The outputs after SAFE, as the backend holds them.
  const auto idle_ns = static_cast<std::uint64_t>(std::llround(cfg.esc.idle_pulse_us * 1e3));
  bool outputs_safe = true;
  std::string outputs = "{\"esc_duty_ns\":[";
  for (std::size_t i = 0; i < 2; ++i) {
    outputs += (i ? "," : "") + std::to_string(hw.esc[i]->duty_ns());
    outputs_safe = outputs_safe && hw.esc[i]->duty_ns() == idle_ns;
  }
  outputs += "],\"servo_duty_ns\":[";
  for (std::size_t i = 0; i < 2; ++i) {
    const auto neutral = static_cast<std::uint64_t>(
        std::llround(bench.servos()[i].pulse_us_for(0.0) * 1e3));
    outputs += (i ? "," : "") + std::to_string(hw.servo[i]->duty_ns());
    outputs_safe = outputs_safe && hw.servo[i]->duty_ns() == neutral;
  }
  outputs += "]";
  if (backend.sim) {
    auto& s = *backend.sim;
    bool any_enabled = false;
    for (int i = 0; i < 2; ++i)
      any_enabled = any_enabled || s.esc_chip().enabled(s.esc_channel(i)) ||
                    s.servo_chip().enabled(s.servo_channel(i));
    outputs += std::string(",\"enabled\":") + json_bool(any_enabled);
    outputs_safe = outputs_safe && !any_enabled;
  }
  outputs += "}";
  outputs_safe = outputs_safe && r.safe_ok;

  const auto& c = r.counters;
  const double mean_compute_us =
      c.iterations > 0 ? static_cast<double>(c.total_compute_ns) / static_cast<double>(c.iterations) * 1e-3 : 0.0;
  if (o.json) {
    std::string j = "{\"backend\":" + json_string(backend.name);
    j += ",\"reason\":" + json_string(trbc::app::stop_reason_name(r.reason));
    j += ",\"stopped_in\":" + json_string(trbc::app::phase_name(r.stopped_in));
    j += ",\"message\":" + json_string(r.message);
    j += ",\"samples\":" + std::to_string(r.samples) + ",\"planned\":" + std::to_string(r.planned);
    j += ",\"stop_time_s\":" + json_number(r.stop_time);
    j += ",\"stop_signal\":" + json_string(r.stop_signal ? trbc::app::stop_signal_name(r.stop_signal) : "");
    j += ",\"deadline_misses\":" + std::to_string(c.deadline_misses);
    j += ",\"skipped_periods\":" + std::to_string(c.skipped_periods);
    j += ",\"compute_us\":{\"mean\":" + json_number(mean_compute_us) +
         ",\"max\":" + json_number(static_cast<double>(c.max_compute_ns) * 1e-3) + "}";
    j += ",\"max_latency_us\":" + json_number(static_cast<double>(c.max_latency_ns) * 1e-3);
    j += ",\"sensor_fault_samples\":" + std::to_string(r.sensor_fault_samples);
    j += ",\"actuator_fault_samples\":" + std::to_string(r.actuator_fault_samples);
    j += ",\"imu_transfer_faults\":" + std::to_string(r.imu_transfer_faults);
    j += ",\"qp_failures\":" + std::to_string(r.qp_failures);
    j += ",\"clamped_samples\":" + std::to_string(r.clamped_samples);
    j += ",\"rms_error\":{\"theta1\":" + json_number(logged_rms(bench.log(), 0)) +
         ",\"theta2\":" + json_number(logged_rms(bench.log(), 1)) + "}";
    j += ",\"tilt_command_range\":[" + json_number(r.tilt_command_min) + "," +
         json_number(r.tilt_command_max) + "]";
    j += ",\"safe_ok\":" + std::string(json_bool(r.safe_ok));
    j += ",\"outputs_safe\":" + std::string(json_bool(outputs_safe));
    j += ",\"outputs\":" + outputs;
    j += ",\"log_file\":" + json_string(r.log_file);
    j += ",\"log_written\":" + std::string(json_bool(r.log_written));
    j += ",\"log_rows\":" + std::to_string(bench.log().size());
    j += ",\"realtime\":{\"fifo\":" + std::string(json_bool(rt.fifo)) +
         ",\"mlockall\":" + json_bool(rt.locked) + "}";
    j += ",\"wall_time_s\":" + json_number(wall) + "}";
    std::printf("%s\n", j.c_str());
  } else {
    std::printf("trbc-bench: %s; %d/%d samples; deadline misses %lld, compute mean %.1f us max "
                "%.1f us; outputs %s; log %s (%zu rows)%s\n",
                r.message.c_str(), r.samples, r.planned, static_cast<long long>(c.deadline_misses),
                mean_compute_us, static_cast<double>(c.max_compute_ns) * 1e-3,
                outputs_safe ? "safe" : "NOT SAFE", r.log_file.c_str(), bench.log().size(),
                r.log_written ? "" : " NOT WRITTEN");
  }
  if (r.reason == trbc::app::StopReason::SelfTestFailed) {
    for (const auto& ch : r.self_test.checks)
      if (!ch.ok) error("self-test: " + ch.name + ": " + ch.detail);
  }
  return r.reason == trbc::app::StopReason::Completed && r.log_written && r.safe_ok ? kExitOk
                                                                                     : kExitFailure;
}
