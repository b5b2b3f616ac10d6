// make_priority_allocator (include/tiltctl/allocation/priority_allocator.hpp): what it refuses,
// with what to fix, and the design product it derives (limits, scales, level map, rate steps)
// against closed forms of the example vehicles.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>

#include <tiltctl/allocation.hpp>
#include <tiltctl/dynamics.hpp>

namespace {

std::string allocator_error(const tiltctl::PriorityAllocatorSettings<double>& s) {
  const auto r = tiltctl::make_priority_allocator(tiltctl::make_fixed_hexa().value(), s);
  REQUIRE_FALSE(r.ok());
  CHECK(r.status() == tiltctl::Status::InvalidArgument);
  return r.message();
}

bool has(const std::string& text, const char* part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("make_priority_allocator refuses bad settings, saying what to fix",
          "[allocation][priority_allocator]") {
  tiltctl::PriorityAllocatorSettings<double> s;
  s.num_levels = 0;
  CHECK(has(allocator_error(s), "make_priority_allocator: "));

  s = {};
  s.levels[1].weights[2] = -1.0;
  CHECK(has(allocator_error(s), "level 2: weight of axis 2 is -1; weights must be finite and >= 0"));

  s = {};
  s.levels[1].weights[0] = 1.0;  // Mx in roll_pitch and in yaw
  CHECK(has(allocator_error(s), "wrench axis 0 is in levels 1 and 2"));

  s = {};
  s.levels[2].weights = {};
  CHECK(has(allocator_error(s), "level 3 has no axis with a weight > 0"));

  s = {};
  s.sample_time = -0.01;
  CHECK(has(allocator_error(s), "sample_time = -0.01 s; give >= 0"));

  s = {};
  s.trust_region = std::numeric_limits<double>::quiet_NaN();
  CHECK(has(allocator_error(s), "trust_region"));

  s = {};
  s.proximal_weight = 1.0;
  CHECK(has(allocator_error(s), "proximal_weight in (0, 1)"));
}

TEST_CASE("make_priority_allocator: limits, scales and the level of each axis",
          "[allocation][priority_allocator]") {
  // Fixed hexa: six rotors, k_f 1e-5, omega in [0, 1500] rad/s, arms 0.25 m, kappa 0.016 m.
  const auto v = tiltctl::make_fixed_hexa().value();
  const auto al = tiltctl::make_priority_allocator(v).value();
  for (int i = 0; i < 6; ++i) {
    CHECK(al.f_min(i) == 0.0);
    CHECK(al.f_max(i) == Approx(22.5).epsilon(1e-15));
  }
  CHECK(al.wrench_scale(3) == Approx(6 * 22.5).epsilon(1e-15));
  CHECK(al.wrench_scale(5) == Approx(6 * 22.5).epsilon(1e-15));
  CHECK(al.wrench_scale(0) == Approx(6 * 22.5 * 0.25).epsilon(1e-12));
  CHECK(al.map.num_actuators == 0);
  // The default order: roll/pitch, yaw, Fz, then Fx and Fy.
  const std::array<int, 6> expected{{0, 0, 1, 3, 3, 2}};
  CHECK(al.level_of_axis == expected);
}

TEST_CASE("make_priority_allocator: per-sample tilt steps from the joints' rate limits",
          "[allocation][priority_allocator]") {
  // FAST-Hex: one actuator drives six joints with gains +-1; with qdot_max 2 rad/s and Ts 0.01 s
  // the actuator moves at most 0.02 per sample. Without a sample time: no rate limit.
  tiltctl::ExampleVehicleParams<double> p;
  p.tilt_rate_limit = 2.0;
  const auto v = tiltctl::make_fast_hex(p).value();
  tiltctl::PriorityAllocatorSettings<double> s;
  s.sample_time = 0.01;
  const auto al = tiltctl::make_priority_allocator(v, s).value();
  REQUIRE(al.map.num_actuators == 1);
  CHECK(al.s_rate(0) == Approx(0.02).epsilon(1e-15));
  CHECK(al.s_unit(0) == Approx(2 * p.tilt_limit).epsilon(1e-15));
  const auto free = tiltctl::make_priority_allocator(v).value();
  CHECK(std::isinf(free.s_rate(0)));
}
