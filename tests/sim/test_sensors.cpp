// Sensor models: quadrature encoder (floor quantisation, exact multiples, negative angles,
// backward-difference rate) and noisy channel (statistics, random walk, determinism), and
// their documented answer to non-finite inputs.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <tiltctl/sim/sensors.hpp>

using tiltctl::sim::QuadratureEncoder;

namespace {
constexpr double kSensorsTwoPi = 6.283185307179586;
}  // namespace

TEMPLATE_TEST_CASE("encoder quantisation error lies between -delta and 0", "[sim][sensors]", float,
                   double) {
  using S = TestType;
  const auto made = tiltctl::sim::make_quadrature_encoder<S>();
  REQUIRE(made.ok());
  const QuadratureEncoder<S>& enc = made.value();
  CHECK(enc.counts_per_rev == 4000);
  const S delta = enc.resolution();
  CHECK(static_cast<double>(delta) == Approx(kSensorsTwoPi / 4000).epsilon(1e-7));
  tiltctl::sim::Rng rng = tiltctl::sim::make_rng(3);
  for (int k = 0; k < 20000; ++k) {
    const S theta = tiltctl::sim::uniform(rng, S(-7), S(7));
    const std::int64_t c = enc.count(theta);
    // count is the largest k with angle(k) <= theta, exactly.
    REQUIRE(enc.angle(c) <= theta);
    REQUIRE(theta < enc.angle(c + 1));
    const S err = enc.measure(theta) - theta;
    REQUIRE(err <= S(0));
    REQUIRE(err > -delta * S(1.0001));
    // and it is the floor of the angle in counts
    REQUIRE(std::abs(static_cast<double>(c) -
                     std::floor(static_cast<double>(theta) / static_cast<double>(delta))) <= 1.0);
  }
}

TEMPLATE_TEST_CASE("encoder counts exact multiples exactly, negative angles by floor",
                   "[sim][sensors]", float, double) {
  using S = TestType;
  QuadratureEncoder<S> enc;  // 4000 counts per revolution, zero at 0
  for (std::int64_t k = -12000; k <= 12000; k += 7) REQUIRE(enc.count(enc.angle(k)) == k);
  const S delta = enc.resolution();
  CHECK(enc.count(S(0)) == 0);
  CHECK(enc.count(delta / 2) == 0);
  CHECK(enc.count(-delta / 2) == -1);  // floor, not truncation towards zero
  CHECK(enc.count(S(-1e-6)) == -1);
  CHECK(enc.count(-delta) == -1);
  CHECK(enc.count(-delta * S(1.5)) == -2);
  CHECK(enc.count(S(kSensorsTwoPi)) == 4000);
  CHECK(enc.count(S(-kSensorsTwoPi)) == -4000);
  CHECK(enc.measure(S(-0.3)) <= S(-0.3));
  // Counts are relative to the angle at power-up.
  const auto offset = tiltctl::sim::make_quadrature_encoder<S>(1000, S(-0.35));
  REQUIRE(offset.ok());
  CHECK(offset.value().count(S(-0.35)) == 0);
  CHECK(offset.value().count(S(-0.35) + offset.value().resolution() * S(10.5)) == 10);
  CHECK(offset.value().angle(0) == S(-0.35));
}

TEMPLATE_TEST_CASE("encoder gives invalid counts and NaN angles for non-finite input",
                   "[sim][sensors]", float, double) {
  using S = TestType;
  QuadratureEncoder<S> enc;
  const S nan = std::numeric_limits<S>::quiet_NaN(), inf = std::numeric_limits<S>::infinity();
  CHECK(enc.count(nan) == QuadratureEncoder<S>::invalid_count);
  CHECK(enc.count(inf) == QuadratureEncoder<S>::invalid_count);
  CHECK(enc.count(-inf) == QuadratureEncoder<S>::invalid_count);
  CHECK(enc.count(S(1e30)) == QuadratureEncoder<S>::invalid_count);  // beyond 2^(digits-1)
  CHECK(std::isnan(enc.angle(QuadratureEncoder<S>::invalid_count)));
  CHECK(std::isnan(enc.measure(nan)));
  CHECK(std::isnan(enc.measure(inf)));
  tiltctl::sim::EncoderRateState st;
  const auto r = tiltctl::sim::read_encoder(enc, st, nan, S(0.02));
  CHECK(r.count == QuadratureEncoder<S>::invalid_count);
  CHECK(std::isnan(r.angle));
  CHECK(std::isnan(r.rate));
  CHECK(st.missed == 1);
}

TEST_CASE("make_quadrature_encoder refuses bad parameters", "[sim][sensors]") {
  const auto bad = tiltctl::sim::make_quadrature_encoder<double>(0);
  CHECK(bad.status() == tiltctl::Status::InvalidArgument);
  CHECK_THAT(bad.message(), Catch::StartsWith("make_quadrature_encoder: counts_per_rev = 0"));
  CHECK_FALSE(
      tiltctl::sim::make_quadrature_encoder<double>(4000, std::numeric_limits<double>::quiet_NaN())
          .ok());
}

TEMPLATE_TEST_CASE("encoder rate of a ramp is exact up to delta/Ts", "[sim][sensors]", float,
                   double) {
  using S = TestType;
  QuadratureEncoder<S> enc;
  const S Ts = S(0.02), delta = enc.resolution();
  for (const double omega : {0.7, -2.3, 12.5}) {
    tiltctl::sim::EncoderRateState st;
    const int n = 500;
    for (int k = 0; k <= n; ++k) {
      const S theta = static_cast<S>(omega * 0.02 * k);
      const auto r = tiltctl::sim::read_encoder(enc, st, theta, Ts);
      REQUIRE(std::abs(static_cast<double>(r.rate) - (k == 0 ? 0.0 : omega)) <=
              static_cast<double>(delta / Ts) * 1.0001);
    }
    // Over the whole ramp the backward differences telescope: exact mean rate.
    const double mean_rate = static_cast<double>(enc.angle(st.previous_count)) / (n * 0.02);
    CHECK(mean_rate == Approx(omega).margin(static_cast<double>(delta) / (n * 0.02) * 1.0001));
  }
  // A missed sample: NaN, then the difference over the whole gap.
  tiltctl::sim::EncoderRateState st;
  CHECK(tiltctl::sim::encoder_rate(enc, st, 0, Ts) == S(0));
  CHECK(std::isnan(tiltctl::sim::encoder_rate(enc, st, QuadratureEncoder<S>::invalid_count, Ts)));
  CHECK(tiltctl::sim::encoder_rate(enc, st, 40, Ts) == Approx(40 * delta / (2 * Ts)));
  CHECK(st.missed == 0);
  CHECK(std::isnan(tiltctl::sim::encoder_rate(enc, st, 41, S(0))));
  CHECK(st.previous_count == 40);  // a bad Ts leaves the state alone
}

TEMPLATE_TEST_CASE("noisy channel: sigma = 0 is exact, statistics match", "[sim][sensors]", float,
                   double) {
  using S = TestType;
  tiltctl::sim::Rng rng = tiltctl::sim::make_rng(11);
  const auto exact = tiltctl::sim::make_noisy_channel(S(0));
  REQUIRE(exact.ok());
  tiltctl::sim::NoisyChannelState<S> st;
  for (const S v : {S(0.1), S(-3.25), S(1e-7), S(12345.678f)}) {
    CHECK(tiltctl::sim::measure(exact.value(), st, rng, v) == v);
  }
  const auto biased = tiltctl::sim::make_noisy_channel(S(0), S(0.25));
  REQUIRE(biased.ok());
  CHECK(tiltctl::sim::measure(biased.value(), st, rng, S(1)) == S(1.25));

  const double sigma = 0.1, bias = 0.05;
  const auto ch = tiltctl::sim::make_noisy_channel(S(sigma), S(bias));
  REQUIRE(ch.ok());
  const int n = 200000;
  double sum = 0.0, sum2 = 0.0;
  for (int k = 0; k < n; ++k) {
    const double value = std::sin(0.01 * k);
    const double e =
        static_cast<double>(tiltctl::sim::measure(ch.value(), st, rng, static_cast<S>(value))) -
        static_cast<double>(static_cast<S>(value));
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  CHECK(std::fabs(mean - bias) < 4 * sigma / std::sqrt(double(n)));
  CHECK(std::fabs(sd - sigma) < 4 * sigma / std::sqrt(2.0 * n) + 1e-6);
}

TEMPLATE_TEST_CASE("noisy channel: the bias walk grows sigma_b^2 Ts per sample", "[sim][sensors]",
                   float, double) {
  using S = TestType;
  const double sigma_b = 0.5, Ts = 0.02;
  const auto ch = tiltctl::sim::make_noisy_channel(S(0), S(0), S(sigma_b), S(Ts));
  REQUIRE(ch.ok());
  tiltctl::sim::Rng rng = tiltctl::sim::make_rng(12);
  tiltctl::sim::NoisyChannelState<S> st;
  // With sigma = 0 successive measurements differ by the walk increments, N(0, sigma_b² Ts).
  const int n = 200000;
  double prev = static_cast<double>(tiltctl::sim::measure(ch.value(), st, rng, S(0)));
  CHECK(prev == 0.0);  // b(0) = 0
  double sum = 0.0, sum2 = 0.0;
  for (int k = 0; k < n; ++k) {
    const double y = static_cast<double>(tiltctl::sim::measure(ch.value(), st, rng, S(0)));
    sum += y - prev;
    sum2 += (y - prev) * (y - prev);
    prev = y;
  }
  const double var = sigma_b * sigma_b * Ts;
  CHECK(std::fabs(sum / n) < 4 * std::sqrt(var / n));
  CHECK(std::fabs(sum2 / n - var) < 4 * var * std::sqrt(2.0 / n) + 1e-6 * var);
}

TEST_CASE("noisy channel: seeded determinism, fixed draws, NaN for non-finite values",
          "[sim][sensors]") {
  const auto ch = tiltctl::sim::make_noisy_channel(0.2, 0.01, 0.3, 0.02);
  REQUIRE(ch.ok());
  auto run = [&](std::uint64_t seed, int nan_at) {
    tiltctl::sim::Rng rng = tiltctl::sim::make_rng(seed);
    tiltctl::sim::NoisyChannelState<double> st;
    std::vector<double> y;
    for (int k = 0; k < 100; ++k) {
      const double v = k == nan_at ? std::numeric_limits<double>::quiet_NaN() : 0.5;
      y.push_back(tiltctl::sim::measure(ch.value(), st, rng, v));
    }
    return y;
  };
  const std::vector<double> a = run(99, -1), b = run(99, -1), c = run(100, -1), d = run(99, 50);
  CHECK(a == b);
  CHECK(a != c);
  // A NaN value gives a NaN measurement and does not shift the noise of later samples.
  CHECK(std::isnan(d[50]));
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (k != 50) CHECK(d[k] == a[k]);
  }
  tiltctl::sim::Rng r1 = tiltctl::sim::make_rng(5), r2 = r1;
  tiltctl::sim::NoisyChannelState<double> st;
  CHECK(std::isnan(
      tiltctl::sim::measure(ch.value(), st, r1, std::numeric_limits<double>::infinity())));
  // Exactly two normals per call, whatever the parameters.
  r2 = r1;
  const auto off = tiltctl::sim::make_noisy_channel(0.0);
  tiltctl::sim::measure(off.value(), st, r1, 1.0);
  tiltctl::sim::standard_normal<double>(r2);
  tiltctl::sim::standard_normal<double>(r2);
  CHECK(r1.s == r2.s);
  CHECK(r1.has_spare == r2.has_spare);
}

TEST_CASE("make_noisy_channel refuses bad parameters", "[sim][sensors]") {
  const auto neg = tiltctl::sim::make_noisy_channel(-0.1);
  CHECK(neg.status() == tiltctl::Status::InvalidArgument);
  CHECK_THAT(neg.message(), Catch::StartsWith("make_noisy_channel: sigma = -0.1 must be"));
  const auto no_ts = tiltctl::sim::make_noisy_channel(0.1, 0.0, 0.2);
  CHECK_THAT(no_ts.message(), Catch::Contains("Ts = 0 must be finite and > 0"));
  CHECK(tiltctl::sim::make_noisy_channel(0.1, 0.0, 0.0).ok());  // no walk: Ts not needed
  CHECK_FALSE(tiltctl::sim::make_noisy_channel(0.1, std::numeric_limits<double>::infinity()).ok());
}
