// Trace metrics against hand-computed and closed-form values (RMS of a sine, second-order
// overshoot, first-order settling time), their NaN conventions, and RunningStats against the
// batch metrics.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <tiltctl/sim/metrics.hpp>
#include <tiltctl/sim/random.hpp>

namespace {
constexpr double kMetricsPi = 3.141592653589793;

template <class S>
std::vector<S> metrics_times(int n, double Ts) {
  std::vector<S> t;
  for (int k = 0; k < n; ++k) t.push_back(static_cast<S>(k * Ts));
  return t;
}
/// Unit step response of τ ẏ + y = u from rest, sampled at t.
template <class S>
std::vector<S> metrics_first_order(const std::vector<S>& t, double tau) {
  std::vector<S> y;
  for (const S tk : t) y.push_back(static_cast<S>(1.0 - std::exp(-static_cast<double>(tk) / tau)));
  return y;
}
template <class S>
bool metrics_isnan(S v) {
  return std::isnan(v);
}
}  // namespace

TEMPLATE_TEST_CASE("rms of a sine over whole periods is A/sqrt(2)", "[sim][metrics]", float,
                   double) {
  using S = TestType;
  const double A = 2.0, f = 1.25, Ts = 0.02;  // 40 samples per period
  std::vector<S> e;
  for (int k = 0; k < 400; ++k)
    e.push_back(static_cast<S>(A * std::sin(2 * kMetricsPi * f * k * Ts + 0.3)));
  const double tol = std::is_same<S, float>::value ? 1e-6 : 1e-13;
  CHECK(static_cast<double>(tiltctl::sim::rms(e)) == Approx(A / std::sqrt(2.0)).epsilon(tol));
  // ∫u² dt over whole periods = A² T / 2, exact for the held samples too.
  CHECK(static_cast<double>(tiltctl::sim::control_effort(e, S(Ts))) ==
        Approx(A * A * 400 * Ts / 2).epsilon(tol));
  CHECK(static_cast<double>(tiltctl::sim::max_abs(e)) == Approx(A).epsilon(1e-3));
}

TEST_CASE("rms_error, max_abs, constraint_violation, control_effort by hand", "[sim][metrics]") {
  const std::vector<double> y{1, 2, 3, 4}, r{1, 1, 1, 1};
  CHECK(tiltctl::sim::rms_error(y, r) == Approx(std::sqrt((0 + 1 + 4 + 9) / 4.0)));
  CHECK(tiltctl::sim::rms(std::vector<double>{3, -4}) == Approx(std::sqrt(12.5)));
  CHECK(tiltctl::sim::max_abs(std::vector<double>{0.5, -2.5, 2}) == 2.5);
  const std::vector<double> u{-0.2, 0.5, 1.3, 0.9};
  CHECK(tiltctl::sim::constraint_violation(u, 0.0, 1.0) == Approx(0.3));
  CHECK(tiltctl::sim::constraint_violation(u, -1.0, 2.0) == 0.0);
  CHECK(tiltctl::sim::constraint_violation(u, 0.0, 2.0) == Approx(0.2));
  CHECK(tiltctl::sim::control_effort(std::vector<double>{1, 2, 3}, 0.5) == Approx(7.0));
  // Invalid input and NaN samples.
  CHECK(metrics_isnan(tiltctl::sim::rms(std::vector<double>{})));
  CHECK(metrics_isnan(tiltctl::sim::rms_error(y, std::vector<double>{1, 2})));
  CHECK(metrics_isnan(tiltctl::sim::max_abs(std::vector<double>{1, std::nan(""), 2})));
  CHECK(metrics_isnan(tiltctl::sim::rms(std::vector<double>{1, std::nan("")})));
  CHECK(metrics_isnan(tiltctl::sim::constraint_violation(u, 1.0, 0.0)));
  CHECK(metrics_isnan(
      tiltctl::sim::constraint_violation(std::vector<double>{0, std::nan("")}, 0.0, 1.0)));
  CHECK(metrics_isnan(tiltctl::sim::control_effort(u, 0.0)));
}

TEMPLATE_TEST_CASE("overshoot of a second-order step response matches exp(-zeta pi/sqrt(1-zeta^2))",
                   "[sim][metrics]", float, double) {
  using S = TestType;
  const double zeta = 0.3, wn = 10.0, wd = wn * std::sqrt(1 - zeta * zeta), dt = 1e-4;
  std::vector<S> up, down;
  for (int k = 0; k <= 20000; ++k) {
    const double t = k * dt;
    const double y =
        1 - std::exp(-zeta * wn * t) *
                (std::cos(wd * t) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * t));
    up.push_back(static_cast<S>(y));
    down.push_back(static_cast<S>(1 - y));  // a step from 1 down to 0
  }
  const double Mp = std::exp(-zeta * kMetricsPi / std::sqrt(1 - zeta * zeta));
  const double tol = std::is_same<S, float>::value ? 1e-6 : 1e-7;
  CHECK(static_cast<double>(tiltctl::sim::overshoot(up, S(1), S(0))) == Approx(Mp).margin(tol));
  CHECK(static_cast<double>(tiltctl::sim::overshoot(down, S(0), S(1))) == Approx(Mp).margin(tol));
  // Scaled step: overshoot is in the units of y.
  std::vector<S> big;
  for (const S v : up) big.push_back(S(2) + S(3) * v);
  CHECK(static_cast<double>(tiltctl::sim::overshoot(big, S(5), S(2))) ==
        Approx(3 * Mp).margin(10 * tol));
}

TEST_CASE("overshoot by hand and its conventions", "[sim][metrics]") {
  CHECK(tiltctl::sim::overshoot(std::vector<double>{0, 0.8, 1.2, 1.0}, 1.0, 0.0) == Approx(0.2));
  CHECK(tiltctl::sim::overshoot(std::vector<double>{1, 0.3, -0.1, 0.0}, 0.0, 1.0) == Approx(0.1));
  CHECK(tiltctl::sim::overshoot(std::vector<double>{0, 0.5, 0.9, 0.99}, 1.0, 0.0) == 0.0);
  // Undershoot on the wrong side is not overshoot.
  CHECK(tiltctl::sim::overshoot(std::vector<double>{0, -0.3, 0.5, 1.0}, 1.0, 0.0) == 0.0);
  CHECK(metrics_isnan(tiltctl::sim::overshoot(std::vector<double>{0, 1}, 1.0, 1.0)));
  CHECK(metrics_isnan(tiltctl::sim::overshoot(std::vector<double>{0, std::nan("")}, 1.0, 0.0)));
}

TEMPLATE_TEST_CASE("settling time of a first-order step is tau ln(1/band) within a sample",
                   "[sim][metrics]", float, double) {
  using S = TestType;
  const double tau = 0.1, Ts = 0.02, band = 0.02;
  const std::vector<S> t = metrics_times<S>(201, Ts);
  const std::vector<S> y = metrics_first_order(t, tau);
  const double T = tau * std::log(1 / band);  // 0.3912 s
  const double ts = static_cast<double>(tiltctl::sim::settling_time(t, y, S(1), S(band)));
  CHECK(ts >= T);
  CHECK(ts < T + Ts);
  CHECK(ts == Approx(0.4).epsilon(1e-6));
  const std::vector<S> r(y.size(), S(1));
  CHECK(tiltctl::sim::settling_time(t, y, r, S(band)) == static_cast<S>(ts));
  // Inside throughout: t_0. Outside at the end: NaN. Bad input: NaN.
  CHECK(tiltctl::sim::settling_time(t, y, S(0.5), S(1)) == S(0));
  std::vector<S> late = y;
  late.back() = S(0.5);
  CHECK(metrics_isnan(tiltctl::sim::settling_time(t, late, S(1), S(band))));
  late.back() = std::numeric_limits<S>::quiet_NaN();
  CHECK(metrics_isnan(tiltctl::sim::settling_time(t, late, S(1), S(band))));
  CHECK(metrics_isnan(tiltctl::sim::settling_time(t, std::vector<S>(3, S(1)), S(1), S(band))));
  CHECK(metrics_isnan(tiltctl::sim::settling_time(t, y, S(1), S(-1))));
  // A disturbance that leaves the band later moves the settling time after it.
  std::vector<S> bump = y;
  bump[150] = S(1.1);
  CHECK(tiltctl::sim::settling_time(t, bump, S(1), S(band)) == t[151]);
}

TEMPLATE_TEST_CASE("settled_over_last checks the last window only", "[sim][metrics]", float,
                   double) {
  using S = TestType;
  const std::vector<S> t = metrics_times<S>(201, 0.02);  // 0 .. 4 s
  const std::vector<S> y = metrics_first_order(t, 0.1);
  CHECK(tiltctl::sim::settled_over_last(t, y, S(1), S(0.02), S(3.0)));
  CHECK_FALSE(tiltctl::sim::settled_over_last(t, y, S(1), S(0.02), S(3.8)));  // from t = 0.2 s
  CHECK_FALSE(tiltctl::sim::settled_over_last(t, y, S(1), S(0.02), S(5.0)));  // trace too short
  CHECK_FALSE(tiltctl::sim::settled_over_last(t, y, S(1), S(0.02), S(-1)));
  const std::vector<S> r(y.size(), S(1));
  CHECK(tiltctl::sim::settled_over_last(t, y, r, S(0.02), S(3.0)));
  std::vector<S> bad = y;
  bad[190] = std::numeric_limits<S>::quiet_NaN();
  CHECK_FALSE(tiltctl::sim::settled_over_last(t, bad, S(1), S(0.02), S(1.0)));
  CHECK(tiltctl::sim::settled_over_last(t, bad, S(1), S(0.02), S(0.1)));  // after the NaN
}

TEMPLATE_TEST_CASE("percentile interpolates linearly between ranks", "[sim][metrics]", float,
                   double) {
  using S = TestType;
  const std::vector<S> v{S(4), S(1), S(3), S(2)};  // unsorted on purpose
  CHECK(tiltctl::sim::percentile(v, S(50)) == S(2.5));
  CHECK(tiltctl::sim::percentile(v, S(0)) == S(1));
  CHECK(tiltctl::sim::percentile(v, S(100)) == S(4));
  CHECK(tiltctl::sim::percentile(v, S(25)) == S(1.75));  // rank 0.75
  CHECK(tiltctl::sim::percentile(std::vector<S>{S(7)}, S(99)) == S(7));
  std::vector<S> hundred;
  for (int k = 100; k >= 1; --k) hundred.push_back(S(k));
  CHECK(static_cast<double>(tiltctl::sim::percentile(hundred, S(99))) == Approx(99.01));
  CHECK(tiltctl::sim::percentile(hundred, S(50)) == S(50.5));
  CHECK(metrics_isnan(tiltctl::sim::percentile(v, S(101))));
  CHECK(metrics_isnan(tiltctl::sim::percentile(v, std::numeric_limits<S>::quiet_NaN())));
  CHECK(metrics_isnan(tiltctl::sim::percentile(std::vector<S>{}, S(50))));
  const auto s = tiltctl::sim::summarize_latency(hundred);
  CHECK(s.median == S(50.5));
  CHECK(static_cast<double>(s.p99) == Approx(99.01));
  CHECK(s.max == S(100));
  const auto empty = tiltctl::sim::summarize_latency(std::vector<S>{});
  CHECK(metrics_isnan(empty.median));
  CHECK(metrics_isnan(empty.max));
}

TEMPLATE_TEST_CASE("RunningStats agrees with the batch metrics", "[sim][metrics]", float, double) {
  using S = TestType;
  tiltctl::sim::RunningStats<S> st;
  CHECK(st.count == 0);
  CHECK(metrics_isnan(st.mean));
  CHECK(metrics_isnan(tiltctl::sim::rms(st)));
  tiltctl::sim::Rng rng = tiltctl::sim::make_rng(31);
  std::vector<S> x;
  double sum = 0.0;
  for (int k = 0; k < 100000; ++k) {
    const S v = tiltctl::sim::normal(rng, S(0.5), S(2));
    x.push_back(v);
    sum += static_cast<double>(v);
    tiltctl::sim::add_sample(st, v);
  }
  const double tol = std::is_same<S, float>::value ? 1e-4 : 1e-12;
  CHECK(st.count == 100000);
  CHECK(static_cast<double>(st.mean) == Approx(sum / 100000).epsilon(tol));
  CHECK(static_cast<double>(tiltctl::sim::rms(st)) ==
        Approx(static_cast<double>(tiltctl::sim::rms(x))).epsilon(tol));
  CHECK(st.min == *std::min_element(x.begin(), x.end()));
  CHECK(st.max == *std::max_element(x.begin(), x.end()));
  // Constant samples are exact; a NaN sample is not hidden.
  tiltctl::sim::RunningStats<S> c;
  for (int k = 0; k < 1000; ++k) tiltctl::sim::add_sample(c, S(0.1));
  CHECK(c.mean == S(0.1));
  CHECK(c.min == S(0.1));
  tiltctl::sim::add_sample(c, std::numeric_limits<S>::quiet_NaN());
  tiltctl::sim::add_sample(c, S(5));
  CHECK(c.count == 1002);
  CHECK(metrics_isnan(c.mean));
  CHECK(metrics_isnan(c.min));
  CHECK(metrics_isnan(c.max));
  CHECK(metrics_isnan(tiltctl::sim::rms(c)));
}
