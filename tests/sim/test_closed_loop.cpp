// run_closed_loop: zero-order hold of the sampled command against the closed form, stopping on
// request, the report of a plant that stops being finite, and of one that leaves its declared
// envelope (the sample of the exit from the closed form of an unstable plant).

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <tiltctl/sim/closed_loop.hpp>

using V1 = tiltctl::Vector<double, 1>;

TEST_CASE("the sampled loop holds the command over each sample (ZOH)", "[sim]") {
  // ẋ = −a x + u with u(k) = −g x(k) held: x(k+1) = (e^{−a Ts} − g (1 − e^{−a Ts})/a) x(k).
  const double a = 2.0, g = 1.5, Ts = 0.05;
  V1 x = V1::Constant(1.0);
  std::vector<double> seen;
  auto plant = [&](const V1& s, const V1& u, V1& ds) { ds(0) = -a * s(0) + u(0); };
  auto sample = [&](int k, double t, const V1& s, V1& u) {
    CHECK(t == Approx(k * Ts));
    seen.push_back(s(0));
    u(0) = -g * s(0);
    return true;
  };
  const auto run = tiltctl::sim::run_closed_loop<V1>(plant, sample, x, Ts, 20, 40);
  CHECK(run.samples == 40);
  CHECK_FALSE(run.stopped);
  CHECK_FALSE(run.diverged);
  const double e = std::exp(-a * Ts), phi = e - g * (1 - e) / a;
  for (std::size_t k = 0; k < seen.size(); ++k)
    CHECK(seen[k] == Approx(std::pow(phi, static_cast<double>(k))).epsilon(1e-9));
  CHECK(x(0) == Approx(std::pow(phi, 40.0)).epsilon(1e-9));
}

TEST_CASE("the loop stops when the sample callback says so, before applying", "[sim]") {
  V1 x = V1::Constant(1.0);
  auto plant = [](const V1&, const V1& u, V1& ds) { ds = u; };
  auto sample = [](int k, double, const V1&, V1& u) {
    u(0) = 1.0;
    return k < 3;
  };
  const auto run = tiltctl::sim::run_closed_loop<V1>(plant, sample, x, 0.1, 4, 10);
  CHECK(run.stopped);
  CHECK(run.samples == 3);
  CHECK(x(0) == Approx(1.3));
}

TEST_CASE("a non-finite command ends the run as diverged, the last good state kept", "[sim]") {
  V1 x = V1::Constant(2.0);
  auto plant = [](const V1&, const V1& u, V1& ds) { ds = u; };
  auto sample = [](int k, double, const V1&, V1& u) {
    u(0) = k == 2 ? std::numeric_limits<double>::quiet_NaN() : 0.0;
    return true;
  };
  const auto run = tiltctl::sim::run_closed_loop<V1>(plant, sample, x, 0.1, 4, 10);
  CHECK(run.diverged);
  CHECK(run.samples == 2);
  CHECK(x(0) == 2.0);
}

TEST_CASE("first_outside: the first state outside the box; NaN is outside", "[sim]") {
  tiltctl::sim::StateEnvelope<double, 3> e;
  tiltctl::Vector<double, 3> x(1e300, -1e300, 0.0);
  CHECK(tiltctl::sim::first_outside(e, x) == -1);  // unbounded by default
  e.lower << -1, -2, -3;
  e.upper << 1, 2, 3;
  x << 1.0, -2.0, 3.0;  // on the bounds is inside
  CHECK(tiltctl::sim::first_outside(e, x) == -1);
  x(2) = 3.0000001;
  CHECK(tiltctl::sim::first_outside(e, x) == 2);
  x(1) = std::numeric_limits<double>::quiet_NaN();
  CHECK(tiltctl::sim::first_outside(e, x) == 1);
}

TEST_CASE("a state leaving the envelope ends the run as diverged at the sample of the exit",
          "[sim]") {
  // ẋ = a x from 1, u unused: x(t) = e^{a t} passes the bound b at t* = ln(b) / a, so the first
  // sample end k Ts beyond it is k = floor(t* / Ts) + 1, long before x overflows.
  const double a = 3.0, b = 50.0, Ts = 0.02;
  V1 x = V1::Constant(1.0);
  tiltctl::sim::StateEnvelope<double, 1> e;
  e.lower(0) = -b;
  e.upper(0) = b;
  double largest_seen = 0;
  auto plant = [&](const V1& s, const V1&, V1& ds) { ds(0) = a * s(0); };
  auto sample = [&](int, double, const V1& s, V1& u) {
    largest_seen = std::max(largest_seen, s(0));
    u(0) = 0;
    return true;
  };
  const auto run = tiltctl::sim::run_closed_loop<V1>(plant, sample, x, Ts, 20, 1000, e);
  const int k = static_cast<int>(std::floor(std::log(b) / a / Ts)) + 1;
  CHECK(run.diverged);
  CHECK(run.left_envelope);
  CHECK_FALSE(run.stopped);
  CHECK(run.envelope_state == 0);
  CHECK(run.samples == k);
  CHECK(x(0) == Approx(std::exp(a * k * Ts)).epsilon(1e-9));  // the state found outside
  CHECK(x(0) > b);
  CHECK(largest_seen <= b);  // the callback saw only states inside
  CHECK(largest_seen == Approx(std::exp(a * (k - 1) * Ts)).epsilon(1e-9));
}

TEST_CASE("an initial state outside the envelope runs no sample", "[sim]") {
  V1 x = V1::Constant(5.0);
  tiltctl::sim::StateEnvelope<double, 1> e;
  e.upper(0) = 4.0;
  int calls = 0;
  auto plant = [](const V1&, const V1&, V1& ds) { ds.setZero(); };
  auto sample = [&](int, double, const V1&, V1&) { return ++calls > 0; };
  const auto run = tiltctl::sim::run_closed_loop<V1>(plant, sample, x, 0.1, 4, 10, e);
  CHECK(run.diverged);
  CHECK(run.left_envelope);
  CHECK(run.samples == 0);
  CHECK(calls == 0);
  CHECK(x(0) == 5.0);
}

TEST_CASE("inside its envelope the loop runs as without one; non-finite is still diverged",
          "[sim]") {
  const double a = 2.0, g = 1.5, Ts = 0.05;
  auto plant = [&](const V1& s, const V1& u, V1& ds) { ds(0) = -a * s(0) + u(0); };
  auto sample = [&](int, double, const V1& s, V1& u) {
    u(0) = -g * s(0);
    return true;
  };
  tiltctl::sim::StateEnvelope<double, 1> e;
  e.lower(0) = -1.0;
  e.upper(0) = 1.0;
  V1 x1 = V1::Constant(1.0), x2 = V1::Constant(1.0);
  const auto with = tiltctl::sim::run_closed_loop<V1>(plant, sample, x1, Ts, 20, 40, e);
  const auto without = tiltctl::sim::run_closed_loop<V1>(plant, sample, x2, Ts, 20, 40);
  CHECK(with.samples == 40);
  CHECK_FALSE(with.diverged);
  CHECK_FALSE(with.left_envelope);
  CHECK(with.envelope_state == -1);
  CHECK(x1(0) == x2(0));
  CHECK(without.samples == with.samples);

  V1 x = V1::Constant(0.5);
  auto nan_plant = [](const V1&, const V1& u, V1& ds) { ds = u; };
  auto nan_sample = [](int k, double, const V1&, V1& u) {
    u(0) = k == 2 ? std::numeric_limits<double>::quiet_NaN() : 0.0;
    return true;
  };
  const auto run = tiltctl::sim::run_closed_loop<V1>(nan_plant, nan_sample, x, 0.1, 4, 10, e);
  CHECK(run.diverged);
  CHECK_FALSE(run.left_envelope);
  CHECK(run.samples == 2);
  CHECK(x(0) == 0.5);
}
