// The prioritised allocator's allocate() (and the QP's refactor() in it) allocates nothing,
// for 4, 6 and 8 rotors, in float and double.

#include <catch2/catch.hpp>

#include <tiltctl/allocation.hpp>
#include <tiltctl/dynamics.hpp>

#include "tiltctl_test/no_allocation.hpp"

namespace {

template <class S, int Nr>
void no_allocation_case(const tiltctl::Vehicle<S, Nr>& v) {
  tiltctl::PriorityAllocatorSettings<S> set;
  set.sample_time = S(0.01);
  auto al = tiltctl::make_priority_allocator(v, set);
  REQUIRE(al.ok());
  auto ws = tiltctl::make_priority_workspace(al.value());
  REQUIRE(ws.ok());
  tiltctl::PriorityAllocation<S, Nr> out;
  tiltctl::Vector<S, Nr> f = S(0.5) * al.value().f_max;
  tiltctl::Matrix<S, Nr, 2> q = tiltctl::Matrix<S, Nr, 2>::Zero();
  tiltctl::Vector<S, 6> w;
  w << S(0.3), S(-0.2), S(0.1), S(1), S(-1), S(0.9) * al.value().wrench_scale(5);
  int calls = 0;
  {
    tiltctl_test::NoAllocationScope guard;
    for (int n = 0; n < 5; ++n) {
      tiltctl::allocate(al.value(), ws.value(), w, f, q, out);
      f = out.f;
      q = out.q;
      ++calls;
    }
  }
  CHECK(calls == 5);
  CHECK(out.f.allFinite());
}

}  // namespace

TEMPLATE_TEST_CASE("priority allocate does not allocate", "[runtime][allocation]", float, double) {
  using S = TestType;
  no_allocation_case(tiltctl::make_ryll_quad<S>().value());
  no_allocation_case(tiltctl::make_fast_hex<S>().value());
  tiltctl::ExampleVehicleParams<S> p;
  const S pi = S(3.14159265358979323846);
  std::array<tiltctl::RotorSpec<S>, 8> rotors{};
  for (std::size_t i = 0; i < 8; ++i) {
    rotors[i] = tiltctl::rotor_from_arm(S(i) * pi / S(4), S(0.3), S(0), i % 2 == 0 ? 1 : -1,
                                        p.coefficients).value();
    tiltctl::add_tilt_joint(rotors[i], tiltctl::TiltJoint<S>::about(
                                           tiltctl::Vector<S, 3>::UnitX(), S(-0.5), S(0.5)));
  }
  const auto octo = tiltctl::make_vehicle(S(2), tiltctl::Matrix<S, 3, 3>(
                                              tiltctl::Vector<S, 3>(S(0.05), S(0.05), S(0.09)).asDiagonal()),
                                          rotors);
  REQUIRE(octo.ok());
  no_allocation_case(octo.value());
}
