#include "trbc/sim/sim_mpu6050.hpp"

#include <catch2/catch.hpp>

namespace test_sim_mpu6050 {

using trbc::sim::SimMpu6050;

std::uint8_t read_reg(SimMpu6050& c, std::uint8_t r) {
  std::uint8_t v = 0xEE;
  REQUIRE(c.transfer(0x68, &r, 1, &v, 1).ok());
  return v;
}

void write_reg(SimMpu6050& c, std::uint8_t r, std::uint8_t v) {
  const std::uint8_t b[2] = {r, v};
  REQUIRE(c.transfer(0x68, b, 2, nullptr, 0).ok());
}

TEST_CASE("SimMpu6050 powers up asleep with the register map's reset values",
          "[firmware][sim][mpu6050]") {
  SimMpu6050 c;
  CHECK(read_reg(c, 0x6B) == 0x40);
  CHECK(read_reg(c, 0x75) == 0x68);
  CHECK(read_reg(c, 0x1B) == 0x00);
  trbc::devices::ImuSample t;
  t.accel[2] = 9.80665;
  t.gyro[0] = 1.0;
  c.set_truth(t);
  std::uint8_t r = 0x3B, d[14];
  REQUIRE(c.transfer(0x68, &r, 1, d, 14).ok());
  for (std::uint8_t b : d) CHECK(b == 0);  // asleep: zeros
  write_reg(c, 0x6B, 0x01);
  REQUIRE(c.transfer(0x68, &r, 1, d, 14).ok());
  CHECK(d[4] == 0x40);  // ACCEL_ZOUT = 16384 = 0x4000
  CHECK(d[5] == 0x00);
  // 1 rad/s = 57.2958 °/s × 131 = 7505.75 → 7506 = 0x1D52
  CHECK(d[8] == 0x1D);
  CHECK(d[9] == 0x52);
}

TEST_CASE("SimMpu6050: auto-increment, read-only registers, DEVICE_RESET",
          "[firmware][sim][mpu6050]") {
  SimMpu6050 c;
  const std::uint8_t burst[5] = {0x19, 7, 3, 0x18, 0x08};
  REQUIRE(c.transfer(0x68, burst, 5, nullptr, 0).ok());
  std::uint8_t r = 0x19, back[4];
  REQUIRE(c.transfer(0x68, &r, 1, back, 4).ok());
  CHECK(back[0] == 7);
  CHECK(back[1] == 3);
  CHECK(back[2] == 0x18);
  CHECK(back[3] == 0x08);
  write_reg(c, 0x75, 0x12);
  CHECK(read_reg(c, 0x75) == 0x68);
  write_reg(c, 0x6B, 0x80);  // reset
  CHECK(read_reg(c, 0x6B) == 0x40);
  CHECK(read_reg(c, 0x19) == 0);
  // A read without a register byte continues from the pointer.
  write_reg(c, 0x6B, 0x01);
  r = 0x6B;
  std::uint8_t a = 0, b = 0;
  REQUIRE(c.transfer(0x68, &r, 1, &a, 1).ok());
  REQUIRE(c.transfer(0x68, nullptr, 0, &b, 1).ok());
  CHECK(a == 0x01);
  CHECK(b == 0x00);  // PWR_MGMT_2
}

TEST_CASE("SimMpu6050: ranges change the raw scale; saturation; temperature",
          "[firmware][sim][mpu6050]") {
  SimMpu6050 c;
  write_reg(c, 0x6B, 0x01);
  trbc::devices::ImuSample t;
  t.accel[0] = -9.80665;  // −1 g
  t.temperature = 36.53 + 1;
  c.set_truth(t);
  std::uint8_t d[14];
  c.sample(d);
  CHECK(d[0] == 0xC0);  // −16384 = 0xC000 at ±2 g
  CHECK(d[1] == 0x00);
  CHECK(d[6] == 0x01);  // 340 = 0x0154
  CHECK(d[7] == 0x54);
  write_reg(c, 0x1C, 0x18);  // ±16 g: −2048 = 0xF800
  c.sample(d);
  CHECK(d[0] == 0xF8);
  CHECK(d[1] == 0x00);
  t.accel[0] = 100 * 9.80665;
  c.set_truth(t);
  c.sample(d);
  CHECK(d[0] == 0x7F);
  CHECK(d[1] == 0xFF);
}

TEST_CASE("SimMpu6050: NACK on a wrong address; injected faults; brown-out",
          "[firmware][sim][mpu6050]") {
  SimMpu6050 c;
  std::uint8_t r = 0x75, v = 0;
  CHECK(c.transfer(0x69, &r, 1, &v, 1).error == ENXIO);
  c.inject(ETIMEDOUT, 2);
  CHECK(c.transfer(0x68, &r, 1, &v, 1).error == ETIMEDOUT);
  CHECK(c.transfer(0x68, &r, 1, &v, 1).error == ETIMEDOUT);
  CHECK(c.transfer(0x68, &r, 1, &v, 1).ok());
  CHECK(c.transfers() == 4);
  CHECK(c.log()[1].error == ETIMEDOUT);
  write_reg(c, 0x6B, 0x01);
  write_reg(c, 0x1B, 0x08);
  c.fall_asleep();
  CHECK(c.asleep());
  CHECK(c.reg(0x1B) == 0x08);  // a brown-out keeps the configuration
  CHECK(c.reg(0x6B) == 0x41);
  c.set_who_am_i(0x70);
  CHECK(read_reg(c, 0x75) == 0x70);
}

}  // namespace test_sim_mpu6050
