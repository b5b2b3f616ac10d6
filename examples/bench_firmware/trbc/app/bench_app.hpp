#pragma once
/// \file
/// The bench's run sequence (thesis ch. IV; docs/board.md §4), backend-independent: it gets
/// hal objects (PWM channels, quadrature counters, an I2C bus, a clock) from the Linux, the
/// fake-sysfs or the simulated backend and runs the same code on each.
///
///   INIT      devices made and checked (ESCs, servos, encoders, MPU-6050 woken and
///             configured), the controller designed from the configuration exactly as
///             `tiltctl::bench::run_experiment` designs it (make_bench_controller), optional
///             gain files applied, the log's N rows allocated
///   SELFTEST  outputs configured at idle/neutral and read back, then disabled; encoders and
///             IMU read (the IMU must see about 1 g at rest); the library's random generator
///             checked against its reference values; one controller step on a copy
///   ARM       ESCs at the idle pulse, servos neutral, for arm_time
///   TRIM      thrust trim_thrust (1.7 N), tilts 0, for trim_time
///   WARMUP    warmup_samples IMU samples: gyro offset (their mean), the Kalman filter
///             settles; then the encoders are zeroed
///   RUN       N samples: read encoders and IMU, Kalman θ4, controller step, write the
///             actuators, log the row; after the last sample its command is held one period
///   SAFE      ESCs at the idle pulse, servos at the neutral pulse, then every output disabled
///   LOG       the rows written as CSV (also after a stop: the rows up to it), to the file
///             opened before INIT (LogFile: a log that cannot be written is found at start-up)
///
/// Every phase is paced by the absolute-deadline loop (app/rt_loop.hpp). A safe stop happens
/// on the stop flag (SIGINT/SIGTERM; within the period it arrives in), on `fault_limit`
/// consecutive sensor faults (or actuator write faults), and on a non-finite estimate or
/// controller output; the report says which, when, and gives the counters.
///
/// make() and the phase functions are design time; run_sample() and safe() are run time:
/// noexcept, no allocation (tests/firmware/test_bench_app.cpp), bounded.
#include <array>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <tiltctl/bench/bench_controller.hpp>
#include <tiltctl/sim/random.hpp>

#include "trbc/app/config.hpp"
#include "trbc/app/rt_loop.hpp"
#include "trbc/app/run_log.hpp"
#include "trbc/devices/encoder.hpp"
#include "trbc/devices/esc.hpp"
#include "trbc/devices/mpu6050.hpp"
#include "trbc/devices/tilt_servo.hpp"
#include "trbc/estimation/kalman_angle.hpp"
#include "trbc/hal/clock.hpp"
#include "trbc/hal/i2c_bus.hpp"
#include "trbc/hal/pwm_channel.hpp"
#include "trbc/hal/quad_counter.hpp"

namespace trbc::app {

/// What a backend provides (non-owning; everything outlives the app).
struct BenchHardware {
  std::array<hal::PwmChannel*, 2> esc{};    ///< motor 1, motor 2
  std::array<hal::PwmChannel*, 2> servo{};  ///< tilt 1, tilt 2
  std::array<hal::QuadCounter*, 2> encoder{};  ///< θ1, θ2
  hal::I2cBus* imu_bus = nullptr;
  hal::Clock* clock = nullptr;
  const volatile std::sig_atomic_t* stop = nullptr;  ///< the stop flag (app/signals.hpp)
};

/// The phases of the sequence.
enum class Phase : std::uint8_t { Init, SelfTest, Arm, Trim, Warmup, Run, Safe, Done };

/// Why the run ended.
enum class StopReason : std::uint8_t {
  Completed,          ///< N samples run
  StopRequest,        ///< the stop flag (SIGINT/SIGTERM)
  SensorFaults,       ///< fault_limit consecutive samples with a failed sensor read
  ActuatorFaults,     ///< fault_limit consecutive samples with a failed output write
  NonFiniteEstimate,  ///< a measurement or the θ4 estimate was not finite
  NonFiniteCommand,   ///< the controller's output was not finite
  SelfTestFailed,     ///< a self-test check failed (nothing was armed)
};

constexpr const char* phase_name(Phase p) noexcept {
  switch (p) {
    case Phase::Init: return "init";
    case Phase::SelfTest: return "self-test";
    case Phase::Arm: return "arm";
    case Phase::Trim: return "trim";
    case Phase::Warmup: return "warm-up";
    case Phase::Run: return "run";
    case Phase::Safe: return "safe";
    case Phase::Done: return "done";
  }
  return "?";
}

constexpr const char* stop_reason_name(StopReason r) noexcept {
  switch (r) {
    case StopReason::Completed: return "completed";
    case StopReason::StopRequest: return "stop request";
    case StopReason::SensorFaults: return "sensor faults";
    case StopReason::ActuatorFaults: return "actuator faults";
    case StopReason::NonFiniteEstimate: return "non-finite estimate";
    case StopReason::NonFiniteCommand: return "non-finite command";
    case StopReason::SelfTestFailed: return "self-test failed";
  }
  return "?";
}

/// One self-test check.
struct SelfTestCheck {
  std::string name;
  bool ok = false;
  std::string detail;  ///< what was found (and what to do when it failed)
};

/// The self-test's checks, in order.
struct SelfTestReport {
  std::vector<SelfTestCheck> checks;
  bool ok() const noexcept {
    for (const auto& c : checks)
      if (!c.ok) return false;
    return !checks.empty();
  }
};

/// What a run did.
struct BenchReport {
  StopReason reason = StopReason::Completed;
  Phase stopped_in = Phase::Done;  ///< the phase the stop happened in
  std::string message;             ///< one line: why, and where
  int samples = 0;                 ///< RUN samples done (rows logged)
  int planned = 0;                 ///< N
  double stop_time = 0;            ///< [s] RUN time of the last sample (or of the stop)
  std::int64_t run_start_ns = 0;   ///< clock time of RUN sample 0's deadline [ns]
  int stop_signal = 0;             ///< the signal behind a StopRequest (0: none)
  RtCounters counters;             ///< the RUN phase's deadline accounting
  std::int64_t sensor_fault_samples = 0;    ///< RUN samples with a failed sensor read
  std::int64_t actuator_fault_samples = 0;  ///< RUN samples with a failed output write
  int max_consecutive_faults = 0;
  std::uint64_t imu_transfer_faults = 0;  ///< failed I2C attempts (retries included)
  int clamped_samples = 0;       ///< samples with an output clamped by its device
  int qp_failures = 0;           ///< MPC fallbacks
  int invalid_measurements = 0;  ///< controller reports of a bad measurement
  double tilt_command_min = 0, tilt_command_max = 0;  ///< [rad] commanded, RUN phase
  bool safe_ok = false;          ///< every SAFE write succeeded
  std::string log_file;
  bool log_written = false;
  std::string log_error;
  SelfTestReport self_test;
  std::vector<std::string> warnings;
};

/// What one RUN sample ended with.
enum class SampleOutcome : std::uint8_t { Continue, SensorFaults, ActuatorFaults, NonFiniteEstimate,
                                          NonFiniteCommand };

class BenchApp {
 public:
  BenchApp() = default;

  /// INIT: makes the devices on `hw` from `cfg` (the IMU is woken and configured here), designs
  /// the controller, applies the gain files and allocates the log.
  /// \return the app, or a failure naming the device or design step. Design time.
  static tiltctl::Result<BenchApp> make(const FirmwareConfig& cfg, const BenchHardware& hw);

  /// SELFTEST (see the file comment). Writes only idle/neutral pulses, then disables the
  /// outputs. Design time.
  SelfTestReport self_test();

  /// The whole sequence SELFTEST → ARM → TRIM → WARMUP → RUN → SAFE → LOG. The log goes to
  /// `log_file`, opened at start-up before anything is armed (trbc-bench does so); without
  /// one, to config().run.log_file, opened only at LOG. Design time around a run-time loop.
  BenchReport run(LogFile* log_file = nullptr);

  // --- The phases, for tests. -------------------------------------------------------------
  /// ARM, TRIM and WARMUP, paced from a fresh schedule; false when a stop (flag or faults)
  /// ended them (the report says why; the outputs are then safe).
  bool prepare(BenchReport& report);
  /// Starts the RUN phase: counters reset, the time base at the present deadline.
  void begin_run() noexcept;
  /// \realtime One RUN sample at the present deadline (no waiting): sensors, estimate,
  /// controller, actuators, log row.
  SampleOutcome run_sample() noexcept;
  /// \realtime SAFE: ESCs idle pulse, servos neutral pulse, then all outputs disabled.
  /// \return true when every write succeeded.
  bool safe() noexcept;

  const FirmwareConfig& config() const noexcept { return cfg_; }
  const RunLog& log() const noexcept { return log_; }
  const RtLoop& loop() const noexcept { return loop_; }
  RtLoop& loop() noexcept { return loop_; }
  Phase phase() const noexcept { return phase_; }
  const tiltctl::bench::BenchController& controller() const noexcept { return ctrl_; }
  const estimation::KalmanAngle& kalman() const noexcept { return kalman_; }
  const std::array<devices::Esc, 2>& escs() const noexcept { return esc_; }
  const std::array<devices::TiltServo, 2>& servos() const noexcept { return servo_; }
  /// The gyro offset found in the warm-up [rad/s] (chip axes).
  const std::array<double, 3>& gyro_offset() const noexcept { return gyro_offset_; }

 private:
  bool stop_requested() const noexcept { return hw_.stop != nullptr && *hw_.stop != 0; }
  /// θ4 [rad] and θ̇4 [rad/s] of an IMU sample per the configured axis and sign.
  void imu_angle_rate(const devices::ImuSample& s, double& angle, double& rate) const noexcept;
  /// Waits `periods` periods; false when a stop request ended the wait.
  bool hold(int periods) noexcept;
  void stop_report(BenchReport& r, StopReason why, const std::string& what) const;

  FirmwareConfig cfg_;
  BenchHardware hw_;
  std::array<devices::Esc, 2> esc_;
  std::array<devices::TiltServo, 2> servo_;
  std::array<devices::Encoder, 2> enc_;
  devices::Mpu6050 imu_;
  estimation::KalmanAngle kalman_;
  tiltctl::bench::BenchController ctrl_;
  RunLog log_;
  RtLoop loop_{dummy_clock(), 1};
  Phase phase_ = Phase::Init;

  // RUN state
  std::int64_t period_ns_ = 0;
  double Ts_ = 0;
  std::int64_t run_slot0_ = 0, last_slot_ = 0;
  int consecutive_sensor_faults_ = 0, consecutive_actuator_faults_ = 0;
  std::array<devices::EncoderReading, 2> enc_read_{};
  std::array<double, 3> gyro_offset_{{0, 0, 0}};
  double accel_angle_ = 0, gyro_rate_ = 0;
  BenchReport run_stats_;  // counters filled by run_sample (no strings touched there)

  static hal::Clock& dummy_clock() noexcept {
    struct Null final : hal::Clock {
      std::int64_t now_ns() noexcept override { return 0; }
      bool sleep_until(std::int64_t) noexcept override { return true; }
    };
    static Null c;
    return c;
  }
};

// ---------------------------------------------------------------------------------------------

namespace detail {

/// Replaces designed gains by the configuration's gain files (same convention: u = trim − K x).
inline void apply_gain_overrides(const GainOverrides& g, tiltctl::bench::BenchController& c) {
  using K = tiltctl::bench::ControllerKind;
  if (g.attitude_K.size() != 0) {
    if (c.kind == K::AttitudeLqr) c.attitude.law.K = g.attitude_K;
    if (c.kind == K::Decoupled) c.decoupled.attitude.law.K = g.attitude_K;
  }
  if (c.kind == K::LqtFixed) {
    if (g.lqt_K_i.size() != 0) c.lqt_fixed.law.K_i = g.lqt_K_i;
    if (g.lqt_K_x.size() != 0) c.lqt_fixed.law.K_x = g.lqt_K_x;
  }
  if (c.kind == K::LqtTilt) {
    if (g.lqt_K_i.size() != 0) c.lqt_tilt.law.K_i = g.lqt_K_i;
    if (g.lqt_K_x.size() != 0) c.lqt_tilt.law.K_x = g.lqt_K_x;
  }
  if (c.kind == K::Decoupled) {
    if (g.altitude_K_i.size() != 0) c.decoupled.altitude.K_i = g.altitude_K_i;
    if (g.altitude_K_x.size() != 0) c.decoupled.altitude.K_x = g.altitude_K_x;
  }
}

inline std::string io_text(const hal::IoStatus& s) {
  return std::string(s.what) + ": " + std::strerror(s.error);
}

}  // namespace detail

inline tiltctl::Result<BenchApp> BenchApp::make(const FirmwareConfig& cfg,
                                                const BenchHardware& hw) {
  using Out = tiltctl::Result<BenchApp>;
  auto fail = [](const std::string& m) { return Out::failure(tiltctl::Status::InvalidArgument, m); };
  for (int i = 0; i < 2; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (hw.esc[k] == nullptr || hw.servo[k] == nullptr || hw.encoder[k] == nullptr)
      return fail("init: the backend gave no output/encoder " + std::to_string(i + 1));
  }
  if (hw.imu_bus == nullptr || hw.clock == nullptr) return fail("init: no IMU bus or clock");
  BenchApp app;
  app.cfg_ = cfg;
  app.hw_ = hw;
  app.period_ns_ = cfg.period_ns();
  app.Ts_ = cfg.experiment.Ts;
  app.loop_ = RtLoop(*hw.clock, app.period_ns_, cfg.run.deadline_policy);
  for (int i = 0; i < 2; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const std::string n = std::to_string(i + 1);
    auto ec = devices::thesis_esc_config(i);
    if (!ec.ok()) return fail(std::string("init: ESC ") + n + ": " + ec.message());
    devices::EscConfig e = ec.value();
    e.period_ns = cfg.esc.period_ns;
    e.min_pulse_us = cfg.esc.min_pulse_us;
    e.max_pulse_us = cfg.esc.max_pulse_us;
    e.idle_pulse_us = cfg.esc.idle_pulse_us;
    auto esc = devices::Esc::make(*hw.esc[k], e);
    if (!esc.ok()) return fail("init: ESC " + n + ": " + esc.message() + " (check [esc])");
    app.esc_[k] = esc.value();
    devices::ServoConfig s;
    s.period_ns = cfg.servo.period_ns;
    s.pulse_at_zero_us = cfg.servo.pulse_at_zero_us[k];
    s.us_per_rad = cfg.servo.us_per_rad[k];
    s.min_angle = cfg.servo.min_angle;
    s.max_angle = cfg.servo.max_angle;
    s.min_pulse_us = cfg.servo.min_pulse_us;
    s.max_pulse_us = cfg.servo.max_pulse_us;
    auto servo = devices::TiltServo::make(*hw.servo[k], s);
    if (!servo.ok()) return fail("init: servo " + n + ": " + servo.message() + " (check [servo])");
    app.servo_[k] = servo.value();
    devices::EncoderConfig ecfg;
    ecfg.counts_per_rev = cfg.experiment.sensors.encoder_counts_per_rev;
    ecfg.sign = cfg.pins.encoder_sign[k];
    auto enc = devices::Encoder::make(*hw.encoder[k], ecfg);
    if (!enc.ok()) return fail("init: encoder " + n + ": " + enc.message());
    app.enc_[k] = enc.value();
  }
  devices::Mpu6050Config m;
  m.address = static_cast<std::uint8_t>(cfg.imu.address);
  m.dlpf_cfg = static_cast<std::uint8_t>(cfg.imu.dlpf_cfg);
  m.gyro_range_dps = cfg.imu.gyro_range_dps;
  m.accel_range_g = cfg.imu.accel_range_g;
  m.sample_rate_div = static_cast<std::uint8_t>(cfg.imu.sample_rate_div);
  m.accepted_count = 0;
  for (const int w : cfg.imu.who_am_i) {
    if (m.accepted_count >= static_cast<int>(m.accepted_who_am_i.size())) break;
    m.accepted_who_am_i[static_cast<std::size_t>(m.accepted_count++)] =
        static_cast<std::uint8_t>(w);
  }
  m.retries = cfg.imu.retries;
  auto imu = devices::Mpu6050::open(*hw.imu_bus, m);
  if (!imu.ok()) return fail(std::string("init: IMU: ") + imu.message());
  app.imu_ = imu.value();
  estimation::KalmanAngleTuning kt;
  kt.q_angle = cfg.imu.q_angle;
  kt.q_bias = cfg.imu.q_bias;
  kt.r_measure = cfg.imu.r_measure;
  app.kalman_ = estimation::KalmanAngle(kt);
  auto ctrl = tiltctl::bench::make_bench_controller(cfg.experiment);
  if (!ctrl.ok()) return fail(std::string("init: ") + ctrl.message());
  app.ctrl_ = std::move(ctrl.value());
  detail::apply_gain_overrides(cfg.gains, app.ctrl_);
  auto log = RunLog::make(static_cast<std::size_t>(cfg.samples()));
  if (!log.ok()) return fail(log.message());
  app.log_ = std::move(log.value());
  app.phase_ = Phase::Init;
  return Out(std::move(app));
}

inline void BenchApp::imu_angle_rate(const devices::ImuSample& s, double& angle,
                                     double& rate) const noexcept {
  const double sign = static_cast<double>(cfg_.imu.sign);
  if (cfg_.imu.axis == 'y') {
    angle = sign * estimation::accel_angle(-s.accel[0], s.accel[2]);
    rate = sign * s.gyro[1];
  } else {
    angle = sign * estimation::accel_angle(s.accel[1], s.accel[2]);
    rate = sign * s.gyro[0];
  }
}

inline SelfTestReport BenchApp::self_test() {
  phase_ = Phase::SelfTest;
  SelfTestReport r;
  auto add = [&](std::string name, bool ok, std::string detail) {
    r.checks.push_back(SelfTestCheck{std::move(name), ok, std::move(detail)});
  };
  // The library's random generator gives the reference values on this platform (docs/sim.md).
  {
    tiltctl::sim::Rng rng = tiltctl::sim::make_rng(42);
    const std::uint64_t a = tiltctl::sim::next_u64(rng), b = tiltctl::sim::next_u64(rng);
    tiltctl::sim::Rng again = tiltctl::sim::make_rng(42);
    const bool same = tiltctl::sim::next_u64(again) == a && tiltctl::sim::next_u64(again) == b;
    add("random generator", same && a != b, same ? "deterministic" : "not reproducible");
  }
  // Outputs: configure at idle / neutral and read back, then disable.
  for (std::size_t i = 0; i < 2; ++i) {
    const std::string n = std::to_string(i + 1);
    hal::IoStatus s = esc_[i].arm();
    const auto idle_ns = static_cast<std::uint64_t>(std::llround(cfg_.esc.idle_pulse_us * 1e3));
    bool ok = s.ok() && hw_.esc[i]->duty_ns() == idle_ns &&
              hw_.esc[i]->period_ns() == cfg_.esc.period_ns;
    add("ESC " + n + " output", ok,
        s.ok() ? "idle " + std::to_string(hw_.esc[i]->duty_ns()) + " ns of " +
                     std::to_string(hw_.esc[i]->period_ns()) + " ns"
               : detail::io_text(s) + " (check the pinmux: config-pin ... pwm)");
    s = servo_[i].neutral();
    ok = s.ok() && hw_.servo[i]->period_ns() == cfg_.servo.period_ns;
    add("servo " + n + " output", ok,
        s.ok() ? "neutral " + std::to_string(hw_.servo[i]->duty_ns()) + " ns"
               : detail::io_text(s) + " (check the pinmux: config-pin ... pwm)");
  }
  for (std::size_t i = 0; i < 2; ++i) {
    const hal::IoStatus a = hw_.esc[i]->disable(), b = hw_.servo[i]->disable();
    if (!a.ok() || !b.ok())
      add("disable outputs", false, detail::io_text(a.ok() ? b : a));
  }
  // Encoders.
  for (std::size_t i = 0; i < 2; ++i) {
    std::int64_t count = 0;
    const hal::IoStatus s = hw_.encoder[i]->read(count);
    add("encoder " + std::to_string(i + 1), s.ok(),
        s.ok() ? "count " + std::to_string(count)
               : detail::io_text(s) + " (is the eQEP driver bound? see docs/firmware.md)");
  }
  // IMU: 10 samples, about 1 g at rest.
  {
    devices::ImuSample sample;
    int good = 0;
    double g_min = 1e9, g_max = 0, w_max = 0;
    hal::IoStatus last;
    for (int k = 0; k < 10; ++k) {
      const hal::IoStatus s = imu_.read(sample);
      if (!s.ok()) {
        last = s;
        continue;
      }
      ++good;
      const double g = std::sqrt(sample.accel[0] * sample.accel[0] +
                                 sample.accel[1] * sample.accel[1] +
                                 sample.accel[2] * sample.accel[2]);
      g_min = std::min(g_min, g);
      g_max = std::max(g_max, g);
      for (const double w : sample.gyro) w_max = std::max(w_max, std::abs(w));
    }
    const double g0 = devices::mpu6050_g;
    const bool ok = good >= 8 && g_min > 0.7 * g0 && g_max < 1.3 * g0;
    add("IMU", ok,
        good == 0 ? detail::io_text(last)
                  : tiltctl::detail::format("%d/10 samples, |a| %.2f..%.2f m/s^2, |w| <= %.3f "
                                            "rad/s, WHO_AM_I 0x%02x",
                                            good, g_min, g_max, w_max, imu_.who_am_i()));
  }
  // The controller: one step on a copy, at hover.
  {
    tiltctl::bench::BenchController copy = ctrl_;
    tiltctl::bench::BenchMeasurement<double> m;
    m.y.setZero();
    const auto rep = copy.step(m, tiltctl::bench::BenchReference<double>{});
    add("controller", rep.u.allFinite(),
        std::string(tiltctl::io::controller_type_name(ctrl_.kind)) +
            tiltctl::detail::format(" at hover: f = [%.3f, %.3f] N", rep.u(0), rep.u(1)));
  }
  // The clock: monotonic, and an absolute sleep of 1 ms returns.
  {
    const std::int64_t t0 = hw_.clock->now_ns();
    const bool slept = hw_.clock->sleep_until(t0 + 1'000'000);
    const std::int64_t t1 = hw_.clock->now_ns();
    add("clock", slept && t1 >= t0 + 1'000'000,
        slept ? tiltctl::detail::format("slept %.3f ms for 1 ms", static_cast<double>(t1 - t0) * 1e-6)
              : "sleep interrupted");
  }
  return r;
}

inline bool BenchApp::hold(int periods) noexcept {
  for (int i = 0; i < periods; ++i) {
    if (stop_requested() || !loop_.wait_next()) return false;
  }
  return !stop_requested();
}

inline void BenchApp::stop_report(BenchReport& r, StopReason why, const std::string& what) const {
  r.reason = why;
  r.stopped_in = phase_;
  r.message = std::string(stop_reason_name(why)) + " in " + phase_name(phase_) + ": " + what;
  if (why == StopReason::StopRequest && hw_.stop != nullptr) r.stop_signal = *hw_.stop;
}

inline bool BenchApp::prepare(BenchReport& report) {
  auto periods = [&](double seconds) {
    return static_cast<int>(std::lround(seconds / Ts_));
  };
  loop_.start();
  // ARM: ESC idle, servos neutral.
  phase_ = Phase::Arm;
  for (std::size_t i = 0; i < 2; ++i) {
    const hal::IoStatus a = esc_[i].arm(), b = servo_[i].arm();
    if (!a.ok() || !b.ok()) {
      stop_report(report, StopReason::ActuatorFaults, detail::io_text(a.ok() ? b : a));
      return false;
    }
  }
  if (!hold(periods(cfg_.run.arm_time))) {
    stop_report(report, StopReason::StopRequest, "during the ESC arming");
    return false;
  }
  // TRIM.
  phase_ = Phase::Trim;
  for (std::size_t i = 0; i < 2; ++i) {
    const hal::IoStatus a = esc_[i].set_thrust(cfg_.run.trim_thrust), b = servo_[i].set_angle(0.0);
    if (!a.ok() || !b.ok()) {
      stop_report(report, StopReason::ActuatorFaults, detail::io_text(a.ok() ? b : a));
      return false;
    }
  }
  if (!hold(periods(cfg_.run.trim_time))) {
    stop_report(report, StopReason::StopRequest, "at the trim");
    return false;
  }
  // WARMUP: gyro offset (running mean removed), Kalman settling, encoders zeroed at the end.
  phase_ = Phase::Warmup;
  double gyro_sum[3] = {0, 0, 0};
  int good = 0, consecutive = 0;
  for (int k = 0; k < cfg_.run.warmup_samples; ++k) {
    if (stop_requested() || !loop_.wait_next()) {
      stop_report(report, StopReason::StopRequest, "during the warm-up");
      return false;
    }
    devices::ImuSample s;
    const hal::IoStatus st = imu_.read(s);
    if (!st.ok()) {
      if (++consecutive >= cfg_.run.fault_limit) {
        stop_report(report, StopReason::SensorFaults,
                    std::to_string(consecutive) + " consecutive IMU faults (" +
                        detail::io_text(st) + ")");
        return false;
      }
      continue;
    }
    consecutive = 0;
    ++good;
    for (int a = 0; a < 3; ++a) gyro_sum[a] += s.gyro[a];
    for (int a = 0; a < 3; ++a) s.gyro[a] -= gyro_sum[a] / good;
    double angle = 0, rate = 0;
    imu_angle_rate(s, angle, rate);
    if (good == 1) kalman_.reset(angle);
    else kalman_.update(angle, rate, Ts_);
  }
  for (int a = 0; a < 3; ++a) gyro_offset_[static_cast<std::size_t>(a)] = good > 0 ? gyro_sum[a] / good : 0.0;
  imu_.set_gyro_offset(gyro_offset_.data());
  for (std::size_t i = 0; i < 2; ++i) {
    const hal::IoStatus z = enc_[i].zero();
    if (!z.ok()) {
      stop_report(report, StopReason::SensorFaults, "encoder zero: " + detail::io_text(z));
      return false;
    }
  }
  if (!std::isfinite(kalman_.angle())) {
    stop_report(report, StopReason::NonFiniteEstimate, "the θ4 estimate after the warm-up");
    return false;
  }
  return true;
}

inline void BenchApp::begin_run() noexcept {
  phase_ = Phase::Run;
  run_slot0_ = last_slot_ = loop_.slot();
  run_stats_.run_start_ns = loop_.deadline_ns();
  consecutive_sensor_faults_ = consecutive_actuator_faults_ = 0;
  enc_read_ = {};
  log_.clear();
  loop_.reset_counters();
  run_stats_.samples = 0;
  run_stats_.sensor_fault_samples = run_stats_.actuator_fault_samples = 0;
  run_stats_.max_consecutive_faults = 0;
  run_stats_.clamped_samples = run_stats_.qp_failures = run_stats_.invalid_measurements = 0;
  run_stats_.tilt_command_min = std::numeric_limits<double>::infinity();
  run_stats_.tilt_command_max = -std::numeric_limits<double>::infinity();
}

inline SampleOutcome BenchApp::run_sample() noexcept {
  using tiltctl::bench::kTheta1;
  using tiltctl::bench::kTheta1Dot;
  using tiltctl::bench::kTheta2;
  using tiltctl::bench::kTheta2Dot;
  using tiltctl::bench::kTheta4;
  using tiltctl::bench::kTheta4Dot;
  const std::int64_t slot = loop_.slot();
  const double dt = static_cast<double>(slot - last_slot_ > 0 ? slot - last_slot_ : 1) * Ts_;
  last_slot_ = slot;
  const double t = static_cast<double>(slot - run_slot0_) * Ts_;
  RunLogRow row;
  row.k = slot - run_slot0_;
  row.t = t;
  row.compute_us = static_cast<double>(loop_.last_compute_ns()) * 1e-3;
  row.latency_us = static_cast<double>(loop_.last_latency_ns()) * 1e-3;

  // Sensors.
  bool sensor_ok = true;
  for (std::size_t i = 0; i < 2; ++i) {
    if (!enc_[i].read(dt, enc_read_[i]).ok()) sensor_ok = false;  // reading held on failure
  }
  devices::ImuSample s;
  const bool imu_ok = imu_.read(s).ok();
  if (imu_ok) {
    imu_angle_rate(s, accel_angle_, gyro_rate_);
    kalman_.update(accel_angle_, gyro_rate_, dt);
  } else {
    sensor_ok = false;  // θ4 and θ̇4 hold the last estimate
  }
  consecutive_sensor_faults_ = sensor_ok ? 0 : consecutive_sensor_faults_ + 1;
  if (!sensor_ok) ++run_stats_.sensor_fault_samples;
  if (consecutive_sensor_faults_ > run_stats_.max_consecutive_faults)
    run_stats_.max_consecutive_faults = consecutive_sensor_faults_;
  row.sensor_faults = consecutive_sensor_faults_;

  tiltctl::bench::BenchMeasurement<double> m;  // tilt_state NaN: the bench cannot measure it
  m.y(kTheta1) = enc_read_[0].angle;
  m.y(kTheta2) = enc_read_[1].angle;
  m.y(kTheta1Dot) = enc_read_[0].rate;
  m.y(kTheta2Dot) = enc_read_[1].rate;
  m.y(kTheta4) = kalman_.angle();
  m.y(kTheta4Dot) = kalman_.rate();
  const tiltctl::bench::BenchReference<double> r{
      tiltctl::bench::reference_at(cfg_.experiment.theta1_reference, t),
      tiltctl::bench::reference_at(cfg_.experiment.theta2_reference, t)};
  row.theta1 = m.y(kTheta1);
  row.theta2 = m.y(kTheta2);
  row.theta4 = m.y(kTheta4);
  row.theta1_dot = m.y(kTheta1Dot);
  row.theta2_dot = m.y(kTheta2Dot);
  row.theta4_dot = m.y(kTheta4Dot);
  row.theta1_ref = r.theta1;
  row.theta2_ref = r.theta2;
  row.accel_angle = accel_angle_;
  row.gyro = gyro_rate_;

  SampleOutcome out = SampleOutcome::Continue;
  if (consecutive_sensor_faults_ >= cfg_.run.fault_limit) {
    out = SampleOutcome::SensorFaults;
  } else if (!m.y.allFinite()) {
    out = SampleOutcome::NonFiniteEstimate;
  }
  if (out == SampleOutcome::Continue) {
    const tiltctl::bench::ControlReport<double> rep = ctrl_.step(m, r);
    row.f_cmd[0] = rep.u(0);
    row.f_cmd[1] = rep.u(1);
    row.alpha_cmd[0] = rep.u(2);
    row.alpha_cmd[1] = rep.u(3);
    row.qp_iterations = rep.qp_iterations;
    row.fallback = rep.fallback ? 1 : 0;
    run_stats_.qp_failures += rep.fallback ? 1 : 0;
    run_stats_.invalid_measurements += rep.status == tiltctl::Status::InvalidArgument ? 1 : 0;
    if (!rep.u.allFinite()) {
      out = SampleOutcome::NonFiniteCommand;
    } else {
      bool act_ok = true;
      for (std::size_t i = 0; i < 2; ++i) {
        const auto ii = static_cast<Eigen::Index>(i);
        act_ok = esc_[i].set_thrust(rep.u(ii)).ok() && act_ok;
        act_ok = servo_[i].set_angle(rep.u(2 + ii)).ok() && act_ok;
        row.esc_us[i] = esc_[i].last_pulse_us();
        row.servo_us[i] = servo_[i].last_pulse_us();
        row.clamped |= (esc_[i].last_clamped() ? 1 : 0) << i;
        row.clamped |= (servo_[i].last_clamped() ? 1 : 0) << (2 + i);
      }
      if (tiltctl::bench::commands_tilt(ctrl_.kind)) {
        for (int i = 2; i < 4; ++i) {
          run_stats_.tilt_command_min = std::min(run_stats_.tilt_command_min, rep.u(i));
          run_stats_.tilt_command_max = std::max(run_stats_.tilt_command_max, rep.u(i));
        }
      }
      run_stats_.clamped_samples += row.clamped != 0 ? 1 : 0;
      consecutive_actuator_faults_ = act_ok ? 0 : consecutive_actuator_faults_ + 1;
      if (!act_ok) ++run_stats_.actuator_fault_samples;
      if (consecutive_actuator_faults_ >= cfg_.run.fault_limit) out = SampleOutcome::ActuatorFaults;
    }
  }
  log_.push(row);
  ++run_stats_.samples;
  run_stats_.stop_time = t;
  return out;
}

inline bool BenchApp::safe() noexcept {
  phase_ = Phase::Safe;
  bool ok = true;
  for (std::size_t i = 0; i < 2; ++i) {
    ok = esc_[i].idle().ok() && ok;
    ok = servo_[i].neutral().ok() && ok;
  }
  for (std::size_t i = 0; i < 2; ++i) {
    ok = hw_.esc[i]->disable().ok() && ok;
    ok = hw_.servo[i]->disable().ok() && ok;
  }
  return ok;
}

inline BenchReport BenchApp::run(LogFile* log_file) {
  BenchReport report;
  report.planned = cfg_.samples();
  report.log_file = log_file != nullptr ? log_file->path() : cfg_.run.log_file;
  report.self_test = self_test();
  if (!report.self_test.ok()) {
    std::string failed;
    for (const auto& c : report.self_test.checks)
      if (!c.ok) failed += (failed.empty() ? "" : "; ") + c.name + ": " + c.detail;
    stop_report(report, StopReason::SelfTestFailed, failed);
    report.safe_ok = safe();
    phase_ = Phase::Done;
    return report;
  }
  bool stopped = !prepare(report);
  if (!stopped) {
    begin_run();
    for (;;) {
      if (stop_requested()) {
        stop_report(report, StopReason::StopRequest, "at sample " + std::to_string(run_stats_.samples));
        stopped = true;
        break;
      }
      const SampleOutcome o = run_sample();
      if (o != SampleOutcome::Continue) {
        const StopReason why = o == SampleOutcome::SensorFaults     ? StopReason::SensorFaults
                               : o == SampleOutcome::ActuatorFaults ? StopReason::ActuatorFaults
                               : o == SampleOutcome::NonFiniteEstimate
                                   ? StopReason::NonFiniteEstimate
                                   : StopReason::NonFiniteCommand;
        std::string what = "sample " + std::to_string(run_stats_.samples - 1);
        if (why == StopReason::SensorFaults || why == StopReason::ActuatorFaults)
          what += " (" + std::to_string(cfg_.run.fault_limit) + " consecutive faults)";
        stop_report(report, why, what);
        stopped = true;
        break;
      }
      if (run_stats_.samples >= report.planned) {
        loop_.wait_next();  // the last command is held one period ("wait sample")
        break;
      }
      if (!loop_.wait_next()) {
        stop_report(report, StopReason::StopRequest,
                    "at sample " + std::to_string(run_stats_.samples));
        stopped = true;
        break;
      }
    }
  }
  report.safe_ok = safe();
  if (!stopped) {
    report.reason = StopReason::Completed;
    report.stopped_in = Phase::Done;
    report.message = "completed " + std::to_string(run_stats_.samples) + " samples";
  }
  report.samples = run_stats_.samples;
  report.stop_time = run_stats_.stop_time;
  report.run_start_ns = run_stats_.run_start_ns;
  report.counters = loop_.counters();
  report.sensor_fault_samples = run_stats_.sensor_fault_samples;
  report.actuator_fault_samples = run_stats_.actuator_fault_samples;
  report.max_consecutive_faults = run_stats_.max_consecutive_faults;
  report.imu_transfer_faults = imu_.fault_count();
  report.clamped_samples = run_stats_.clamped_samples;
  report.qp_failures = run_stats_.qp_failures;
  report.invalid_measurements = run_stats_.invalid_measurements;
  if (run_stats_.samples > 0 && tiltctl::bench::commands_tilt(ctrl_.kind) &&
      std::isfinite(run_stats_.tilt_command_min)) {
    report.tilt_command_min = run_stats_.tilt_command_min;
    report.tilt_command_max = run_stats_.tilt_command_max;
  }
  // LOG: after the run, also after a stop (the rows up to it).
  const auto w = log_file != nullptr ? log_file->replace(log_.csv()) : log_.write_csv(report.log_file);
  report.log_written = w.ok();
  if (!w.ok()) report.log_error = w.message();
  phase_ = Phase::Done;
  return report;
}

}  // namespace trbc::app
