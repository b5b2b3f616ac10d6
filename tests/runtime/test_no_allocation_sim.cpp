// The fixed-size RK4 integrator and the run-time simulation building blocks allocate nothing.

#include <catch2/catch.hpp>

#include <cmath>

#include <tiltctl/sim/actuators.hpp>
#include <tiltctl/sim/metrics.hpp>
#include <tiltctl/sim/random.hpp>
#include <tiltctl/sim/rk4.hpp>
#include <tiltctl/sim/sensors.hpp>

#include "tiltctl_test/no_allocation.hpp"

TEMPLATE_TEST_CASE("rk4_sample does not allocate", "[runtime][sim]", float, double) {
  using S = TestType;
  const Eigen::Matrix<S, 6, 6> A = Eigen::Matrix<S, 6, 6>::Identity() * S(-0.5);
  auto f = [&](S, const Eigen::Matrix<S, 6, 1>& x, Eigen::Matrix<S, 6, 1>& xd) noexcept {
    xd.noalias() = A * x;
  };
  Eigen::Matrix<S, 6, 1> x = Eigen::Matrix<S, 6, 1>::Ones();
  int steps = 0;
  tiltctl_test::NoAllocationScope guard;
  for (int k = 0; k < 10; ++k) steps += tiltctl::sim::rk4_sample(f, S(0), S(0.02), 5, x);
  REQUIRE(guard.release() == 0);
  CHECK(steps == 50);
  CHECK(x(0) < S(1));
}

// The run-time simulation building blocks: generator, sensors, actuators, running statistics.
// Their set-up (make_*) runs before the scope and may allocate (a Result carries a string).

TEMPLATE_TEST_CASE("sim generator, sensors, actuators and RunningStats do not allocate",
                   "[runtime][sim]", float, double) {
  using S = TestType;
  using V4 = Eigen::Matrix<S, 4, 1>;
  const auto encoder = tiltctl::sim::make_quadrature_encoder<S>(4000, S(-0.1));
  const auto channel = tiltctl::sim::make_noisy_channel(S(0.01), S(0.002), S(0.05), S(0.02));
  const auto sat = tiltctl::sim::make_saturation(V4::Constant(S(-1)), V4::Constant(S(1)));
  const auto rate = tiltctl::sim::make_rate_limit(V4::Constant(S(0.05)));
  const auto quant = tiltctl::sim::make_quantizer(V4::Constant(S(0.001)));
  const auto lag = tiltctl::sim::make_first_order_lag(V4::Constant(S(0.05)), S(0.02));
  const auto chain = tiltctl::sim::make_actuator_chain(
      V4::Constant(S(-1)), V4::Constant(S(1)), V4::Constant(S(0.05)), V4::Constant(S(0.001)));
  REQUIRE(encoder.ok());
  REQUIRE(channel.ok());
  REQUIRE(sat.ok());
  REQUIRE(rate.ok());
  REQUIRE(quant.ok());
  REQUIRE(lag.ok());
  REQUIRE(chain.ok());

  tiltctl::sim::Rng rng = tiltctl::sim::make_rng(1);
  tiltctl::sim::EncoderRateState enc_state;
  tiltctl::sim::NoisyChannelState<S> ch_state;
  tiltctl::sim::RateLimitState<S, 4> rate_state;
  tiltctl::sim::FirstOrderLagState<S, 4> lag_state;
  tiltctl::sim::ActuatorChainState<S, 4> chain_state;
  tiltctl::sim::SaturationReport<S, 4> sat_report;
  tiltctl::sim::ActuatorChainReport<S, 4> chain_report;
  tiltctl::sim::RunningStats<S> stats;
  V4 u = V4::Zero(), out = V4::Zero();
  S sum = S(0);
  int not_ok = 0;

  tiltctl_test::NoAllocationScope guard;
  for (int k = 0; k < 200; ++k) {
    const S t = static_cast<S>(k) * S(0.02);
    sum += tiltctl::sim::uniform<S>(rng) + static_cast<S>(tiltctl::sim::next_u64(rng) >> 63);
    const auto reading =
        tiltctl::sim::read_encoder(encoder.value(), enc_state, std::sin(t), S(0.02));
    const S y = tiltctl::sim::measure(channel.value(), ch_state, rng, reading.angle);
    for (int i = 0; i < 4; ++i)
      u(i) = S(2) * std::sin(t + S(i)) + tiltctl::sim::standard_normal<S>(rng);
    not_ok += tiltctl::sim::saturate(sat.value(), u, out, sat_report) != tiltctl::Status::Ok;
    not_ok +=
        tiltctl::sim::rate_limit_step(rate.value(), rate_state, out, out) != tiltctl::Status::Ok;
    not_ok += tiltctl::sim::quantize(quant.value(), out, out) != tiltctl::Status::Ok;
    not_ok += tiltctl::sim::lag_step(lag.value(), lag_state, out, out) != tiltctl::Status::Ok;
    not_ok += tiltctl::sim::actuator_chain_step(chain.value(), chain_state, u, out, chain_report) !=
              tiltctl::Status::Ok;
    tiltctl::sim::add_sample(stats, y - reading.angle);
  }
  const S rms = tiltctl::sim::rms(stats);
  REQUIRE(guard.release() == 0);
  CHECK(not_ok == 0);
  CHECK(stats.count == 200);
  CHECK(std::isfinite(rms));
  CHECK(out.allFinite());
  CHECK(sum > S(0));
}
