// Virtual-force allocation: docs/model.md §4 T7.

#include <catch2/catch.hpp>

#include <random>

#include <tiltctl/dynamics.hpp>

namespace {

/// A wrench in the range of the vehicle: the static wrench of random thrusts and tilts.
template <int Nr>
Eigen::Matrix<double, 6, 1> alloc_test_reachable(const tiltctl::Vehicle<double, Nr>& v,
                                                 std::mt19937& gen) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix<double, Nr, 2> q = Eigen::Matrix<double, Nr, 2>::Zero();
  Eigen::Matrix<double, Nr, 1> f;
  for (int i = 0; i < Nr; ++i) {
    f(i) = 3.0 + u(gen);
    for (int j = 0; j < v.rotors[static_cast<std::size_t>(i)].num_joints; ++j) q(i, j) = 0.2 * u(gen);
  }
  Eigen::Matrix<double, 6, Nr> B;
  tiltctl::effectiveness(v, q, B);
  return B * f;
}

template <int Nr>
double alloc_test_roundtrip(const tiltctl::Vehicle<double, Nr>& v, std::mt19937& gen) {
  const auto al = tiltctl::make_allocator(v);
  REQUIRE(al.ok());
  // B B+ w = w on the range of the virtual effectiveness.
  const Eigen::Matrix<double, 6, 1> w = alloc_test_reachable(v, gen);
  const auto& A = al.value().A_v;
  double err = (A * (al.value().A_v_pinv * w) - w).cwiseAbs().maxCoeff();
  tiltctl::Allocation<double, Nr> out;
  const auto st = tiltctl::allocate(al.value(), w, out);
  CHECK(st == tiltctl::Status::Ok);
  // The recovered thrusts and angles, through the nonlinear model, reproduce w.
  tiltctl::RotorState<double, Nr> s;
  s.Omega = out.Omega;
  s.q = out.q;
  Eigen::Matrix<double, 6, 1> w_nl;
  tiltctl::rotor_wrench(v, tiltctl::WrenchTerms::static_only(), s, Eigen::Vector3d::Zero().eval(), w_nl);
  err = std::max(err, (w_nl - w).cwiseAbs().maxCoeff());
  err = std::max(err, out.unallocated.cwiseAbs().maxCoeff());
  return err;
}

}  // namespace

TEST_CASE("T7: virtual-force allocation reproduces reachable wrenches", "[dynamics][T7]") {
  std::mt19937 gen(77);
  double worst = 0.0;
  for (int k = 0; k < 10; ++k) {
    worst = std::max(worst, alloc_test_roundtrip(tiltctl::make_ryll_quad().value(), gen));
    worst = std::max(worst, alloc_test_roundtrip(tiltctl::make_dual_axis_quad().value(), gen));
    worst = std::max(worst, alloc_test_roundtrip(tiltctl::make_fixed_hexa().value(), gen));
  }
  INFO("max error = " << worst);
  CHECK(worst < 1e-10);
}

TEST_CASE("T7: outside the feasible set thrust and roll/pitch are kept, the rest reported",
          "[dynamics][T7]") {
  const auto v = tiltctl::make_fixed_hexa().value();
  const auto al = tiltctl::make_allocator(v).value();
  Eigen::Matrix<double, 6, 1> w;
  w << 0.2, -0.1, 3.0, 0.0, 0.0, v.mass * v.gravity;  // far more yaw than the hexa can make
  tiltctl::Allocation<double, 6> out;
  CHECK(tiltctl::allocate(al, w, out) == tiltctl::Status::Infeasible);
  CHECK(out.vertical_force_scale == 1.0);
  CHECK(out.lateral_force_scale == 1.0);
  CHECK(out.roll_pitch_scale == 1.0);
  CHECK(out.yaw_scale < 1.0);
  CHECK(out.yaw_scale > 0.0);
  CHECK(std::abs(out.unallocated(5)) < 1e-9);  // thrust kept
  CHECK(out.unallocated.head<2>().cwiseAbs().maxCoeff() < 1e-9);  // roll/pitch kept
  CHECK(out.unallocated(2) > 0.5);  // the missing yaw is reported
  CHECK((out.f.array() >= 0.0).all());
  // The allocation is within the limits: thrusts >= 0 (omega_min = 0) and <= f_max.
  CHECK((out.f.array() <= al.f_max.array()).all());
  // Tilt limits: a Ryll quad asked for a large lateral force.
  const auto ryll = tiltctl::make_ryll_quad().value();
  const auto ar = tiltctl::make_allocator(ryll).value();
  Eigen::Matrix<double, 6, 1> wl;
  wl << 0, 0, 0, 0, 30.0, ryll.mass * ryll.gravity;
  tiltctl::Allocation<double, 4> o4;
  CHECK(tiltctl::allocate(ar, wl, o4) == tiltctl::Status::Infeasible);
  CHECK(o4.q.cwiseAbs().maxCoeff() <= 0.6 + 1e-12);
  CHECK(o4.lateral_force_scale < 1.0);
  CHECK(o4.lateral_force_scale > 0.0);
  CHECK(o4.vertical_force_scale == 1.0);
  CHECK(std::abs(o4.unallocated(5)) < 1e-9);  // vertical thrust kept
  CHECK(o4.unallocated.head<3>().cwiseAbs().maxCoeff() < 1e-9);  // attitude kept
  CHECK(o4.unallocated(4) > 1.0);  // the missing lateral force is reported
}
