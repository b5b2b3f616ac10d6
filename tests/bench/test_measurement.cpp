// What a bench controller reads and reports: unknown servo states are NaN (only a simulation
// knows them), and a report starts Ok with no fallback.

#include <catch2/catch.hpp>

#include <cmath>

#include <tiltctl/bench/measurement.hpp>

namespace tb = tiltctl::bench;

TEST_CASE("a measurement's servo states are unknown until a simulation fills them", "[bench]") {
  const tb::BenchMeasurement<double> m;
  CHECK(m.y.isZero());
  for (int i = 0; i < 4; ++i) CHECK(std::isnan(m.tilt_state(i)));
  const tb::BenchMeasurement<float> mf;
  CHECK(std::isnan(mf.tilt_state(0)));
}

TEST_CASE("a control report starts Ok, without fallback or QP work", "[bench]") {
  const tb::ControlReport<double> r;
  CHECK(r.status == tiltctl::Status::Ok);
  CHECK_FALSE(r.fallback);
  CHECK(r.qp_iterations == 0);
  CHECK(r.u.isZero());
  const tb::BenchReference<double> ref;
  CHECK(ref.theta1 == 0.0);
  CHECK(ref.theta2 == 0.0);
}
