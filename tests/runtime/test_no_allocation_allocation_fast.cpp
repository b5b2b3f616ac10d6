// The fixed-rotor fast path (PX4 sequential desaturation, the pseudo-inverse test, the slew
// limit) allocates nothing, in double and float, in every airmode.

#include <catch2/catch.hpp>

#include <limits>

#include <tiltctl/allocation/desaturation.hpp>
#include <tiltctl/dynamics.hpp>

#include "tiltctl_test/no_allocation.hpp"

TEMPLATE_TEST_CASE("fixed-rotor desaturation does not allocate", "[runtime][allocation]", float,
                   double) {
  using S = TestType;
  const auto hexa = tiltctl::make_fixed_hexa<S>();
  const auto octo = tiltctl::make_fixed_octo<S>();
  REQUIRE(hexa.ok());
  REQUIRE(octo.ok());
  tiltctl::FixedRotorMixerSettings<S, 8> slewed;
  slewed.slew_time.setConstant(S(0.2));
  const auto m8 = tiltctl::make_fixed_rotor_mixer(octo.value(), slewed);
  REQUIRE(m8.ok());
  tiltctl::FixedRotorMixer<S, 6> m6[3];
  const tiltctl::Airmode modes[3] = {tiltctl::Airmode::Disabled, tiltctl::Airmode::RollPitch,
                                     tiltctl::Airmode::RollPitchYaw};
  for (int k = 0; k < 3; ++k) {
    tiltctl::FixedRotorMixerSettings<S, 6> s;
    s.airmode = modes[k];
    auto m = tiltctl::make_fixed_rotor_mixer(hexa.value(), s);
    REQUIRE(m.ok());
    m6[k] = m.value();
  }
  tiltctl::MixerOutput<S, 6> out6;
  tiltctl::MixerOutput<S, 8> out8;
  tiltctl::Vector<S, 6> f6;
  tiltctl::Vector<S, 8> f8 = tiltctl::Vector<S, 8>::Zero();
  tiltctl::Vector<S, 6> w;
  int calls = 0;
  tiltctl_test::NoAllocationScope guard;
  for (int n = 0; n < 20; ++n) {
    // From hover to saturating roll, pitch and yaw demands, and a non-finite one.
    const S a = S(n) / S(19);
    w << S(8) * a, S(-6) * a, S(0.5) * a, S(0), S(0), S(14.7) + S(120) * a;
    if (n == 19) w(1) = std::numeric_limits<S>::quiet_NaN();
    for (int k = 0; k < 3; ++k) {
      calls += tiltctl::desaturate(m6[k], w, out6) != tiltctl::Status::Ok ? 1 : 0;
    }
    calls += tiltctl::pinv_feasible(m6[0], w, f6) ? 1 : 0;
    calls += tiltctl::desaturate(m8.value(), w, out8.u, S(0.01), out8) == tiltctl::Status::Ok;
    calls += tiltctl::pinv_feasible(m8.value(), w, f8, S(0.01), f8) ? 1 : 0;
  }
  CHECK(guard.release() == 0);
  CHECK(calls > 0);
}
