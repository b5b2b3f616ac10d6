#include "trbc/devices/encoder.hpp"

#include <catch2/catch.hpp>

#include <cmath>

#include <tiltctl/sim/sensors.hpp>

#include "trbc/drivers/counter_eqep.hpp"
#include "trbc/sim/memory_sysfs.hpp"
#include "trbc/sim/sim_counter.hpp"

namespace test_encoder {

// A counter whose count the test sets directly, with an injectable failure.
class ScriptedCounter final : public trbc::hal::QuadCounter {
 public:
  trbc::hal::IoStatus read(std::int64_t& c) noexcept override {
    if (fail_next) {
      fail_next = false;
      return trbc::hal::IoStatus::failure(EIO, "scripted");
    }
    c = count;
    return {};
  }
  trbc::hal::IoStatus zero() noexcept override {
    count = 0;
    return {};
  }
  std::int64_t count = 0;
  bool fail_next = false;
};

TEST_CASE("Encoder equals the library's simulated encoder sample by sample",
          "[firmware][encoder]") {
  // The whole raw path: shaft angle → SimCounter register (u32 text) → CounterEqep → Encoder,
  // against tiltctl::sim::read_encoder on the same true angles.
  trbc::sim::MemorySysfs fs;
  auto sim = trbc::sim::SimCounter::install(fs, trbc::sim::SimCounterConfig{});
  REQUIRE(sim.ok());
  auto counter = trbc::drivers::CounterEqep::open(fs, "48304180");
  REQUIRE(counter.ok());
  auto enc = trbc::devices::Encoder::make(counter.value(), trbc::devices::EncoderConfig{});
  REQUIRE(enc.ok());
  trbc::devices::Encoder e = enc.value();
  REQUIRE(e.zero().ok());

  auto lib = tiltctl::sim::make_quadrature_encoder<double>(4000, 0.0);
  REQUIRE(lib.ok());
  tiltctl::sim::EncoderRateState state;
  const double Ts = 0.02;
  for (int k = 0; k < 1500; ++k) {
    const double t = k * Ts;
    // Swings through negative angles and several turns (counts below 0 and above 2^12).
    const double theta = 0.6 * std::sin(1.3 * t) + 0.05 * t * std::cos(0.4 * t) - 0.2 * t;
    const auto ref = tiltctl::sim::read_encoder(lib.value(), state, theta, Ts);
    sim.value()->set_position(ref.count);
    trbc::devices::EncoderReading out;
    REQUIRE(e.read(Ts, out).ok());
    INFO("sample " << k << " theta " << theta);
    REQUIRE(e.last_count() == ref.count);
    REQUIRE(out.angle == ref.angle);  // bit-identical
    REQUIRE(out.rate == ref.rate);
  }
}

TEST_CASE("Encoder: angle and rate by the closed form; sign; first read after zero",
          "[firmware][encoder]") {
  ScriptedCounter c;
  auto enc = trbc::devices::Encoder::make(c, trbc::devices::EncoderConfig{4000, -1});
  REQUIRE(enc.ok());
  trbc::devices::Encoder e = enc.value();
  c.count = 250;
  REQUIRE(e.zero().ok());
  trbc::devices::EncoderReading r;
  c.count = 1000;  // a quarter turn
  REQUIRE(e.read(0.02, r).ok());
  CHECK(r.angle == Approx(-3.14159265358979323846 / 2));
  CHECK(r.rate == 0);  // no previous sample
  c.count = 1010;
  REQUIRE(e.read(0.02, r).ok());
  CHECK(r.rate == Approx(-10 * 2 * 3.14159265358979323846 / 4000 / 0.02));
  CHECK(e.resolution() == Approx(2 * 3.14159265358979323846 / 4000));
}

TEST_CASE("Encoder: a failed read makes the next rate span the gap", "[firmware][encoder]") {
  ScriptedCounter c;
  auto enc = trbc::devices::Encoder::make(c, trbc::devices::EncoderConfig{});
  REQUIRE(enc.ok());
  trbc::devices::Encoder e = enc.value();
  REQUIRE(e.zero().ok());
  trbc::devices::EncoderReading r;
  REQUIRE(e.read(0.02, r).ok());
  c.count = 40;
  c.fail_next = true;
  r.angle = 123;
  CHECK(e.read(0.02, r).error == EIO);
  CHECK(r.angle == 123);  // unchanged
  REQUIRE(e.read(0.02, r).ok());
  CHECK(r.rate == Approx(40 * 2 * 3.14159265358979323846 / 4000 / 0.04));
  CHECK(e.read(0.0, r).error == EINVAL);
  CHECK(e.read(std::nan(""), r).error == EINVAL);
}

TEST_CASE("Encoder::make refuses bad counts and signs", "[firmware][encoder]") {
  ScriptedCounter c;
  CHECK_FALSE(trbc::devices::Encoder::make(c, trbc::devices::EncoderConfig{0, 1}).ok());
  auto s = trbc::devices::Encoder::make(c, trbc::devices::EncoderConfig{4000, 2});
  REQUIRE_FALSE(s.ok());
  CHECK_THAT(s.message(), Catch::Contains("sign"));
  trbc::devices::Encoder unbound;
  trbc::devices::EncoderReading r;
  CHECK(unbound.read(0.02, r).error == ENODEV);
}

}  // namespace test_encoder
