#include "trbc/devices/mpu6050.hpp"

#include <catch2/catch.hpp>

#include <cmath>

#include "trbc/sim/sim_mpu6050.hpp"

namespace test_mpu6050 {

using trbc::devices::ImuSample;
using trbc::devices::Mpu6050;
using trbc::devices::Mpu6050Config;
using trbc::sim::SimMpu6050;

constexpr double kG = 9.80665;
constexpr double kD2r = 3.14159265358979323846 / 180.0;

Mpu6050 open_ok(SimMpu6050& chip, const Mpu6050Config& c = {}) {
  auto r = Mpu6050::open(chip, c);
  INFO(r.message());
  REQUIRE(r.ok());
  return r.value();
}

TEST_CASE("Mpu6050::open wakes the chip and writes the datasheet registers",
          "[firmware][mpu6050]") {
  SimMpu6050 chip;
  REQUIRE(chip.asleep());  // power-on state: PWR_MGMT_1 = 0x40
  Mpu6050Config c;
  c.dlpf_cfg = 4;
  c.gyro_range_dps = 500;
  c.accel_range_g = 8;
  c.sample_rate_div = 19;
  Mpu6050 imu = open_ok(chip, c);
  CHECK_FALSE(chip.asleep());
  CHECK(chip.reg(0x6B) == 0x01);  // awake, PLL with X gyro reference
  CHECK(chip.reg(0x19) == 19);
  CHECK(chip.reg(0x1A) == 4);
  CHECK(chip.reg(0x1B) == 0x08);  // FS_SEL = 1 in bits 4:3
  CHECK(chip.reg(0x1C) == 0x10);  // AFS_SEL = 2
  CHECK(imu.who_am_i() == 0x68);
  // The configuration went out as one 5-byte burst starting at SMPLRT_DIV.
  bool burst = false;
  for (std::size_t i = 0; i < chip.log_size(); ++i) {
    burst = burst || (chip.log()[i].first_byte == 0x19 && chip.log()[i].n_tx == 5);
  }
  CHECK(burst);
  CHECK(chip.log()[0].first_byte == 0x6B);  // waking comes first
  CHECK(imu.fault_count() == 0);
}

TEST_CASE("Mpu6050::open: WHO_AM_I mismatch names the value; accepted clones",
          "[firmware][mpu6050]") {
  SimMpu6050 chip(0x68, 0x70);
  auto r = Mpu6050::open(chip, Mpu6050Config{});
  REQUIRE_FALSE(r.ok());
  CHECK_THAT(r.message(), Catch::Contains("WHO_AM_I = 0x70"));
  CHECK_THAT(r.message(), Catch::Contains("0x68"));
  Mpu6050Config c;
  c.accepted_who_am_i = {0x68, 0x70, 0, 0};
  c.accepted_count = 2;
  Mpu6050 imu = open_ok(chip, c);
  CHECK(imu.who_am_i() == 0x70);
}

TEST_CASE("Mpu6050::open: a wrong address is a NACK with a hint", "[firmware][mpu6050]") {
  SimMpu6050 chip(0x69);
  auto r = Mpu6050::open(chip, Mpu6050Config{});
  REQUIRE_FALSE(r.ok());
  CHECK_THAT(r.message(), Catch::Contains("0x68"));
  CHECK_THAT(r.message(), Catch::Contains("AD0"));
  Mpu6050Config bad;
  bad.gyro_range_dps = 300;
  CHECK_FALSE(Mpu6050::open(chip, bad).ok());
  bad = Mpu6050Config{};
  bad.dlpf_cfg = 7;
  CHECK_FALSE(Mpu6050::open(chip, bad).ok());
}

TEST_CASE("Mpu6050::read: one 14-byte burst, big-endian sign extension, datasheet scale",
          "[firmware][mpu6050]") {
  SimMpu6050 chip;
  Mpu6050 imu = open_ok(chip);  // ±250 °/s, ±2 g
  ImuSample truth;
  truth.accel[0] = 0.25 * kG;      // 4096 LSB
  truth.accel[1] = -0.5 * kG;      // −8192 LSB: 0xE000
  truth.accel[2] = 1.0 * kG;       // 16384 LSB
  truth.gyro[0] = 10 * kD2r;       // 1310 LSB
  truth.gyro[1] = -100 * kD2r;     // −13100 LSB
  truth.gyro[2] = 0.5 * kD2r;      // 65.5 → 66 LSB (rounded)
  truth.temperature = 36.53 - 10;  // −3400 LSB
  chip.set_truth(truth);
  chip.clear_log();
  ImuSample s;
  REQUIRE(imu.read(s).ok());
  REQUIRE(chip.log_size() == 1);
  CHECK(chip.log()[0].first_byte == 0x3B);
  CHECK(chip.log()[0].n_tx == 1);
  CHECK(chip.log()[0].n_rx == 14);
  CHECK(s.accel[0] == Approx(4096.0 / 16384 * kG));
  CHECK(s.accel[1] == Approx(-8192.0 / 16384 * kG));
  CHECK(s.accel[2] == Approx(kG));
  CHECK(s.gyro[0] == Approx(1310.0 / 131 * kD2r));
  CHECK(s.gyro[1] == Approx(-13100.0 / 131 * kD2r));
  CHECK(s.gyro[2] == Approx(66.0 / 131 * kD2r));
  CHECK(s.temperature == Approx(-3400.0 / 340 + 36.53));
}

TEST_CASE("Mpu6050::read: full scale saturates at the int16 ends", "[firmware][mpu6050]") {
  SimMpu6050 chip;
  Mpu6050Config c;
  c.gyro_range_dps = 2000;
  c.accel_range_g = 16;
  Mpu6050 imu = open_ok(chip, c);
  ImuSample truth;
  truth.accel[0] = 40 * kG;
  truth.accel[1] = -40 * kG;
  truth.gyro[0] = 3000 * kD2r;
  truth.gyro[1] = -3000 * kD2r;
  truth.accel[2] = kG;
  chip.set_truth(truth);
  ImuSample s;
  REQUIRE(imu.read(s).ok());
  CHECK(s.accel[0] == Approx(32767.0 / 2048 * kG));
  CHECK(s.accel[1] == Approx(-32768.0 / 2048 * kG));
  CHECK(s.gyro[0] == Approx(32767.0 / 16.4 * kD2r));
  CHECK(s.gyro[1] == Approx(-32768.0 / 16.4 * kD2r));
  CHECK(s.accel[2] == Approx(2048.0 / 2048 * kG));
}

TEST_CASE("Mpu6050::read: offsets are subtracted", "[firmware][mpu6050]") {
  SimMpu6050 chip;
  Mpu6050 imu = open_ok(chip);
  ImuSample truth;
  truth.gyro[0] = 0.02;
  truth.accel[2] = kG;
  chip.set_truth(truth);
  ImuSample raw, s;
  REQUIRE(imu.read(raw).ok());
  const double off[3] = {raw.gyro[0], 0.001, -0.001};
  imu.set_gyro_offset(off);
  const double aoff[3] = {0, 0, 0.1};
  imu.set_accel_offset(aoff);
  REQUIRE(imu.read(s).ok());
  CHECK(s.gyro[0] == 0.0);
  CHECK(s.gyro[1] == Approx(-0.001));
  CHECK(s.gyro[2] == Approx(0.001));
  CHECK(s.accel[2] == Approx(raw.accel[2] - 0.1));
}

TEST_CASE("Mpu6050: NACK, EBUSY, timeout -> retried, counted, then failed with the errno",
          "[firmware][mpu6050]") {
  for (int err : {ENXIO, EREMOTEIO, EBUSY, ETIMEDOUT}) {
    SimMpu6050 chip;
    Mpu6050Config c;
    c.retries = 2;
    Mpu6050 imu = open_ok(chip, c);
    ImuSample truth;
    truth.accel[2] = kG;
    chip.set_truth(truth);
    ImuSample s;
    // Faults fewer than the attempts (1 + retries = 3): the read succeeds.
    chip.inject(err, 2);
    REQUIRE(imu.read(s).ok());
    CHECK(s.accel[2] == Approx(kG));
    CHECK(imu.fault_count() == 2);
    // As many as the attempts: it fails with that errno, output unchanged.
    chip.inject(err, 3);
    s.accel[2] = -1;
    const trbc::hal::IoStatus st = imu.read(s);
    CHECK_FALSE(st.ok());
    CHECK(st.error == err);
    CHECK(s.accel[2] == -1);
    CHECK(imu.fault_count() == 5);
    REQUIRE(imu.read(s).ok());  // the bus recovered
    CHECK(imu.fault_count() == 5);
  }
}

TEST_CASE("Mpu6050::open survives transient faults within the retries", "[firmware][mpu6050]") {
  SimMpu6050 chip;
  chip.inject(EREMOTEIO, 2);
  Mpu6050 imu = open_ok(chip);
  CHECK(imu.fault_count() == 2);
  SimMpu6050 dead;
  dead.inject(ETIMEDOUT, 100);
  auto r = Mpu6050::open(dead, Mpu6050Config{});
  REQUIRE_FALSE(r.ok());
  CHECK_THAT(r.message(), Catch::Contains("bus held low"));
}

TEST_CASE("Mpu6050: a brown-out (asleep again) is detected and the chip woken",
          "[firmware][mpu6050]") {
  SimMpu6050 chip;
  Mpu6050 imu = open_ok(chip);
  ImuSample truth;
  truth.accel[2] = kG;
  chip.set_truth(truth);
  chip.fall_asleep();
  ImuSample s;
  const trbc::hal::IoStatus st = imu.read(s);
  CHECK(st.error == EAGAIN);
  CHECK(imu.brownout_count() == 1);
  CHECK_FALSE(chip.asleep());
  REQUIRE(imu.read(s).ok());
  CHECK(s.accel[2] == Approx(kG));
  // After a full power cycle the ranges are reset too: the driver rewrites them.
  Mpu6050Config c;
  c.gyro_range_dps = 1000;
  Mpu6050 imu2 = open_ok(chip, c);
  chip.power_cycle();
  CHECK(imu2.read(s).error == EAGAIN);
  CHECK(chip.reg(0x1B) == 0x10);
}

}  // namespace test_mpu6050
