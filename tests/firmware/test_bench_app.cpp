// The run sequence on the simulated bench (raw-level sensors and actuators, virtual clock):
// (a) the §8.5.2 experiment through the firmware agrees with the library-only simulation;
// (b) K consecutive I2C faults → safe stop, asserted on the simulated PWM values; (c) a stop
// request mid-run → outputs safe within one period, the log up to the stop kept; (d) a
// non-finite estimate → safe stop; (e) one RUN iteration allocates nothing.
//
// (e) counts allocations with the runtime tests' global operator new counter
// (tests/runtime/alloc_counter.cpp, linked into this executable too).
#include "trbc/app/bench_app.hpp"

#include <catch2/catch.hpp>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <tiltctl/bench/run_experiment.hpp>

#include "tiltctl_test/no_allocation.hpp"
#include "trbc/app/bench_drivers.hpp"
#include "trbc/app/config.hpp"
#include "trbc/sim/sim_bench.hpp"

namespace test_bench_app {

namespace tb = tiltctl::bench;

const std::string kAppConfigDir =
    std::string(TILTCTL_TEST_DATA_DIR) + "/../../examples/bench_firmware/config";

trbc::app::FirmwareConfig app_config(const char* file, const std::string& log) {
  auto r = trbc::app::read_firmware_config(kAppConfigDir + "/" + file);
  REQUIRE(r.ok());
  trbc::app::FirmwareConfig c = r.value();
  c.run.log_file = log;
  return c;
}

/// A simulated bench with the firmware on it, and the true state at every advance.
struct AppRig {
  volatile std::sig_atomic_t stop = 0;
  std::unique_ptr<trbc::sim::SimBench> bench;
  std::unique_ptr<trbc::app::BenchDrivers> drivers;
  trbc::app::BenchApp app;
  std::map<std::int64_t, tb::PlantVector<double>> truth;  // t_ns → state
  std::function<void(std::int64_t)> on_advance;           // the test's hook (time ns)

  explicit AppRig(const trbc::app::FirmwareConfig& cfg) {
    auto b = trbc::sim::SimBench::make(cfg, {}, &stop);
    REQUIRE(b.ok());
    bench = std::move(b.value());
    bench->set_observer([this](std::int64_t t, const tb::PlantVector<double>& x) {
      truth[t] = x;
      if (on_advance) on_advance(t);
    });
    auto d = trbc::app::open_bench_drivers(bench->sysfs(), cfg.pins, std::chrono::milliseconds(0));
    REQUIRE(d.ok());
    drivers = std::move(d.value());
    auto a = trbc::app::BenchApp::make(cfg, drivers->hardware(bench->imu(), bench->clock(), &stop));
    REQUIRE(a.ok());
    app = std::move(a.value());
  }

  // The outputs as the simulated chips hold them.
  void require_safe_outputs(const trbc::app::FirmwareConfig& cfg) {
    for (int i = 0; i < 2; ++i) {
      INFO("output " << i + 1);
      CHECK(bench->esc_chip().duty_ns(bench->esc_channel(i)) ==
            static_cast<std::uint64_t>(cfg.esc.idle_pulse_us * 1000));
      CHECK(bench->servo_chip().duty_ns(bench->servo_channel(i)) ==
            static_cast<std::uint64_t>(cfg.servo.pulse_at_zero_us[static_cast<std::size_t>(i)] *
                                       1000));
      CHECK_FALSE(bench->esc_chip().enabled(bench->esc_channel(i)));
      CHECK_FALSE(bench->servo_chip().enabled(bench->servo_channel(i)));
    }
  }
};

struct AppRms {
  double theta1 = 0, theta2 = 0;
};

/// RMS of the true θ − reference over the RUN samples (the state at each sample's deadline).
AppRms firmware_rms(const AppRig& rig, const trbc::app::BenchReport& r,
                    const trbc::app::FirmwareConfig& cfg) {
  double s1 = 0, s2 = 0;
  const std::int64_t Ts = cfg.period_ns();
  for (int k = 0; k < r.samples; ++k) {
    const auto it = rig.truth.find(r.run_start_ns + k * Ts);
    REQUIRE(it != rig.truth.end());
    const double t = k * cfg.experiment.Ts;
    const double e1 = it->second(tb::kPlantTheta1) - tb::reference_at(cfg.experiment.theta1_reference, t);
    const double e2 = it->second(tb::kPlantTheta2) - tb::reference_at(cfg.experiment.theta2_reference, t);
    s1 += e1 * e1;
    s2 += e2 * e2;
  }
  return {std::sqrt(s1 / r.samples), std::sqrt(s2 / r.samples)};
}

std::size_t app_file_lines(const std::string& path) {
  std::ifstream f(path);
  std::size_t n = 0;
  for (std::string l; std::getline(f, l);) ++n;
  return n;
}

}  // namespace test_bench_app

using namespace test_bench_app;

TEST_CASE("bench app: §8.5.2 through the firmware agrees with the library simulation",
          "[firmware][bench_app][slow]") {
  // The θ1 RMS of one noisy run depends on the noise realisation by ±20 % (the MPC reacts to
  // the θ4 noise), and the firmware's noise draws cannot be the library's (it also draws during
  // arm, trim and warm-up, and filters θ4 with its Kalman filter): so the noisy runs are
  // compared as a mean over seeds, and a noise-free run is compared on its own.
  const std::string log = "/tmp/trbc_test_bench_app_a.csv";
  double fw1 = 0, fw2 = 0, lib1 = 0, lib2 = 0;
  const int seeds[] = {1, 2, 3, 4};
  for (const int seed : seeds) {
    auto cfg = app_config("sim_sec8_5_2.toml", log);
    cfg.experiment.seed = static_cast<std::uint64_t>(seed);
    AppRig rig(cfg);
    const trbc::app::BenchReport r = rig.app.run();
    REQUIRE(r.reason == trbc::app::StopReason::Completed);
    REQUIRE(r.samples == 1000);
    CHECK(r.counters.deadline_misses == 0);
    CHECK(r.counters.skipped_periods == 0);
    CHECK(r.sensor_fault_samples == 0);
    CHECK(r.qp_failures == 0);
    const auto lib = tb::run_experiment(cfg.experiment);
    REQUIRE(lib.ok());
    const auto& m = lib.value().metrics;
    // Tilt commands inside the same limits: [0, 20 deg] (eq 8.34).
    CHECK(r.tilt_command_min >= cfg.experiment.decoupled.alpha_min - 1e-9);
    CHECK(r.tilt_command_max <= cfg.experiment.decoupled.alpha_max + 1e-9);
    CHECK(m.tilt_command_min >= cfg.experiment.decoupled.alpha_min - 1e-9);
    CHECK(m.tilt_command_max <= cfg.experiment.decoupled.alpha_max + 1e-9);
    CHECK(r.tilt_command_max == Approx(m.tilt_command_max).epsilon(0.01));  // both use 20 deg
    const AppRms fw = firmware_rms(rig, r, cfg);
    std::printf("seed %d: firmware rms theta1 %.4f theta2 %.4f rad; library %.4f %.4f rad; "
                "tilts fw [%.4f, %.4f] lib [%.4f, %.4f] rad\n",
                seed, fw.theta1, fw.theta2, m.tracked[0].rms, m.tracked[1].rms,
                r.tilt_command_min, r.tilt_command_max, m.tilt_command_min, m.tilt_command_max);
    fw1 += fw.theta1 / 4;
    fw2 += fw.theta2 / 4;
    lib1 += m.tracked[0].rms / 4;
    lib2 += m.tracked[1].rms / 4;
    CHECK(fw.theta2 == Approx(m.tracked[1].rms).epsilon(0.10));  // θ2 per seed, too
  }
  std::printf("mean over seeds: firmware %.4f %.4f rad, library %.4f %.4f rad\n", fw1, fw2, lib1,
              lib2);
  CHECK(fw1 == Approx(lib1).epsilon(0.10));
  CHECK(fw2 == Approx(lib2).epsilon(0.10));

  // Noise-free: the same run, only the encoders' quantisation and the raw-level conversions.
  // Without noise θ1 settles into a limit cycle of one encoder count (the MPC answers a count
  // with a tilt), and which cycle depends on where the encoder's edges sit relative to the
  // start: from exactly 0 a round-off drift of 1e-7 rad decides whether θ1 reads -1 count. A
  // bench powers up at a random phase of its encoders, so θ1 is compared as a mean over four
  // start phases inside one count, as the noisy runs over seeds; θ2 per phase.
  double fw1_phases = 0, lib1_phases = 0;
  for (const double phase : {0.125, 0.375, 0.625, 0.875}) {
    auto cfg = app_config("sim_sec8_5_2.toml", log);
    cfg.experiment.sensors.theta4_noise = cfg.experiment.sensors.gyro_noise = 0;
    const double offset = phase * 2 * M_PI / cfg.experiment.sensors.encoder_counts_per_rev;
    cfg.experiment.initial_state(tb::kPlantTheta1) += offset;
    cfg.experiment.initial_state(tb::kPlantTheta2) += offset;
    AppRig rig(cfg);
    const auto r = rig.app.run();
    REQUIRE(r.reason == trbc::app::StopReason::Completed);
    CHECK(r.counters.deadline_misses == 0);
    const auto lib = tb::run_experiment(cfg.experiment);
    REQUIRE(lib.ok());
    const AppRms fw = firmware_rms(rig, r, cfg);
    const auto& m = lib.value().metrics;
    std::printf("noise-free, encoder phase %.3f: firmware %.4f %.4f rad, library %.4f %.4f rad\n",
                phase, fw.theta1, fw.theta2, m.tracked[0].rms, m.tracked[1].rms);
    CHECK(fw.theta2 == Approx(m.tracked[1].rms).epsilon(0.05));
    fw1_phases += fw.theta1 / 4;
    lib1_phases += m.tracked[0].rms / 4;
  }
  std::printf("noise-free, mean over phases: firmware %.4f, library %.4f rad\n", fw1_phases,
              lib1_phases);
  CHECK(fw1_phases == Approx(lib1_phases).epsilon(0.10));
  std::remove(log.c_str());
}

TEST_CASE("bench app: K consecutive I2C faults stop safely", "[firmware][bench_app]") {
  const std::string log = "/tmp/trbc_test_bench_app_b.csv";
  auto cfg = app_config("sim_sec8_5_2.toml", log);
  cfg.experiment.duration = 3.0;
  AppRig rig(cfg);
  // From 1 s into RUN the bus fails every transfer (the driver retries each read 1 + 2 times).
  std::int64_t fault_from = -1;
  rig.on_advance = [&](std::int64_t t) {
    if (fault_from < 0 && rig.app.phase() == trbc::app::Phase::Run)
      fault_from = t + 50 * cfg.period_ns() - cfg.period_ns();
    if (fault_from >= 0 && t == fault_from) rig.bench->imu().inject(ETIMEDOUT, 1'000'000);
  };
  const trbc::app::BenchReport r = rig.app.run();
  CHECK(r.reason == trbc::app::StopReason::SensorFaults);
  CHECK(r.stopped_in == trbc::app::Phase::Run);
  CHECK(r.max_consecutive_faults == cfg.run.fault_limit);
  CHECK(r.samples == 50 + cfg.run.fault_limit);  // 50 good samples, then K faulty ones
  CHECK(r.imu_transfer_faults == static_cast<std::uint64_t>(3 * cfg.run.fault_limit));
  CHECK(r.safe_ok);
  rig.require_safe_outputs(cfg);
  CHECK(r.message.find("sensor faults in run") == 0);
  // The log holds the rows up to the stop.
  REQUIRE(r.log_written);
  CHECK(rig.app.log().size() == static_cast<std::size_t>(r.samples));
  CHECK(app_file_lines(log) == static_cast<std::size_t>(r.samples) + 1);
  CHECK(rig.app.log()[static_cast<std::size_t>(r.samples) - 1].sensor_faults == cfg.run.fault_limit);
  std::remove(log.c_str());
}

TEST_CASE("bench app: a stop request mid-run makes the outputs safe within one period",
          "[firmware][bench_app]") {
  const std::string log = "/tmp/trbc_test_bench_app_c.csv";
  auto cfg = app_config("sim_sec8_5_2.toml", log);
  cfg.experiment.duration = 4.0;
  AppRig rig(cfg);
  // Raised at the end of an advance (as SIGINT arriving during clock_nanosleep) 1.5 s into RUN.
  std::int64_t raised_at = -1, run_from = -1;
  rig.on_advance = [&](std::int64_t t) {
    if (run_from < 0 && rig.app.phase() == trbc::app::Phase::Run) run_from = t;
    if (run_from >= 0 && raised_at < 0 && t - run_from >= 1'500'000'000 - cfg.period_ns() / 2) {
      rig.stop = SIGINT;
      raised_at = t;
    }
  };
  const trbc::app::BenchReport r = rig.app.run();
  REQUIRE(raised_at > 0);
  CHECK(r.reason == trbc::app::StopReason::StopRequest);
  CHECK(r.stop_signal == SIGINT);
  CHECK(r.stopped_in == trbc::app::Phase::Run);
  // SAFE ran at the time of the stop: no further period passed.
  CHECK(rig.bench->clock().now_ns() - raised_at < cfg.period_ns());
  rig.require_safe_outputs(cfg);
  CHECK(r.samples > 70);
  CHECK(r.samples < 80);
  REQUIRE(r.log_written);
  CHECK(app_file_lines(log) == static_cast<std::size_t>(r.samples) + 1);
  CHECK(rig.app.log()[static_cast<std::size_t>(r.samples) - 1].k == r.samples - 1);
  std::remove(log.c_str());
}

TEST_CASE("bench app: a non-finite estimate stops safely", "[firmware][bench_app]") {
  const std::string log = "/tmp/trbc_test_bench_app_d.csv";
  auto cfg = app_config("sim_sec8_5_2.toml", log);
  cfg.experiment.duration = 1.0;
  // A degenerate filter (no process noise, no measurement noise: 0/0 gains) gives NaN.
  cfg.imu.q_angle = cfg.imu.q_bias = cfg.imu.r_measure = 0;
  AppRig rig(cfg);
  const trbc::app::BenchReport r = rig.app.run();
  CHECK(r.reason == trbc::app::StopReason::NonFiniteEstimate);
  CHECK(r.samples == 0);
  rig.require_safe_outputs(cfg);
  CHECK(r.log_written);
  std::remove(log.c_str());
}

TEST_CASE("bench app: the self-test passes on the simulated bench, fails on a dead IMU",
          "[firmware][bench_app]") {
  auto cfg = app_config("sim_attitude_lqr.toml", "/tmp/trbc_test_bench_app_e.csv");
  AppRig rig(cfg);
  const auto st = rig.app.self_test();
  for (const auto& c : st.checks) INFO(c.name << ": " << c.detail);
  CHECK(st.ok());
  rig.bench->imu().inject(ENXIO, 1000);
  CHECK_FALSE(rig.app.self_test().ok());
  rig.require_safe_outputs(cfg);  // the self-test leaves the outputs off
}

TEST_CASE("bench app: the log opened at start-up receives the run; a failed self-test leaves none",
          "[firmware][bench_app]") {
  const std::string log = "/tmp/trbc_test_bench_app_g.csv";
  std::remove(log.c_str());
  auto cfg = app_config("sim_attitude_lqr.toml", "/tmp/trbc_test_bench_app_g_unused.csv");
  cfg.experiment.duration = 0.5;
  {
    AppRig rig(cfg);
    auto file = trbc::app::LogFile::open(log, 100 * trbc::app::LogFile::kReserveBytesPerRow);
    REQUIRE(file.ok());
    const auto r = rig.app.run(&file.value());
    REQUIRE(r.reason == trbc::app::StopReason::Completed);
    CHECK(r.log_written);
    CHECK(r.log_file == log);
    CHECK(app_file_lines(log) == static_cast<std::size_t>(r.samples) + 1);
    CHECK_FALSE(std::ifstream(cfg.run.log_file).good());  // the configured path is not used
  }
  CHECK(app_file_lines(log) == 26);  // kept: header + 25 rows
  std::remove(log.c_str());
  {  // Nothing armed, nothing run: the file opened for the log goes again.
    AppRig rig(cfg);
    rig.bench->imu().inject(ENXIO, 1000);
    auto file = trbc::app::LogFile::open(log, 0);
    REQUIRE(file.ok());
    const auto r = rig.app.run(&file.value());
    CHECK(r.reason == trbc::app::StopReason::SelfTestFailed);
    CHECK_FALSE(r.log_written);
    rig.require_safe_outputs(cfg);
  }
  CHECK_FALSE(std::ifstream(log).good());
}

TEST_CASE("bench app: one RUN iteration allocates nothing", "[firmware][bench_app][runtime]") {
  const std::string log = "/tmp/trbc_test_bench_app_f.csv";
  auto cfg = app_config("sim_sec8_5_2.toml", log);
  cfg.run.arm_time = 0.1;
  cfg.run.trim_time = 0.1;
  cfg.run.warmup_samples = 10;
  AppRig rig(cfg);
  trbc::app::BenchReport report;
  REQUIRE(rig.app.prepare(report));
  rig.app.begin_run();
  rig.bench->set_observer(nullptr);  // the test's recorder allocates; the bench does not
  REQUIRE(rig.app.run_sample() == trbc::app::SampleOutcome::Continue);  // the first QP set-up
  REQUIRE(rig.app.loop().wait_next());
  const std::size_t before = tiltctl_test::allocation_count();
  bool ok = true;
  for (int k = 0; k < 600; ++k) {  // through the θ1 step at 10 s
    ok = rig.app.run_sample() == trbc::app::SampleOutcome::Continue && ok;
    ok = rig.app.loop().wait_next() && ok;
  }
  const std::size_t allocations = tiltctl_test::allocation_count() - before;
  CHECK(ok);
  CHECK(allocations == 0);
  CHECK(rig.app.safe());
  rig.require_safe_outputs(cfg);
}
