#include "trbc/devices/tilt_servo.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

namespace test_tilt_servo {

class ServoPwm final : public trbc::hal::PwmChannel {
 public:
  trbc::hal::IoStatus configure(std::uint64_t p, std::uint64_t d) noexcept override {
    period = p;
    duty = d;
    ++configures;
    return {};
  }
  trbc::hal::IoStatus set_duty_ns(std::uint64_t d) noexcept override {
    duty = d;
    return {};
  }
  trbc::hal::IoStatus disable() noexcept override { return {}; }
  std::uint64_t duty_ns() const noexcept override { return duty; }
  std::uint64_t period_ns() const noexcept override { return period; }
  std::uint64_t period = 0, duty = 0;
  int configures = 0;
};

constexpr double kDeg = 3.14159265358979323846 / 180.0;

TEST_CASE("TiltServo: linear map, 50 Hz frame, neutral at 1500 us", "[firmware][servo]") {
  ServoPwm pwm;
  auto s = trbc::devices::TiltServo::make(pwm, trbc::devices::ServoConfig{});
  REQUIRE(s.ok());
  trbc::devices::TiltServo servo = s.value();
  REQUIRE(servo.arm().ok());
  CHECK(pwm.period == 20000000);
  CHECK(pwm.duty == 1500000);
  // 572.96 us/rad is 10.000 us per degree.
  CHECK(servo.pulse_us_for(10 * kDeg) == Approx(1600).margin(0.01));
  CHECK(servo.angle_for(1600) == Approx(10 * kDeg).epsilon(1e-4));
  REQUIRE(servo.set_angle(15 * kDeg).ok());
  CHECK_FALSE(servo.last_clamped());
  CHECK(static_cast<double>(pwm.duty) == Approx(1650000).margin(20));
  CHECK(servo.last_pulse_us() == Approx(1650).margin(0.02));
}

TEST_CASE("TiltServo clamps to the mechanism; NaN goes neutral", "[firmware][servo]") {
  ServoPwm pwm;
  auto s = trbc::devices::TiltServo::make(pwm, trbc::devices::ServoConfig{});
  REQUIRE(s.ok());
  trbc::devices::TiltServo servo = s.value();
  CHECK(servo.set_angle(0.1).error == EPERM);
  REQUIRE(servo.neutral().ok());  // arms
  CHECK(pwm.configures == 1);
  REQUIRE(servo.set_angle(1.0).ok());
  CHECK(servo.last_clamped());
  CHECK(servo.last_pulse_us() == Approx(1500 + 572.96 * 0.3491));
  REQUIRE(servo.set_angle(-0.2).ok());
  CHECK(servo.last_clamped());
  CHECK(pwm.duty == 1500000);
  REQUIRE(servo.set_angle(std::numeric_limits<double>::quiet_NaN()).ok());
  CHECK(servo.last_clamped());
  CHECK(pwm.duty == 1500000);
  REQUIRE(servo.set_angle(0.2).ok());
  CHECK_FALSE(servo.last_clamped());
}

TEST_CASE("TiltServo: a reversed servo and a mechanism around zero", "[firmware][servo]") {
  ServoPwm pwm;
  trbc::devices::ServoConfig c;
  c.us_per_rad = -572.96;
  c.min_angle = -0.2;
  c.max_angle = 0.3;
  auto s = trbc::devices::TiltServo::make(pwm, c);
  REQUIRE(s.ok());
  CHECK(s.value().pulse_us_for(0.3) == Approx(1500 - 572.96 * 0.3));
  CHECK(s.value().pulse_us_for(-1) == Approx(1500 + 572.96 * 0.2));
}

TEST_CASE("TiltServo::make refuses maps leaving the pulse range", "[firmware][servo]") {
  ServoPwm pwm;
  trbc::devices::ServoConfig c;
  c.max_angle = 2.0;  // 1500 + 1146 us > 2100
  auto r = trbc::devices::TiltServo::make(pwm, c);
  REQUIRE_FALSE(r.ok());
  CHECK_THAT(r.message(), Catch::Contains("outside the pulse limits"));
  c = trbc::devices::ServoConfig{};
  c.us_per_rad = 0;
  CHECK_FALSE(trbc::devices::TiltServo::make(pwm, c).ok());
  c = trbc::devices::ServoConfig{};
  c.min_angle = 0.4;
  CHECK_FALSE(trbc::devices::TiltServo::make(pwm, c).ok());
  c = trbc::devices::ServoConfig{};
  c.period_ns = 2'000'000;  // "2.000 ns" read as 2 ms: no room for a 2.1 ms pulse
  auto p = trbc::devices::TiltServo::make(pwm, c);
  REQUIRE_FALSE(p.ok());
  CHECK_THAT(p.message(), Catch::Contains("period"));
}

}  // namespace test_tilt_servo
