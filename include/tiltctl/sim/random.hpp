#pragma once

/// \file
/// A deterministic, platform-independent random generator for simulation noise: splitmix64
/// expands a 64-bit seed into the state of xoshiro256** (Blackman & Vigna 2018), uniforms take
/// the top bits of its output, and standard normals come from the Box–Muller transform.
///
/// The same seed gives the same sequence bit for bit on every platform with IEEE-754 binary64
/// arithmetic, so the bench firmware (ARM) can reproduce a simulation's noise. That is why the
/// standard library is not used: `std::normal_distribution` differs between standard libraries,
/// and `std::log`/`std::cos` may differ in the last bit between libms. The transform uses its own
/// logarithm and sine/cosine built only from +, −, ×, ÷, `std::sqrt` (all correctly rounded)
/// and `std::frexp` (exact).
/// Bit-exactness also needs the compiler not to fuse or reorder floating-point operations: no
/// `-ffast-math`, and `-ffp-contract=off` on targets with FMA instructions (e.g. Cortex-M7 with
/// a double-precision FPU, x86 with `-mfma`).
///
/// Everything here is run time: noexcept, no allocation, bounded time (no rejection loops).
/// `Rng` is a plain value: copying it forks an identical stream.

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

namespace tiltctl::sim {

static_assert(std::numeric_limits<double>::is_iec559,
              "tiltctl::sim random numbers need IEEE-754 binary64 doubles");

/// State of the generator: the four xoshiro256** words and the cached second Box–Muller value.
/// Build it with `make_rng`; an all-zero `s` is the one invalid state (it outputs zeros forever).
struct Rng {
  std::array<std::uint64_t, 4> s{};  ///< xoshiro256** state
  double spare = 0.0;                ///< the second normal of the last Box–Muller pair
  bool has_spare = false;            ///< true when `spare` has not been returned yet
};

/// One step of splitmix64 (Steele, Lea & Flood 2014): advances `state` by the golden-ratio
/// increment and returns its mixed value. Used to seed; also a fine 64-bit hash of a counter.
constexpr std::uint64_t splitmix64(std::uint64_t& state) noexcept;

/// A generator seeded from `seed`: the four state words are four successive splitmix64 outputs
/// (the seeding the xoshiro authors recommend). Any seed, 0 included, gives a valid state.
constexpr Rng make_rng(std::uint64_t seed) noexcept;

/// The next 64 random bits (xoshiro256**). A cached normal stays cached: the next
/// `standard_normal` returns it whatever was drawn in between.
constexpr std::uint64_t next_u64(Rng& rng) noexcept;

/// Uniform in [0, 1): the top 53 bits of one draw times 2⁻⁵³ for double (every value a multiple
/// of 2⁻⁵³), the top 24 bits times 2⁻²⁴ for float (so 1.0f cannot occur by rounding). One draw.
template <class Scalar = double>
Scalar uniform(Rng& rng) noexcept;

/// Uniform in [lo, hi] as lo + (hi − lo) u (hi itself only by rounding). One draw.
template <class Scalar>
Scalar uniform(Rng& rng, Scalar lo, Scalar hi) noexcept;

/// Standard normal N(0, 1), always finite (|z| < 8.6). Each Box–Muller pair costs two draws and
/// gives two values: a call with no cached value draws a pair, returns the first and caches the
/// second; the next call returns the cache. Computed in double and rounded for float, so float
/// and double simulations see the same noise.
template <class Scalar = double>
Scalar standard_normal(Rng& rng) noexcept;

/// N(mean, sigma²) = mean + sigma · standard_normal (sigma = 0 gives `mean` exactly).
template <class Scalar>
Scalar normal(Rng& rng, Scalar mean, Scalar sigma) noexcept;

}  // namespace tiltctl::sim

// The helpers live in tiltctl::detail (a tiltctl::sim::detail would hide it from sim code).
namespace tiltctl::detail {
/// ln x for finite x > 0 (normal numbers), from +, −, ×, ÷ only: x = m 2^e with m in [√½, √2),
/// ln m = 2 atanh(s), s = (m − 1)/(m + 1), |s| <= 0.172, by its series to s²¹ (error < 1e-19
/// before rounding; about 2 ulp after). Deterministic, unlike a libm's `log`.
inline double log_positive(double x) noexcept;
/// sin(2π u) and cos(2π u) for u in [0, 1): the quadrant and the reflection to [0, π/4] are
/// taken exactly on u, then Taylor polynomials to x¹⁷/x¹⁸ (about 3 ulp). Deterministic.
inline void sincos_turn(double u, double& sin_out, double& cos_out) noexcept;
/// x rotated left by k bits, 0 < k < 64.
constexpr std::uint64_t rng_rotl(std::uint64_t x, int k) noexcept {
  return (x << k) | (x >> (64 - k));
}
}  // namespace tiltctl::detail

namespace tiltctl::sim {

// ---------------------------------------------------------------------------------------------

constexpr std::uint64_t splitmix64(std::uint64_t& state) noexcept {
  state += 0x9E3779B97F4A7C15ull;  // unsigned: wraps modulo 2^64 by definition
  std::uint64_t z = state;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

constexpr Rng make_rng(std::uint64_t seed) noexcept {
  Rng rng;
  std::uint64_t state = seed;
  for (std::uint64_t& word : rng.s) word = splitmix64(state);
  // splitmix64 is a bijection of its counter, so four successive outputs are never all zero.
  return rng;
}

constexpr std::uint64_t next_u64(Rng& rng) noexcept {
  std::array<std::uint64_t, 4>& s = rng.s;
  const std::uint64_t result = detail::rng_rotl(s[1] * 5u, 7) * 9u;
  const std::uint64_t t = s[1] << 17;
  s[2] ^= s[0];
  s[3] ^= s[1];
  s[1] ^= s[2];
  s[0] ^= s[3];
  s[2] ^= t;
  s[3] = detail::rng_rotl(s[3], 45);
  return result;
}

template <class Scalar>
Scalar uniform(Rng& rng) noexcept {
  static_assert(std::is_same<Scalar, float>::value || std::is_same<Scalar, double>::value,
                "uniform<Scalar>: float or double");
  const std::uint64_t bits = next_u64(rng);
  if constexpr (std::is_same<Scalar, float>::value) {
    return static_cast<float>(bits >> 40) * 0x1.0p-24f;  // 24 bits: exact in a float
  } else {
    return static_cast<double>(bits >> 11) * 0x1.0p-53;  // 53 bits: exact in a double
  }
}

template <class Scalar>
Scalar uniform(Rng& rng, Scalar lo, Scalar hi) noexcept {
  return lo + (hi - lo) * uniform<Scalar>(rng);
}

}  // namespace tiltctl::sim

namespace tiltctl::detail {

inline double log_positive(double x) noexcept {
  int e = 0;
  double m = std::frexp(x, &e);  // exact: x = m 2^e, m in [0.5, 1)
  if (m < 0.70710678118654752440) {
    m *= 2.0;
    --e;
  }
  const double s = (m - 1.0) / (m + 1.0);
  const double z = s * s;
  // 2 atanh(s) = 2 s (1 + z/3 + z²/5 + ... + z¹⁰/21), Horner from the smallest term.
  double p = 1.0 / 21.0;
  p = 1.0 / 19.0 + z * p;
  p = 1.0 / 17.0 + z * p;
  p = 1.0 / 15.0 + z * p;
  p = 1.0 / 13.0 + z * p;
  p = 1.0 / 11.0 + z * p;
  p = 1.0 / 9.0 + z * p;
  p = 1.0 / 7.0 + z * p;
  p = 1.0 / 5.0 + z * p;
  p = 1.0 / 3.0 + z * p;
  p = 1.0 + z * p;
  return static_cast<double>(e) * 0.69314718055994530942 + 2.0 * s * p;
}

inline void sincos_turn(double u, double& sin_out, double& cos_out) noexcept {
  const double v = 4.0 * u;  // exact (a power of two)
  const int quadrant = static_cast<int>(v) & 3;
  double f = v - static_cast<double>(static_cast<int>(v));  // exact, in [0, 1)
  const bool reflect = f > 0.5;
  if (reflect) f = 1.0 - f;                     // exact (Sterbenz)
  const double x = f * 1.57079632679489661923;  // in [0, π/4]
  const double z = x * x;
  // sin x = x + x z (−1/3! + z (1/5! − ...)), to x¹⁷/17!; all factorials are exact doubles.
  double ps = 1.0 / 355687428096000.0;
  ps = -1.0 / 1307674368000.0 + z * ps;
  ps = 1.0 / 6227020800.0 + z * ps;
  ps = -1.0 / 39916800.0 + z * ps;
  ps = 1.0 / 362880.0 + z * ps;
  ps = -1.0 / 5040.0 + z * ps;
  ps = 1.0 / 120.0 + z * ps;
  ps = -1.0 / 6.0 + z * ps;
  double sn = x + x * (z * ps);
  // cos x = 1 + z (−1/2! + z (1/4! − ...)), to x¹⁸/18!.
  double pc = -1.0 / 6402373705728000.0;
  pc = 1.0 / 20922789888000.0 + z * pc;
  pc = -1.0 / 87178291200.0 + z * pc;
  pc = 1.0 / 479001600.0 + z * pc;
  pc = -1.0 / 3628800.0 + z * pc;
  pc = 1.0 / 40320.0 + z * pc;
  pc = -1.0 / 720.0 + z * pc;
  pc = 1.0 / 24.0 + z * pc;
  pc = -1.0 / 2.0 + z * pc;
  double cs = 1.0 + z * pc;
  if (reflect) {  // sin(π/2 − x) = cos x
    const double tmp = sn;
    sn = cs;
    cs = tmp;
  }
  switch (quadrant) {  // rotate by quadrant · π/2 (negations are exact)
    case 0:
      sin_out = sn;
      cos_out = cs;
      break;
    case 1:
      sin_out = cs;
      cos_out = -sn;
      break;
    case 2:
      sin_out = -sn;
      cos_out = -cs;
      break;
    default:
      sin_out = -cs;
      cos_out = sn;
      break;
  }
}

}  // namespace tiltctl::detail

namespace tiltctl::sim {

template <class Scalar>
Scalar standard_normal(Rng& rng) noexcept {
  if (rng.has_spare) {
    rng.has_spare = false;
    return static_cast<Scalar>(rng.spare);
  }
  const double u1 = uniform<double>(rng);
  const double u2 = uniform<double>(rng);
  // 1 − u1 is exact and lies in [2⁻⁵³, 1], so the logarithm is finite: r <= sqrt(106 ln 2).
  const double r = std::sqrt(-2.0 * detail::log_positive(1.0 - u1));
  double s = 0.0;
  double c = 0.0;
  detail::sincos_turn(u2, s, c);
  rng.spare = r * s;
  rng.has_spare = true;
  return static_cast<Scalar>(r * c);
}

template <class Scalar>
Scalar normal(Rng& rng, Scalar mean, Scalar sigma) noexcept {
  return mean + sigma * standard_normal<Scalar>(rng);
}

}  // namespace tiltctl::sim
