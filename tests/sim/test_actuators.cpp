// Actuator models against hand-computed values: saturation (and its report), rate limit,
// quantizer, first-order lag against its closed form, the chain's order, parameter checks, and
// the documented answer to non-finite commands (channel held, InvalidArgument).

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <tiltctl/sim/actuators.hpp>

using tiltctl::Status;

namespace {
template <class S>
using Act3 = Eigen::Matrix<S, 3, 1>;
template <class S>
S act_inf() {
  return std::numeric_limits<S>::infinity();
}
template <class S>
S act_nan() {
  return std::numeric_limits<S>::quiet_NaN();
}
}  // namespace

TEMPLATE_TEST_CASE("saturate clamps per channel and reports what it cut", "[sim][actuators]", float,
                   double) {
  using S = TestType;
  const auto sat =
      tiltctl::sim::make_saturation(Act3<S>(S(-1), S(0), -act_inf<S>()), Act3<S>(S(1), S(2), S(5)));
  REQUIRE(sat.ok());
  Act3<S> out = Act3<S>::Zero();
  tiltctl::sim::SaturationReport<S, 3> rep;
  CHECK(tiltctl::sim::saturate(sat.value(), Act3<S>(S(1.5), S(-0.25), S(-100)), out, rep) ==
        Status::Ok);
  CHECK(out == Act3<S>(S(1), S(0), S(-100)));
  CHECK(rep.excess == Act3<S>(S(0.5), S(-0.25), S(0)));
  CHECK(rep.clipped);
  const Act3<S> inside(S(0.3), S(2), S(4.99));
  CHECK(tiltctl::sim::saturate(sat.value(), inside, out, rep) == Status::Ok);
  CHECK(out == inside);  // untouched values pass bit for bit
  CHECK_FALSE(rep.clipped);
  CHECK(rep.excess.isZero());
  // u_out may be u_cmd.
  Act3<S> u(S(7), S(7), S(7));
  tiltctl::sim::saturate(sat.value(), u, u);
  CHECK(u == Act3<S>(S(1), S(2), S(5)));
}

TEMPLATE_TEST_CASE("saturate holds a channel whose command is not finite", "[sim][actuators]",
                   float, double) {
  using S = TestType;
  const auto sat = tiltctl::sim::make_saturation(Act3<S>::Constant(S(-1)), Act3<S>::Constant(S(1)));
  REQUIRE(sat.ok());
  Act3<S> out(S(0.1), S(0.2), S(0.3));  // the values applied last sample
  tiltctl::sim::SaturationReport<S, 3> rep;
  CHECK(tiltctl::sim::saturate(sat.value(), Act3<S>(act_nan<S>(), act_inf<S>(), S(3)), out, rep) ==
        Status::InvalidArgument);
  CHECK(out == Act3<S>(S(0.1), S(0.2), S(1)));
  CHECK(rep.excess == Act3<S>(S(0), S(0), S(2)));
  CHECK(out.allFinite());
}

TEST_CASE("make_saturation says which bound to fix", "[sim][actuators]") {
  const auto bad = tiltctl::sim::make_saturation(Eigen::Vector2d(-1, 0.5), Eigen::Vector2d(1, 0.2));
  CHECK(bad.status() == Status::InvalidArgument);
  CHECK(std::string(bad.message()) == "make_saturation: u_min(1) = 0.5 > u_max(1) = 0.2");
  const double inf = std::numeric_limits<double>::infinity();
  CHECK_THAT(
      tiltctl::sim::make_saturation(Eigen::Vector2d(inf, 0), Eigen::Vector2d(inf, 1)).message(),
      Catch::StartsWith("make_saturation: u_min(0) = inf must be"));
  CHECK_FALSE(
      tiltctl::sim::make_saturation(Eigen::Vector2d(0, std::nan("")), Eigen::Vector2d(1, 1)).ok());
  CHECK(tiltctl::sim::make_saturation(Eigen::Vector2d(-inf, 0), Eigen::Vector2d(inf, 0)).ok());
}

TEMPLATE_TEST_CASE("rate_limit_step moves at most delta_max per sample", "[sim][actuators]", float,
                   double) {
  using S = TestType;
  const auto rl = tiltctl::sim::make_rate_limit(Act3<S>(S(0.25), act_inf<S>(), S(0.5)));
  REQUIRE(rl.ok());
  tiltctl::sim::RateLimitState<S, 3> st;
  st.u_prev = Act3<S>(S(0), S(0), S(1));  // the initial actuator positions
  Act3<S> out;
  CHECK(tiltctl::sim::rate_limit_step(rl.value(), st, Act3<S>(S(1), S(5), S(-1)), out) ==
        Status::Ok);
  CHECK(out == Act3<S>(S(0.25), S(5), S(0.5)));
  CHECK(tiltctl::sim::rate_limit_step(rl.value(), st, Act3<S>(S(1), S(-3), S(-1)), out) ==
        Status::Ok);
  CHECK(out == Act3<S>(S(0.5), S(-3), S(0)));
  // Within the limit the command passes exactly.
  CHECK(tiltctl::sim::rate_limit_step(rl.value(), st, Act3<S>(S(0.6), S(0.1), S(0.3)), out) ==
        Status::Ok);
  CHECK(out == Act3<S>(S(0.6), S(0.1), S(0.3)));
  CHECK(st.u_prev == out);
  // A non-finite command holds its channel.
  CHECK(tiltctl::sim::rate_limit_step(rl.value(), st, Act3<S>(act_nan<S>(), S(1), -act_inf<S>()),
                                      out) == Status::InvalidArgument);
  CHECK(out == Act3<S>(S(0.6), S(1), S(0.3)));
  const auto bad = tiltctl::sim::make_rate_limit(Act3<S>(S(1), S(0), S(1)));
  CHECK_THAT(bad.message(), Catch::StartsWith("make_rate_limit: delta_max(1) = 0 must be > 0"));
  CHECK_FALSE(tiltctl::sim::make_rate_limit(Act3<S>(S(1), act_nan<S>(), S(1))).ok());
}

TEMPLATE_TEST_CASE("quantize rounds to the nearest step, resolution 0 is off", "[sim][actuators]",
                   float, double) {
  using S = TestType;
  const auto q = tiltctl::sim::make_quantizer(Act3<S>(S(0.5), S(0), S(0.1)));
  REQUIRE(q.ok());
  Act3<S> out = Act3<S>::Zero();
  CHECK(tiltctl::sim::quantize(q.value(), Act3<S>(S(0.74), S(0.123), S(-0.26)), out) == Status::Ok);
  CHECK(out(0) == S(0.5));
  CHECK(out(1) == S(0.123));
  CHECK(out(2) == S(0.1) * S(-3));
  // Halves round away from zero.
  CHECK(tiltctl::sim::quantize(q.value(), Act3<S>(S(0.25), S(0), S(0)), out) == Status::Ok);
  CHECK(out(0) == S(0.5));
  CHECK(tiltctl::sim::quantize(q.value(), Act3<S>(S(-0.25), S(0), S(0)), out) == Status::Ok);
  CHECK(out(0) == S(-0.5));
  CHECK(tiltctl::sim::quantize(q.value(), Act3<S>(S(1.26), act_nan<S>(), S(0)), out) ==
        Status::InvalidArgument);
  CHECK(out(0) == S(1.5));
  CHECK(out(1) == S(0));  // held: the value already in u_out
  CHECK_THAT(tiltctl::sim::make_quantizer(Act3<S>(S(0.1), S(-0.1), S(0))).message(),
             Catch::StartsWith("make_quantizer: resolution(1) = -0.1 must be finite and >= 0"));
  CHECK_FALSE(tiltctl::sim::make_quantizer(Act3<S>(act_inf<S>(), S(0), S(0))).ok());
}

TEMPLATE_TEST_CASE("first-order lag matches the continuous step response", "[sim][actuators]",
                   float, double) {
  using S = TestType;
  const double Ts = 0.02;
  const double tau[3] = {0.05, 0.2, 0.0};
  const auto lag =
      tiltctl::sim::make_first_order_lag(Act3<S>(S(tau[0]), S(tau[1]), S(tau[2])), S(Ts));
  REQUIRE(lag.ok());
  CHECK(static_cast<double>(lag.value().a(0)) == Approx(std::exp(-Ts / tau[0])));
  CHECK(lag.value().a(2) == S(0));
  tiltctl::sim::FirstOrderLagState<S, 3> st;
  st.y = Act3<S>(S(0), S(0), S(0));
  const Act3<S> u(S(1), S(-2), S(3));
  const double y0[3] = {0, 0, 0};
  const double tol = std::is_same<S, float>::value ? 2e-6 : 1e-13;
  Act3<S> y;
  for (int k = 1; k <= 100; ++k) {
    REQUIRE(tiltctl::sim::lag_step(lag.value(), st, u, y) == Status::Ok);
    for (int i = 0; i < 2; ++i) {
      // y(t) = u + (y0 − u) e^(−t/τ) at t = k Ts, for u held from t = 0.
      const double ui = static_cast<double>(u(i));
      const double exact = ui + (y0[i] - ui) * std::exp(-k * Ts / tau[i]);
      REQUIRE(std::fabs(static_cast<double>(y(i)) - exact) < tol * std::fabs(ui));
    }
    REQUIRE(y(2) == S(3));  // τ = 0: no lag
  }
  // From a non-zero state, and holding on a non-finite command.
  st.y = Act3<S>(S(2), S(2), S(2));
  REQUIRE(tiltctl::sim::lag_step(lag.value(), st, Act3<S>::Zero(), y) == Status::Ok);
  CHECK(static_cast<double>(y(1)) == Approx(2 * std::exp(-Ts / tau[1])).epsilon(tol));
  const Act3<S> before = st.y;
  CHECK(tiltctl::sim::lag_step(lag.value(), st, Act3<S>(act_nan<S>(), S(0), S(0)), y) ==
        Status::InvalidArgument);
  CHECK(y(0) == before(0));
  CHECK(y(2) == S(0));
}

TEST_CASE("make_first_order_lag refuses bad parameters", "[sim][actuators]") {
  CHECK_THAT(tiltctl::sim::make_first_order_lag(Eigen::Vector2d(0.1, 0.1), 0.0).message(),
             Catch::StartsWith("make_first_order_lag: Ts = 0 s must be finite and > 0"));
  CHECK_THAT(tiltctl::sim::make_first_order_lag(Eigen::Vector2d(0.1, -0.1), 0.02).message(),
             Catch::StartsWith("make_first_order_lag: tau(1) = -0.1 must be"));
}

TEST_CASE("a lag built from first-order servo models steps like the servo model's own step",
          "[sim][actuators]") {
  using tiltctl::ServoModel;
  const double Ts = 0.01;
  const std::array<ServoModel<double>, 2> servos = {ServoModel<double>::first_order(0.08),
                                                    ServoModel<double>{}};  // None: no lag
  const auto lag = tiltctl::sim::make_first_order_lag(servos, Ts);
  REQUIRE(lag.ok());
  CHECK(lag.value().tau(0) == 0.08);
  CHECK(lag.value().tau(1) == 0.0);
  // The servo model's exact ZOH step, without limits, is the same first-order response.
  const auto d = tiltctl::discretize_servo(servos[0], tiltctl::ServoLimits<double>{}, Ts);
  REQUIRE(d.ok());
  tiltctl::TiltServoState<double> s;
  tiltctl::sim::FirstOrderLagState<double, 2> st;
  Eigen::Vector2d y;
  double gap = 0.0;
  for (int k = 0; k < 200; ++k) {
    const double u = k < 100 ? 0.3 : -0.1;
    REQUIRE(tiltctl::sim::lag_step(lag.value(), st, Eigen::Vector2d(u, u), y) == Status::Ok);
    REQUIRE(tiltctl::servo_step(d.value(), s, u));
    gap = std::max(gap, std::fabs(y(0) - s.q));
    REQUIRE(y(1) == u);
  }
  CHECK(gap < 1e-15);
  const double e = std::exp(-100 * Ts / 0.08);  // 1 s of the lag
  CHECK(std::fabs(s.q - (-0.1 + (0.3 * (1 - e) + 0.1) * e)) < 1e-14);
  const std::array<ServoModel<double>, 1> second = {ServoModel<double>::second_order(5.0, 0.7)};
  CHECK_THAT(tiltctl::sim::make_first_order_lag(second, Ts).message(),
             Catch::StartsWith("make_first_order_lag: servos[0] is second order"));
  CHECK_THAT(tiltctl::sim::make_first_order_lag(servos, 0.0).message(),
             Catch::StartsWith("make_first_order_lag: Ts = 0 s"));
}

TEMPLATE_TEST_CASE("actuator chain: clamp, then rate limit, then quantise", "[sim][actuators]",
                   float, double) {
  using S = TestType;
  using V1 = Eigen::Matrix<S, 1, 1>;
  const auto chain =
      tiltctl::sim::make_actuator_chain(V1(S(-1)), V1(S(1)), V1(S(0.3)), V1(S(0.25)));
  REQUIRE(chain.ok());
  tiltctl::sim::ActuatorChainState<S, 1> st;  // starts at 0
  tiltctl::sim::ActuatorChainReport<S, 1> rep;
  V1 out;
  // Command 5: clamped to 1, then 0.3 per sample from 0, each value rounded to 0.25.
  const double expect_state[5] = {0.3, 0.6, 0.9, 1.0, 1.0};
  const double expect_out[5] = {0.25, 0.5, 1.0, 1.0, 1.0};
  for (int k = 0; k < 5; ++k) {
    REQUIRE(tiltctl::sim::actuator_chain_step(chain.value(), st, V1(S(5)), out, rep) == Status::Ok);
    CHECK(static_cast<double>(st.u_prev(0)) == Approx(expect_state[k]).epsilon(1e-6));
    CHECK(out(0) == S(expect_out[k]));
    CHECK(rep.saturation.clipped);
    CHECK(rep.saturation.excess(0) == S(4));
    CHECK(rep.rate_limited == (k < 3));  // 1.0 − 0.9 is within the limit
  }
  // Clamp before the rate limit: the way down starts at once from the bound, not from 5.
  REQUIRE(tiltctl::sim::actuator_chain_step(chain.value(), st, V1(S(-5)), out, rep) == Status::Ok);
  CHECK(static_cast<double>(st.u_prev(0)) == Approx(0.7).epsilon(1e-6));
  CHECK(out(0) == S(0.75));
  // A non-finite command repeats the last output and leaves the state.
  const V1 held_state = st.u_prev;
  CHECK(tiltctl::sim::actuator_chain_step(chain.value(), st, V1(act_nan<S>()), out) ==
        Status::InvalidArgument);
  CHECK(out(0) == S(0.75));
  CHECK(st.u_prev == held_state);
}

TEST_CASE("actuator chain: a rate limit below half a step still moves the output",
          "[sim][actuators]") {
  using V1 = Eigen::Matrix<double, 1, 1>;
  const auto chain = tiltctl::sim::make_actuator_chain(V1(-10.0), V1(10.0), V1(0.1), V1(0.25));
  REQUIRE(chain.ok());
  tiltctl::sim::ActuatorChainState<double, 1> st;
  V1 out;
  const double expect[5] = {0.0, 0.25, 0.25, 0.5, 0.5};  // state 0.1, 0.2, 0.3, 0.4, 0.5
  for (double e : expect) {
    tiltctl::sim::actuator_chain_step(chain.value(), st, V1(1.0), out);
    CHECK(out(0) == e);
  }
  const auto bad = tiltctl::sim::make_actuator_chain(V1(1.0), V1(0.0), V1(0.1), V1(0.0));
  CHECK(std::string(bad.message()) == "make_actuator_chain: u_min(0) = 1 > u_max(0) = 0");
  CHECK_THAT(tiltctl::sim::make_actuator_chain(V1(0.0), V1(1.0), V1(-1.0), V1(0.0)).message(),
             Catch::StartsWith("make_actuator_chain: delta_max(0) = -1"));
}
