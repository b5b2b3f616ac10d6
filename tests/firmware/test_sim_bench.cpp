// The simulated bench at the raw level: the board's drivers and devices run on it unchanged,
// PWM values become the physical command (ESC fit, servo map), the plant is the library's
// (integrated as run_experiment does), and the counters and IMU registers follow the plant.
#include "trbc/sim/sim_bench.hpp"

#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <string>

#include <tiltctl/sim/rk4.hpp>

#include "trbc/app/bench_drivers.hpp"
#include "trbc/app/config.hpp"
#include "trbc/devices/encoder.hpp"
#include "trbc/devices/esc.hpp"
#include "trbc/devices/mpu6050.hpp"
#include "trbc/devices/tilt_servo.hpp"
#include "trbc/estimation/kalman_angle.hpp"

namespace test_sim_bench {

namespace tb = tiltctl::bench;

trbc::app::FirmwareConfig sb_config(const std::string& extra = "") {
  const std::string text = std::string(R"(
[experiment]
name = "sb"
duration = 1.0
Ts = 0.02
[plant]
parameters = "identified"
[sensors]
theta4_noise_deg = 0.0
gyro_noise_dps = 0.0
[controller]
type = "attitude_lqr"
)") + extra;
  auto r = trbc::app::parse_firmware_config(text, "sb.toml");
  REQUIRE(r.ok());
  return r.value();
}

constexpr std::int64_t kSbTs = 20'000'000;

}  // namespace test_sim_bench

using namespace test_sim_bench;

TEST_CASE("sim bench: PWM state → physical command", "[firmware][sim_bench]") {
  const auto cfg = sb_config();
  auto made = trbc::sim::SimBench::make(cfg);
  REQUIRE(made.ok());
  auto& bench = *made.value();
  auto drivers = trbc::app::open_bench_drivers(bench.sysfs(), cfg.pins, std::chrono::milliseconds(0));
  REQUIRE(drivers.ok());
  auto& d = *drivers.value();
  // Nothing enabled: no thrust, tilts 0.
  auto u = bench.command_from_outputs();
  CHECK(u(0) == 0.0);
  CHECK(u(1) == 0.0);
  CHECK(u(2) == 0.0);
  REQUIRE(d.esc[0].configure(3'333'333, 1'450'000).ok());
  REQUIRE(d.servo[1].configure(20'000'000, 1'600'000).ok());
  u = bench.command_from_outputs();
  const auto fit = tb::esc_fit<double>(0).value();
  CHECK(u(0) == tiltctl::pwm_output(fit, 100.0 * 1'450'000.0 / 3'333'333.0));
  CHECK(u(0) == Approx(1.7).margin(0.25));  // near the trim (ch. IV: about 1450 us)
  CHECK(u(1) == 0.0);
  CHECK(u(3) == Approx(100.0 / cfg.servo.us_per_rad[1]));  // 100 us → 10 deg
  bench.clock().sleep_until(bench.clock().now_ns() + kSbTs);  // the plant receives it
  REQUIRE(d.servo[1].disable().ok());
  CHECK(bench.command_from_outputs()(3) == Approx(100.0 / cfg.servo.us_per_rad[1]));  // held
  REQUIRE(d.esc[0].disable().ok());
  CHECK(bench.command_from_outputs()(0) == 0.0);
}

TEST_CASE("sim bench: held on the stand until the trim lifts it", "[firmware][sim_bench]") {
  const auto cfg = sb_config("[initial]\ntheta2_deg = -5.0\n");
  auto made = trbc::sim::SimBench::make(cfg);
  REQUIRE(made.ok());
  auto& bench = *made.value();
  auto opened = trbc::app::open_bench_drivers(bench.sysfs(), cfg.pins, std::chrono::milliseconds(0));
  REQUIRE(opened.ok());
  auto& d = *opened.value();
  std::array<trbc::devices::Esc, 2> esc;
  for (int i = 0; i < 2; ++i) {
    esc[static_cast<std::size_t>(i)] =
        trbc::devices::Esc::make(d.esc[static_cast<std::size_t>(i)],
                                 trbc::devices::thesis_esc_config(i).value())
            .value();
    REQUIRE(esc[static_cast<std::size_t>(i)].arm().ok());
  }
  const double theta2_0 = bench.state()(tb::kPlantTheta2);
  bench.clock().sleep_until(bench.clock().now_ns() + 50 * kSbTs);  // 1 s at idle
  CHECK_FALSE(bench.released());
  CHECK(bench.state()(tb::kPlantTheta2) == theta2_0);
  for (auto& e : esc) REQUIRE(e.set_thrust(1.7).ok());
  bench.clock().sleep_until(bench.clock().now_ns() + 50 * kSbTs);  // 1 s at the trim
  CHECK(bench.released());
  // At the trim the bench hovers where it was released (pulse quantisation: 1 ns).
  CHECK(bench.state()(tb::kPlantTheta2) == Approx(theta2_0).margin(1e-5));
  CHECK(std::abs(bench.state()(tb::kPlantTheta4)) < 1e-4);
}

TEST_CASE("sim bench: one sample integrates as run_experiment does", "[firmware][sim_bench]") {
  const auto cfg = sb_config("[initial]\ntheta4_deg = 3.0\n");
  trbc::sim::SimBenchOptions free_bench;
  free_bench.stand = false;  // integrate from the first interval
  auto made = trbc::sim::SimBench::make(cfg, free_bench);
  REQUIRE(made.ok());
  auto& bench = *made.value();
  auto opened = trbc::app::open_bench_drivers(bench.sysfs(), cfg.pins, std::chrono::milliseconds(0));
  REQUIRE(opened.ok());
  auto& d = *opened.value();
  REQUIRE(d.esc[0].configure(3'333'333, 1'500'000).ok());
  REQUIRE(d.esc[1].configure(3'333'333, 1'420'000).ok());
  REQUIRE(d.servo[0].configure(20'000'000, 1'550'000).ok());
  REQUIRE(d.servo[1].configure(20'000'000, 1'500'000).ok());
  const tb::BenchCommand<double> u = bench.command_from_outputs();
  tb::PlantVector<double> x = cfg.experiment.initial_state;
  const std::int64_t t0 = bench.clock().now_ns();
  bench.clock().sleep_until(t0 + kSbTs);
  REQUIRE(bench.released());
  const tb::BenchPlant<double> plant = cfg.experiment.plant;
  auto rhs = [&](double, const tb::PlantVector<double>& s, tb::PlantVector<double>& ds) noexcept {
    tb::plant_rhs(plant, s, u, ds);
  };
  tiltctl::sim::rk4_sample(rhs, static_cast<double>(t0) / 1e9, 0.02, cfg.experiment.substeps, x);
  CHECK(bench.state() == x);  // bit for bit
  CHECK(bench.command() == u);
}

TEST_CASE("sim bench: counters and IMU registers follow the plant", "[firmware][sim_bench]") {
  for (const char* eqep : {"counter", "legacy"}) {
    INFO(eqep);
    const auto cfg = sb_config(std::string("[initial]\ntheta1_deg = 2.0\n") +
                               "[pins]\neqep = \"" + eqep + "\"\nencoder_signs = [-1, 1]\n");
    trbc::sim::SimBenchOptions free_bench;
    free_bench.stand = false;
    auto made = trbc::sim::SimBench::make(cfg, free_bench);
    REQUIRE(made.ok());
    auto& bench = *made.value();
    auto opened =
        trbc::app::open_bench_drivers(bench.sysfs(), cfg.pins, std::chrono::milliseconds(0));
    REQUIRE(opened.ok());
    auto& d = *opened.value();
    trbc::devices::EncoderConfig ec;
    ec.sign = -1;
    auto enc_made = trbc::devices::Encoder::make(*d.encoder[0], ec);
    REQUIRE(enc_made.ok());
    auto& enc = enc_made.value();
    // Release with a lateral tilt so θ1 moves.
    REQUIRE(d.esc[0].configure(3'333'333, 1'460'000).ok());
    REQUIRE(d.esc[1].configure(3'333'333, 1'460'000).ok());
    REQUIRE(d.servo[0].configure(20'000'000, 1'700'000).ok());
    bench.clock().sleep_until(bench.clock().now_ns() + kSbTs);
    REQUIRE(enc.zero().ok());
    const double theta1_zero = bench.state()(tb::kPlantTheta1);
    const auto q = tiltctl::sim::make_quadrature_encoder<double>(4000).value();
    const std::int64_t k0 = q.count(theta1_zero);
    bench.clock().sleep_until(bench.clock().now_ns() + 25 * kSbTs);
    trbc::devices::EncoderReading r;
    REQUIRE(enc.read(0.02, r).ok());
    const double theta1 = bench.state()(tb::kPlantTheta1);
    CHECK(std::abs(theta1 - theta1_zero) > 0.01);  // it moved
    CHECK(r.angle == Approx(static_cast<double>(q.count(theta1) - k0) * q.resolution()).margin(1e-12));
    // The IMU: woken by the driver, the accelerometer angle is θ4 (16384 LSB/g quantisation).
    auto imu_made = trbc::devices::Mpu6050::open(bench.imu(), {});
    REQUIRE(imu_made.ok());
    auto& imu = imu_made.value();
    trbc::devices::ImuSample s;
    REQUIRE(imu.read(s).ok());
    const double theta4 = bench.state()(tb::kPlantTheta4);
    CHECK(trbc::estimation::accel_angle(s.accel[1], s.accel[2]) == Approx(theta4).margin(2e-4));
    CHECK(s.gyro[0] == Approx(bench.state()(tb::kPlantTheta4Dot)).margin(2e-3));
  }
}
