// The deterministic generator: reference outputs of splitmix64 and xoshiro256**, the bit-exact
// Box–Muller normals, the accuracy of its own log/sin/cos, statistics, and stream behaviour.
//
// Reference values: computed once with a small python3 script written from the published
// algorithms (Vigna's splitmix64.c and xoshiro256starstar.c, Python integers masked to 64
// bits), independent of the C++ code; the splitmix64 values for seed 1234567 also match the
// ones published with splitmix64. The normals come from a Python mirror of
// tiltctl::detail::log_positive / sincos_turn / standard_normal (same IEEE operations in the
// same order, Python floats being binary64), printed with repr() (shortest round trip).

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <tiltctl/sim/random.hpp>

using tiltctl::sim::Rng;

TEST_CASE("splitmix64 matches its reference outputs", "[sim][random]") {
  std::uint64_t state = 1234567;
  const std::uint64_t expected[5] = {6457827717110365317ull, 3203168211198807973ull,
                                     9817491932198370423ull, 4593380528125082431ull,
                                     16408922859458223821ull};
  for (std::uint64_t e : expected) CHECK(tiltctl::sim::splitmix64(state) == e);
}

TEST_CASE("xoshiro256** seeded by splitmix64 matches its reference outputs", "[sim][random]") {
  Rng zero = tiltctl::sim::make_rng(0);
  CHECK(zero.s[0] == 0xe220a8397b1dcdafull);
  CHECK(zero.s[1] == 0x6e789e6aa1b965f4ull);
  CHECK(zero.s[2] == 0x06c45d188009454full);
  CHECK(zero.s[3] == 0xf88bb8a8724c81ecull);
  const std::uint64_t out0[6] = {0x99ec5f36cb75f2b4ull, 0xbf6e1f784956452aull,
                                 0x1a5f849d4933e6e0ull, 0x6aa594f1262d2d2cull,
                                 0xbba5ad4a1f842e59ull, 0xffef8375d9ebcacaull};
  for (std::uint64_t e : out0) CHECK(tiltctl::sim::next_u64(zero) == e);

  Rng r42 = tiltctl::sim::make_rng(42);
  const std::uint64_t out42[6] = {0x15780b2e0c2ec716ull, 0x6104d9866d113a7eull,
                                  0xae17533239e499a1ull, 0xecb8ad4703b360a1ull,
                                  0xfde6dc7fe2ec5e64ull, 0xc50da53101795238ull};
  for (std::uint64_t e : out42) CHECK(tiltctl::sim::next_u64(r42) == e);

  // Usable at compile time (constexpr): the seeding and the raw draws are pure integer code.
  constexpr std::uint64_t first = [] {
    Rng r = tiltctl::sim::make_rng(2024);
    return tiltctl::sim::next_u64(r);
  }();
  STATIC_REQUIRE(first == 0x0e48715a13d7772eull);
}

TEST_CASE("uniforms take the top bits of each draw", "[sim][random]") {
  Rng d = tiltctl::sim::make_rng(42);
  const double ud[4] = {0.08386297105988216, 0.3789802506626686, 0.6800434110281394,
                        0.9246929453253876};
  for (double e : ud) CHECK(tiltctl::sim::uniform<double>(d) == e);
  Rng f = tiltctl::sim::make_rng(42);
  const float uf[4] = {0.08386296033859253f, 0.37898021936416626f, 0.6800433993339539f,
                       0.9246929287910461f};
  for (float e : uf) CHECK(tiltctl::sim::uniform<float>(f) == e);
  // Extremes: all-zero and all-one draws map to 0 and the largest value below 1.
  CHECK(static_cast<double>(~std::uint64_t(0) >> 11) * 0x1.0p-53 < 1.0);
  CHECK(static_cast<float>(~std::uint64_t(0) >> 40) * 0x1.0p-24f < 1.0f);
  Rng g = tiltctl::sim::make_rng(7);
  for (int k = 0; k < 1000; ++k) {
    const double u = tiltctl::sim::uniform(g, -2.0, 3.0);
    REQUIRE(u >= -2.0);
    REQUIRE(u <= 3.0);
  }
}

TEST_CASE("standard normals are bit-exact Box-Muller pairs", "[sim][random]") {
  Rng d = tiltctl::sim::make_rng(42);
  const double zd[6] = {-0.3032630646787381, 0.28846173882942383, 1.3438117634372808,
                        -0.6879751798977493, 0.38346179126769414, -3.0758989311988945};
  for (double e : zd) CHECK(tiltctl::sim::standard_normal<double>(d) == e);
  // Float is the same stream rounded.
  Rng f = tiltctl::sim::make_rng(42);
  for (double e : zd) CHECK(tiltctl::sim::standard_normal<float>(f) == static_cast<float>(e));
  // A pair costs two draws: after two normals the state is two raw draws further on.
  Rng a = tiltctl::sim::make_rng(9);
  Rng b = a;
  tiltctl::sim::standard_normal<double>(a);
  CHECK(a.has_spare);
  tiltctl::sim::standard_normal<double>(a);
  CHECK_FALSE(a.has_spare);
  tiltctl::sim::next_u64(b);
  tiltctl::sim::next_u64(b);
  CHECK(a.s == b.s);
  CHECK(tiltctl::sim::normal(a, 2.0, 0.0) == 2.0);
}

TEST_CASE("the generator's own log, sin and cos are accurate to a few ulp", "[sim][random]") {
  Rng g = tiltctl::sim::make_rng(123);
  double worst_log = 0.0, worst_trig = 0.0;
  for (int k = 0; k < 200000; ++k) {
    const double x = 1.0 - tiltctl::sim::uniform<double>(g);  // (0, 1], as Box–Muller uses it
    const double l = std::log(x);
    const double err = std::fabs(tiltctl::detail::log_positive(x) - l);
    worst_log = std::max(worst_log, l == 0.0 ? err : err / std::fabs(l));
    const double u = tiltctl::sim::uniform<double>(g);
    double s = 0.0, c = 0.0;
    tiltctl::detail::sincos_turn(u, s, c);
    const double a = 6.283185307179586 * u;
    worst_trig = std::max({worst_trig, std::fabs(s - std::sin(a)), std::fabs(c - std::cos(a))});
  }
  CHECK(worst_log < 8 * std::numeric_limits<double>::epsilon());
  CHECK(worst_trig < 8 * std::numeric_limits<double>::epsilon());
  CHECK(tiltctl::detail::log_positive(1.0) == 0.0);
  CHECK(tiltctl::detail::log_positive(0x1.0p-53) ==
        Approx(-53 * 0.6931471805599453).epsilon(1e-15));
  CHECK(tiltctl::detail::log_positive(10.0) == Approx(std::log(10.0)).epsilon(1e-15));
  double s = 1.0, c = 0.0;
  tiltctl::detail::sincos_turn(0.0, s, c);
  CHECK(s == 0.0);
  CHECK(c == 1.0);
  tiltctl::detail::sincos_turn(0.25, s, c);
  CHECK(s == 1.0);
  CHECK(std::fabs(c) < 1e-16);
}

TEMPLATE_TEST_CASE("1e6 normals have mean 0 and variance 1 within 4 sigma", "[sim][random]", float,
                   double) {
  using S = TestType;
  Rng g = tiltctl::sim::make_rng(20240601);
  const int n = 1000000;
  double sum = 0.0, sum2 = 0.0, sum4 = 0.0;
  int within_one = 0;
  for (int k = 0; k < n; ++k) {
    const double z = static_cast<double>(tiltctl::sim::standard_normal<S>(g));
    REQUIRE(std::isfinite(z));
    sum += z;
    sum2 += z * z;
    sum4 += z * z * z * z;
    within_one += std::fabs(z) < 1.0 ? 1 : 0;
  }
  const double nd = static_cast<double>(n);
  const double mean = sum / nd;
  const double var = sum2 / nd - mean * mean;
  // Standard errors: mean 1/√n, variance √(2/n), fourth moment √(96/n) (E z⁸ = 105, E z⁴ = 3).
  CHECK(std::fabs(mean) < 4.0 / std::sqrt(nd));
  CHECK(std::fabs(var - 1.0) < 4.0 * std::sqrt(2.0 / nd));
  CHECK(std::fabs(sum4 / nd - 3.0) < 4.0 * std::sqrt(96.0 / nd));
  // P(|z| < 1) = 0.682689...: a check of the shape, binomial standard error.
  const double p1 = 0.6826894921370859;
  CHECK(std::fabs(within_one / nd - p1) < 4.0 * std::sqrt(p1 * (1 - p1) / nd));
}

TEMPLATE_TEST_CASE("uniforms have mean 1/2 and variance 1/12 within 4 sigma", "[sim][random]",
                   float, double) {
  using S = TestType;
  Rng g = tiltctl::sim::make_rng(5);
  const int n = 1000000;
  double sum = 0.0, sum2 = 0.0;
  for (int k = 0; k < n; ++k) {
    const S u = tiltctl::sim::uniform<S>(g);
    REQUIRE(u >= S(0));
    REQUIRE(u < S(1));
    sum += static_cast<double>(u);
    sum2 += static_cast<double>(u) * static_cast<double>(u);
  }
  const double nd = static_cast<double>(n);
  const double mean = sum / nd;
  CHECK(std::fabs(mean - 0.5) < 4.0 * std::sqrt(1.0 / 12.0 / nd));
  CHECK(std::fabs(sum2 / nd - mean * mean - 1.0 / 12.0) < 4.0 * std::sqrt(1.0 / 180.0 / nd));
}

TEST_CASE("same seed gives the same sequence, different seeds differ", "[sim][random]") {
  Rng a = tiltctl::sim::make_rng(77), b = tiltctl::sim::make_rng(77),
      c = tiltctl::sim::make_rng(78);
  int differ = 0;
  for (int k = 0; k < 1000; ++k) {
    const double za = tiltctl::sim::standard_normal<double>(a);
    REQUIRE(za == tiltctl::sim::standard_normal<double>(b));
    differ += za != tiltctl::sim::standard_normal<double>(c) ? 1 : 0;
  }
  CHECK(differ == 1000);
  // A copy forks the stream, including a cached normal.
  tiltctl::sim::standard_normal<double>(a);
  REQUIRE(a.has_spare);
  Rng fork = a;
  for (int k = 0; k < 10; ++k) {
    CHECK(tiltctl::sim::standard_normal<double>(fork) == tiltctl::sim::standard_normal<double>(a));
  }
  // Nearby seeds give unrelated states (splitmix64 mixes every bit).
  const Rng s1 = tiltctl::sim::make_rng(1), s2 = tiltctl::sim::make_rng(2);
  for (int i = 0; i < 4; ++i)
    CHECK(s1.s[static_cast<std::size_t>(i)] != s2.s[static_cast<std::size_t>(i)]);
}
