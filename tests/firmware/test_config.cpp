// The firmware's configuration reader: the example configs parse, the §8.5.2 one holds the
// library experiment's spec, and bad files give one line naming file, line, column and key.
#include "trbc/app/config.hpp"

#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>
#include <string>

#include <tiltctl/io/experiment_file.hpp>

namespace test_config {

const std::string kConfigDir = std::string(TILTCTL_TEST_DATA_DIR) + "/../../examples/bench_firmware/config";

// A minimal valid configuration (attitude LQR), to which tests append or replace lines.
const char* const kMinimal = R"(
[experiment]
name = "t"
duration = 1.0
Ts = 0.02
[plant]
parameters = "identified"
[controller]
type = "attitude_lqr"
)";

tiltctl::Result<trbc::app::FirmwareConfig> cfgt_parse(const std::string& text) {
  return trbc::app::parse_firmware_config(text, "cfg.toml");
}

// The message of a failed parse (empty when it parsed).
std::string cfgt_error_of(const std::string& text) {
  const auto r = cfgt_parse(text);
  return r.ok() ? std::string() : std::string(r.message());
}

}  // namespace test_config

using namespace test_config;

TEST_CASE("firmware config: the example configurations parse", "[firmware][config]") {
  for (const char* f : {"sim_sec8_5_2.toml", "bench_sec8_5_2.toml", "sim_attitude_lqr.toml",
                        "sim_lqt_tilt.toml"}) {
    INFO(f);
    const auto r = trbc::app::read_firmware_config(kConfigDir + "/" + f);
    REQUIRE(r.ok());
    CHECK(r.value().samples() > 0);
    CHECK(r.value().period_ns() == 20'000'000);
  }
}

TEST_CASE("firmware config: sim_sec8_5_2 is the library's §8.5.2 experiment", "[firmware][config]") {
  const auto fw = trbc::app::read_firmware_config(kConfigDir + "/sim_sec8_5_2.toml");
  const auto lib = tiltctl::io::read_experiment_file(
      std::string(TILTCTL_TEST_DATA_DIR) + "/../../examples/reproduction/sec8_5_2_mpc_full.toml");
  REQUIRE(fw.ok());
  REQUIRE(lib.ok());
  const auto& a = fw.value().experiment;
  const auto& b = lib.value();
  CHECK(a.controller == b.controller);
  CHECK(a.duration == b.duration);
  CHECK(a.Ts == b.Ts);
  CHECK(a.seed == b.seed);
  CHECK(a.substeps == b.substeps);
  CHECK(a.plant.p.a41 == b.plant.p.a41);
  CHECK(a.plant.options.tilt == b.plant.options.tilt);
  CHECK(a.sensors.encoder_counts_per_rev == b.sensors.encoder_counts_per_rev);
  CHECK(a.sensors.theta4_noise == b.sensors.theta4_noise);
  CHECK(a.sensors.gyro_noise == b.sensors.gyro_noise);
  CHECK(a.decoupled.state == b.decoupled.state);
  CHECK(a.decoupled.prediction == b.decoupled.prediction);
  REQUIRE(a.theta1_reference.size() == b.theta1_reference.size());
  REQUIRE(a.theta2_reference.size() == b.theta2_reference.size());
  for (std::size_t i = 0; i < a.theta1_reference.size(); ++i) {
    CHECK(a.theta1_reference[i].t == b.theta1_reference[i].t);
    CHECK(a.theta1_reference[i].value == b.theta1_reference[i].value);
  }
  CHECK(a.initial_state == b.initial_state);
}

TEST_CASE("firmware config: defaults are the thesis bench", "[firmware][config]") {
  const auto r = cfgt_parse(kMinimal);
  REQUIRE(r.ok());
  const auto& c = r.value();
  CHECK(c.pins.esc[0].epwmss == "48302000");
  CHECK(c.pins.servo[1].epwmss == "48304000");
  CHECK(c.pins.servo[1].channel == 1);
  CHECK(c.esc.period_ns == 3'333'333);
  CHECK(c.esc.min_pulse_us == 1000);
  CHECK(c.esc.max_pulse_us == 1700);
  CHECK(c.run.trim_thrust == 1.7);
  CHECK(c.run.warmup_samples == 100);
  CHECK(c.samples() == 50);
  CHECK(c.imu.address == 0x68);
}

TEST_CASE("firmware config: errors name file, line, column and key", "[firmware][config]") {
  SECTION("unknown top-level table") {
    const std::string e = cfgt_error_of(std::string(kMinimal) + "[pinz]\nx = 1\n");
    CHECK(e.rfind("cfg.toml:10:", 0) == 0);
    CHECK(e.find("key \"pinz\": unknown key") != std::string::npos);
  }
  SECTION("unknown key in a firmware table") {
    const std::string e = cfgt_error_of(std::string(kMinimal) + "[esc]\nmin_pulse = 1000\n");
    CHECK(e == "cfg.toml:11:1: key \"esc.min_pulse\": unknown key; the keys allowed here are "
               "period_ns, min_pulse_us, max_pulse_us, idle_pulse_us");
  }
  SECTION("unknown key in an experiment table") {
    const std::string e = cfgt_error_of(std::string(kMinimal) + "horizon = 3\n");
    CHECK(e.rfind("cfg.toml:10:1: key \"controller.horizon\"", 0) == 0);
  }
  SECTION("ESC pulse outside 900..2100 us") {
    const std::string e = cfgt_error_of(std::string(kMinimal) + "[esc]\nmin_pulse_us = 800\n");
    CHECK(e.rfind("cfg.toml:11:16: key \"esc.min_pulse_us\": value 800 must be in [900, 2100] [us]",
                  0) == 0);
  }
  SECTION("ESC min >= max") {
    const std::string e =
        cfgt_error_of(std::string(kMinimal) + "[esc]\nmin_pulse_us = 1500\nmax_pulse_us = 1500\n");
    CHECK(e.rfind("cfg.toml:12:16: key \"esc.max_pulse_us\": min_pulse_us = 1500 is not below", 0) ==
          0);
  }
  SECTION("ESC pulse longer than the period") {
    const std::string e = cfgt_error_of(std::string(kMinimal) +
                                   "[esc]\nperiod_ns = 1500000\nmax_pulse_us = 1700\n");
    CHECK(e.rfind("cfg.toml:12:16: key \"esc.max_pulse_us\": max_pulse_us = 1700 is longer than "
                  "the period (1500 us)",
                  0) == 0);
  }
  SECTION("ESC max pulse beyond the period (pulse inside 900..2100)") {
    const std::string e =
        cfgt_error_of(std::string(kMinimal) + "[esc]\nperiod_ns = 2100000\nmax_pulse_us = 2100\n" +
                 "min_pulse_us = 1000\nidle_pulse_us = 1000\n");
    CHECK(e.empty());  // 2100 us fits a 2.1 ms frame exactly
  }
  SECTION("servo limits that the map cannot reach") {
    const std::string e =
        cfgt_error_of(std::string(kMinimal) + "[servo]\nmax_angle_deg = 80\nus_per_deg = [10, 10]\n");
    CHECK(e.find("key \"servo.us_per_deg\": servo 1: tilt 80 deg needs a 2300 us pulse") !=
          std::string::npos);
  }
  SECTION("Ts <= 0") {
    std::string text = kMinimal;
    text.replace(text.find("Ts = 0.02"), 9, "Ts = 0.0");
    const std::string e = cfgt_error_of(text);
    CHECK(e.rfind("cfg.toml:5:6: key \"experiment.Ts\": value 0 must be > 0 [s]", 0) == 0);
    text.replace(text.find("Ts = 0.0"), 8, "Ts = -0.02");
    CHECK(cfgt_error_of(text).rfind("cfg.toml:5:6: key \"experiment.Ts\": value -0.02 must be > 0", 0) ==
          0);
  }
  SECTION("ESCs and servos on one module") {
    const std::string e = cfgt_error_of(std::string(kMinimal) +
                                   "[pins]\nesc_epwmss = \"48304000\"\n");
    CHECK(e.find("key \"pins.servo_epwmss\"") == std::string::npos);
    CHECK(e.find("key \"pins.esc_epwmss\": ESCs (300 Hz) and servos (50 Hz) on the same") !=
          std::string::npos);
  }
  SECTION("a bad EPWMSS address, a repeated channel") {
    CHECK(cfgt_error_of(std::string(kMinimal) + "[pins]\nesc_epwmss = \"pwmchip3\"\n")
              .find("key \"pins.esc_epwmss\": \"pwmchip3\" is not an EPWMSS address") !=
          std::string::npos);
    CHECK(cfgt_error_of(std::string(kMinimal) + "[pins]\nservo_channels = [1, 1]\n")
              .find("cfg.toml:11:18: key \"pins.servo_channels\": both outputs on channel 1") !=
          std::string::npos);
  }
  SECTION("IMU and run values") {
    CHECK(cfgt_error_of(std::string(kMinimal) + "[imu]\ngyro_range_dps = 300\n")
              .find("key \"imu.gyro_range_dps\": value 300 is not one of 250, 500, 1000, 2000") !=
          std::string::npos);
    CHECK(cfgt_error_of(std::string(kMinimal) + "[run]\nfault_limit = 0\n")
              .find("key \"run.fault_limit\": value 0 must be in [1, 1000]") != std::string::npos);
    CHECK(cfgt_error_of(std::string(kMinimal) + "[run]\ndeadline_policy = \"late\"\n")
              .find("key \"run.deadline_policy\": must be \"skip_ahead\" or \"rebase\"") !=
          std::string::npos);
  }
  SECTION("the bench cannot measure the servo states") {
    std::string text = kMinimal;
    text.replace(text.find("\"attitude_lqr\""), 14, "\"decoupled\"\nstate = \"measured\"");
    CHECK(cfgt_error_of(text).rfind("cfg.toml:10:9: key \"controller.state\": \"measured\" needs the "
                               "servo states",
                               0) == 0);
  }
}

TEST_CASE("firmware config: thesis-style gain files", "[firmware][config]") {
  const std::string dir = "/tmp";
  const std::string good = dir + "/trbc_test_config_K.txt";
  const std::string bad = dir + "/trbc_test_config_K_bad.txt";
  {
    std::ofstream(good) << "# K_att\n1.5 0.25\n-1.5 -0.25\n";
    std::ofstream(bad) << "1 2 3\n4 5 6\n";
  }
  const auto r = trbc::app::parse_firmware_config(
      std::string(kMinimal) + "[gains]\nattitude_K = \"trbc_test_config_K.txt\"\n",
      dir + "/cfg.toml");
  REQUIRE(r.ok());
  REQUIRE(r.value().gains.attitude_K.rows() == 2);
  CHECK(r.value().gains.attitude_K(1, 1) == -0.25);
  const std::string e = cfgt_error_of(std::string(kMinimal) + "[gains]\nattitude_K = \"" + bad + "\"\n");
  CHECK(e.find("key \"gains.attitude_K\": " + bad + ": expected 2x2 matrix, found 2x3") !=
        std::string::npos);
  CHECK(cfgt_error_of(std::string(kMinimal) + "[gains]\nlqt_K_x = \"" + good + "\"\n")
            .find("key \"gains.lqt_K_x\": only for the LQT controllers") != std::string::npos);
  std::remove(good.c_str());
  std::remove(bad.c_str());
}
