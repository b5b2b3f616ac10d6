// run_closed_loop: zero-order hold of the sampled command against the closed form, stopping on
// request, and the report of a plant that stops being finite.

#include <catch2/catch.hpp>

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
