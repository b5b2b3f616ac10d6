#include "trbc/devices/esc.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

namespace test_esc {

// A PWM channel that records what it was asked to do.
class RecordingPwm final : public trbc::hal::PwmChannel {
 public:
  trbc::hal::IoStatus configure(std::uint64_t p, std::uint64_t d) noexcept override {
    calls.push_back({'c', p, d});
    period = p;
    duty = d;
    return {};
  }
  trbc::hal::IoStatus set_duty_ns(std::uint64_t d) noexcept override {
    calls.push_back({'d', 0, d});
    if (d > period) return trbc::hal::IoStatus::failure(EINVAL, "duty > period");
    duty = d;
    return {};
  }
  trbc::hal::IoStatus disable() noexcept override { return {}; }
  std::uint64_t duty_ns() const noexcept override { return duty; }
  std::uint64_t period_ns() const noexcept override { return period; }
  struct Call {
    char kind;
    std::uint64_t period, duty;
  };
  std::vector<Call> calls;
  std::uint64_t period = 0, duty = 0;
};

// Thesis eqs 6.2 / 6.3 as printed: thrust [N] of the pulse in % of the 3333 µs period.
double thesis_thrust(int motor, double pulse_us) {
  const double x = 100.0 * pulse_us / (3333333.0 / 1000.0);
  return motor == 0 ? 0.000459 * x * x + 0.036316 * x - 0.944062
                    : 0.000797 * x * x + 0.00904 * x - 0.285380;
}

trbc::devices::Esc make_esc(RecordingPwm& pwm, int motor) {
  auto cfg = trbc::devices::thesis_esc_config(motor);
  REQUIRE(cfg.ok());
  auto esc = trbc::devices::Esc::make(pwm, cfg.value());
  REQUIRE(esc.ok());
  return esc.value();
}

TEST_CASE("thesis ESC config: 300 Hz, 1000-1700 us, the printed fits", "[firmware][esc]") {
  for (int motor : {0, 1}) {
    auto c = trbc::devices::thesis_esc_config(motor);
    REQUIRE(c.ok());
    CHECK(c.value().period_ns == 3333333);
    CHECK(c.value().min_pulse_us == 1000);
    CHECK(c.value().max_pulse_us == 1700);
    CHECK(c.value().idle_pulse_us == 1000);
    RecordingPwm pwm;
    auto esc = make_esc(pwm, motor);
    for (double us = 1000; us <= 1700; us += 50) {
      CHECK(esc.thrust_for(us) == Approx(thesis_thrust(motor, us)).epsilon(1e-6));
    }
  }
  CHECK_FALSE(trbc::devices::thesis_esc_config(2).ok());
}

TEST_CASE("Esc: pulse of a thrust inverts the fit inside the range", "[firmware][esc]") {
  for (int motor : {0, 1}) {
    RecordingPwm pwm;
    auto esc = make_esc(pwm, motor);
    for (double us = 1000; us <= 1700; us += 25) {
      const double f = thesis_thrust(motor, us);
      CHECK(esc.pulse_us_for(f) == Approx(us).margin(1e-3));  // 1 ns
    }
  }
}

TEST_CASE("Esc: arm holds idle, then thrust commands, clamped and NaN-safe", "[firmware][esc]") {
  RecordingPwm pwm;
  auto esc = make_esc(pwm, 0);
  CHECK(esc.set_thrust(1.0).error == EPERM);  // not armed: nothing written
  CHECK(pwm.calls.empty());
  REQUIRE(esc.arm().ok());
  REQUIRE(pwm.calls.size() == 1);
  CHECK(pwm.calls[0].kind == 'c');
  CHECK(pwm.calls[0].period == 3333333);
  CHECK(pwm.calls[0].duty == 1000000);
  CHECK(esc.armed());

  const double f_mid = thesis_thrust(0, 1450);
  REQUIRE(esc.set_thrust(f_mid).ok());
  CHECK_FALSE(esc.last_clamped());
  CHECK(pwm.duty == 1450000);
  CHECK(esc.last_pulse_us() == Approx(1450).margin(1e-6));

  REQUIRE(esc.set_thrust(100.0).ok());  // beyond the fit
  CHECK(esc.last_clamped());
  CHECK(pwm.duty == 1700000);
  REQUIRE(esc.set_thrust(-1.0).ok());
  CHECK(esc.last_clamped());
  CHECK(pwm.duty == 1000000);
  REQUIRE(esc.set_thrust(std::numeric_limits<double>::quiet_NaN()).ok());
  CHECK(esc.last_clamped());
  CHECK(pwm.duty == 1000000);
  CHECK(esc.pulse_us_for(std::numeric_limits<double>::quiet_NaN()) == 1000);
  REQUIRE(esc.set_thrust(std::numeric_limits<double>::infinity()).ok());
  CHECK(pwm.duty == 1000000);  // not finite: the map's low end, never full throttle
  REQUIRE(esc.idle().ok());
  CHECK(pwm.duty == 1000000);
}

TEST_CASE("Esc::make refuses inconsistent configurations, saying what", "[firmware][esc]") {
  RecordingPwm pwm;
  auto base = trbc::devices::thesis_esc_config(1);
  REQUIRE(base.ok());
  auto with = [&](auto edit) {
    trbc::devices::EscConfig c = base.value();
    edit(c);
    return trbc::devices::Esc::make(pwm, c);
  };
  auto r1 = with([](auto& c) { c.min_pulse_us = 1800; });
  REQUIRE_FALSE(r1.ok());
  CHECK_THAT(r1.message(), Catch::Contains("min_pulse_us"));
  auto r2 = with([](auto& c) { c.idle_pulse_us = 1100; });
  REQUIRE_FALSE(r2.ok());
  CHECK_THAT(r2.message(), Catch::Contains("idle_pulse_us"));
  auto r3 = with([](auto& c) { c.period_ns = 1'500'000; });
  REQUIRE_FALSE(r3.ok());
  CHECK_THAT(r3.message(), Catch::Contains("period"));
  auto r4 = with([](auto& c) { c.max_pulse_us = 2000; });  // 60 % > the fit's 51 %
  REQUIRE_FALSE(r4.ok());
  CHECK_THAT(r4.message(), Catch::Contains("fitted range"));
  auto r5 = with([](auto& c) { c.min_pulse_us = std::nan(""); });
  REQUIRE_FALSE(r5.ok());
  trbc::devices::Esc unbound;
  CHECK(unbound.arm().error == ENODEV);
}

}  // namespace test_esc
