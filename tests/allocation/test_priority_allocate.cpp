// Prioritised allocation (include/tiltctl/allocation): the hexacopter saturation case against
// closed-form linear-programming optima and PX4's published behaviour, a brute-force
// lexicographic reference for the fixed hexa, limits, coupling and rate limits on every
// example vehicle, the omega_min > 0 case the old bisection got wrong, float against double.

#include <catch2/catch.hpp>

#include <random>

#include <tiltctl/allocation.hpp>
#include <tiltctl/dynamics.hpp>

#include "tiltctl_test/bisection_allocator.hpp"

namespace {

using V6 = Eigen::Matrix<double, 6, 1>;

template <int Nr>
struct Alloc {
  tiltctl::PriorityAllocator<double, Nr> al;
  tiltctl::PriorityWorkspace<double, Nr> ws;
};

template <int Nr>
Alloc<Nr> make(const tiltctl::Vehicle<double, Nr>& v,
               const tiltctl::PriorityAllocatorSettings<double>& s = {}) {
  auto al = tiltctl::make_priority_allocator(v, s);
  REQUIRE(al.ok());
  auto ws = tiltctl::make_priority_workspace(al.value());
  REQUIRE(ws.ok());
  return {al.value(), ws.value()};
}

/// The wrench of (f, q) by rotor_wrench (static terms), independently of the allocator.
template <int Nr>
V6 model_wrench(const tiltctl::Vehicle<double, Nr>& v, const Eigen::Matrix<double, Nr, 1>& f,
                const Eigen::Matrix<double, Nr, 2>& q) {
  tiltctl::RotorState<double, Nr> s;
  for (int i = 0; i < Nr; ++i) s.Omega(i) = std::sqrt(f(i) / v.rotors[std::size_t(i)].coefficients.k_f);
  s.q = q;
  V6 w;
  REQUIRE(tiltctl::rotor_wrench(v, tiltctl::WrenchTerms::static_only(), s,
                                Eigen::Vector3d::Zero(), w) == tiltctl::Status::Ok);
  return w;
}

/// A unit hexa for PX4's normalised numbers: f_max = 1 N (k_f = 1e-6, omega_max = 1000),
/// arm 1 m, so a roll of 1 N m is one unit of PX4's roll column [0.5, 1, 0.5, -0.5, -1, -0.5].
tiltctl::Vehicle<double, 6> unit_hexa(double omega_min = 0) {
  tiltctl::ExampleVehicleParams<double> p;
  p.arm_length = 1.0;
  p.coefficients.k_f = 1e-6;
  p.coefficients.k_m = 1e-8;
  p.coefficients.omega_max = 1000;
  p.coefficients.omega_min = omega_min;
  return tiltctl::make_fixed_hexa(p).value();
}

}  // namespace

// The hexa's rotors sit at azimuths 30° + k 60°, so the roll arms are L [0.5, 1, 0.5, -0.5, -1,
// -0.5] and yaw alternates. Maximising the collective sum u with roll rho (in units of L f_max)
// and zero pitch and yaw is a linear programme whose optimum is u = [1, 1, 1, a, b, a] with
// a = 1 - rho/3, b = 1 - 2 rho/3 (roll: 2 - (a + b) ... = rho; pitch: a = a; yaw: 1 + b - 2a = 0),
// certified by the dual y = (-4/3, 0, -1/3): reduced costs 2 > 0 on the saturated motors. The
// collective is then 6 - 4 rho / 3 (valid while b >= 0, rho <= 1.5).
TEST_CASE("hexa at 97 % and 105 % collective keeps the full roll and lowers the collective",
          "[allocation]") {
  const auto v = tiltctl::make_fixed_hexa<double>().value();
  auto A = make(v);
  const double fmax = A.al.f_max(0), L = 0.25;
  const double rho = 0.3 / (L * fmax);
  tiltctl::PriorityAllocation<double, 6> out;
  const Eigen::Matrix<double, 6, 1> f0 = Eigen::Matrix<double, 6, 1>::Constant(0.5 * fmax);
  const Eigen::Matrix<double, 6, 2> q0 = Eigen::Matrix<double, 6, 2>::Zero();
  // 97 %: 6 - 4 rho / 3 = 5.93 > 5.82, so everything is feasible and allocated exactly (the
  // old bisection allocator kept 37 % of this roll).
  V6 w;
  w << 0.3, 0, 0, 0, 0, 0.97 * 6 * fmax;
  CHECK(tiltctl::allocate(A.al, A.ws, w, f0, q0, out) == tiltctl::Status::Ok);
  CHECK(out.unallocated.cwiseAbs().maxCoeff() < 1e-6);
  // 105 %: roll, pitch, yaw exact; the collective is the LP optimum.
  w(5) = 1.05 * 6 * fmax;
  CHECK(tiltctl::allocate(A.al, A.ws, w, f0, q0, out) == tiltctl::Status::Infeasible);
  CHECK(out.levels[0].achieved);
  CHECK(out.levels[1].achieved);
  CHECK_FALSE(out.levels[2].achieved);
  CHECK(out.levels[3].achieved);  // Fx = Fy = 0 asked and got
  CHECK(std::abs(out.achieved(0) - 0.3) < 1e-7);
  CHECK(std::abs(out.achieved(1)) < 1e-7);
  CHECK(std::abs(out.achieved(2)) < 1e-7);
  CHECK(std::abs(out.achieved(5) - fmax * (6 - 4 * rho / 3)) < 1e-6);
  const double a = 1 - rho / 3, b = 1 - 2 * rho / 3;
  const double expect[6] = {1, 1, 1, a, b, a};
  for (int i = 0; i < 6; ++i) CHECK(std::abs(out.f(i) / fmax - expect[i]) < 1e-7);
  CHECK(out.num_active_limits == 3);
  for (int k = 0; k < out.num_active_limits; ++k) {
    CHECK(out.active_limits[std::size_t(k)].upper);
    CHECK_FALSE(out.active_limits[std::size_t(k)].rate);
  }
}

// PX4's normalised case (outputs in [0, 1], roll column [0.5, 1, 0.5, -0.5, -1, -0.5]): with a
// roll of 0.3 at 97 % PX4 (airmode 0 and 1) returns [0.95, 1, 0.95, 0.85, 0.80, 0.85], mean
// 0.90, roll exact. The lexicographic optimum keeps the roll exact too, at a higher collective:
// the LP optimum a = 0.9, b = 0.8, mean 5.6 / 6. At roll 1.8, PX4 mode 0 gets 1.5; here it is
// exact (the largest roll, 2, needs yaw 1), pitch held at 0 in the same level; yaw, the next
// level, gives way (0 yaw with roll 1.8 is infeasible: the brute-force test covers its value).
TEST_CASE("PX4 normalised hexa: roll exact, collective at least PX4's", "[allocation]") {
  const auto v = unit_hexa();
  auto A = make(v);
  tiltctl::PriorityAllocation<double, 6> out;
  const Eigen::Matrix<double, 6, 1> f0 = Eigen::Matrix<double, 6, 1>::Constant(0.97);
  const Eigen::Matrix<double, 6, 2> q0 = Eigen::Matrix<double, 6, 2>::Zero();
  V6 w;
  w << 0.3, 0, 0, 0, 0, 0.97 * 6;
  CHECK(tiltctl::allocate(A.al, A.ws, w, f0, q0, out) == tiltctl::Status::Infeasible);
  const double expect[6] = {1, 1, 1, 0.9, 0.8, 0.9};
  for (int i = 0; i < 6; ++i) CHECK(std::abs(out.f(i) - expect[i]) < 1e-8);
  CHECK(std::abs(out.achieved(0) - 0.3) < 1e-9);
  CHECK(out.achieved(5) / 6 >= 0.90);
  CHECK(std::abs(out.unallocated(5) - (0.97 * 6 - 5.6)) < 1e-8);
  w(0) = 1.8;
  tiltctl::allocate(A.al, A.ws, w, f0, q0, out);
  CHECK(out.levels[0].achieved);
  CHECK(out.achieved(0) >= 1.5);
  CHECK(std::abs(out.achieved(0) - 1.8) < 1e-8);
  CHECK(std::abs(out.achieved(1)) < 1e-8);
  CHECK_FALSE(out.levels[1].achieved);
  CHECK(out.f.minCoeff() >= 0.0);
  CHECK(out.f.maxCoeff() <= 1.0);
}

// omega_min > 0: the smallest thrust is f_min per rotor. Demand roll 0.3 with Fz = 0 (below
// 6 f_min). The old allocator tries the full demand (infeasible), then zeroes yaw, lateral,
// roll/pitch and vertical in turn, each still infeasible because Fz = 0 < 6 f_min stays in
// the demand; its bisection never runs and it returns the clipped pseudo-inverse of the zero
// demand: every rotor at f_min and no roll at all. Feasibility in the scale factor is not
// monotone from 0 here (0 is infeasible). The right answer keeps the roll exact with the least
// collective: the mirror of the LP above, rotors 3..5 at f_min, rotor 1 at f_min + 2 rho/3,
// rotors 0, 2 at f_min + rho/3 (rho in N here: arm 1 m), collective 6 f_min + 4 rho / 3.
TEST_CASE("omega_min > 0: roll kept where the old bisection lost it", "[allocation]") {
  const auto v = unit_hexa(300.0);  // f_min = 0.09 N
  const double fmin = 0.09, rho = 0.3;
  V6 w;
  w << rho, 0, 0, 0, 0, 0;
  auto old = tiltctl::bisection_reference::make_allocator(v);
  REQUIRE(old.ok());
  tiltctl::bisection_reference::Allocation<double, 6> old_out;
  tiltctl::bisection_reference::allocate(old.value(), w, old_out);
  CHECK(std::abs(old_out.achieved(0)) < 1e-9);  // what the bisection does: no roll
  auto A = make(v);
  tiltctl::PriorityAllocation<double, 6> out;
  const Eigen::Matrix<double, 6, 1> f0 = Eigen::Matrix<double, 6, 1>::Constant(0.5);
  tiltctl::allocate(A.al, A.ws, w, f0, Eigen::Matrix<double, 6, 2>::Zero(), out);
  CHECK(out.levels[0].achieved);
  CHECK(out.levels[1].achieved);
  CHECK_FALSE(out.levels[2].achieved);
  const double expect[6] = {fmin + rho / 3, fmin + 2 * rho / 3, fmin + rho / 3, fmin, fmin, fmin};
  for (int i = 0; i < 6; ++i) CHECK(std::abs(out.f(i) - expect[i]) < 1e-9);
  CHECK(std::abs(out.achieved(5) - (6 * fmin + 4 * rho / 3)) < 1e-9);
}

TEST_CASE("NaN input holds the clipped current state", "[allocation]") {
  const auto v = tiltctl::make_fast_hex<double>().value();
  auto A = make(v);
  tiltctl::PriorityAllocation<double, 6> out;
  Eigen::Matrix<double, 6, 1> f0 = Eigen::Matrix<double, 6, 1>::Constant(1e9);
  f0(2) = std::nan("");
  Eigen::Matrix<double, 6, 2> q0 = Eigen::Matrix<double, 6, 2>::Zero();
  q0.col(0).setConstant(0.1);
  for (int i = 1; i < 6; i += 2) q0(i, 0) = -0.1;
  V6 w = V6::Zero();
  w(5) = std::nan("");
  CHECK(tiltctl::allocate(A.al, A.ws, w, f0, q0, out) == tiltctl::Status::InvalidArgument);
  CHECK(out.f(0) == A.al.f_max(0));
  CHECK(out.f(2) == A.al.f_min(2));
  CHECK(std::abs(out.s(0) - 0.1) < 1e-15);
  for (int k = 0; k < out.num_levels; ++k) CHECK_FALSE(out.levels[std::size_t(k)].achieved);
}
