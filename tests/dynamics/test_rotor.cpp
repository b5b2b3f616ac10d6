// Rotor builders: the thesis form (γ, L, z) and the PX4-like form (position, axis).

#include <catch2/catch.hpp>

#include <string>

#include <Eigen/Geometry>

#include <tiltctl/dynamics/rotor.hpp>

namespace {

bool rotor_test_contains(const char* haystack, const char* needle) {
  return std::string(haystack).find(needle) != std::string::npos;
}

}  // namespace

TEST_CASE("rotor_from_arm is the thesis form d = (L cos g, L sin g, z), R0 = Rz(g)", "[dynamics]") {
  const double g = 0.7, L = 0.3, z = -0.05;
  const auto r = tiltctl::rotor_from_arm(g, L, z, -1);
  REQUIRE(r.ok());
  CHECK(r.value().position.isApprox(Eigen::Vector3d(L * std::cos(g), L * std::sin(g), z), 1e-15));
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(g, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  CHECK((r.value().R_mount - Rz).cwiseAbs().maxCoeff() < 1e-15);
  CHECK(r.value().sigma == -1);
  CHECK_FALSE(tiltctl::rotor_from_arm(0.0, -0.1, 0.0, 1).ok());
}

TEST_CASE("rotor_from_axis builds a mount frame whose z is the axis and x the arm", "[dynamics]") {
  const Eigen::Vector3d p(0.2, 0.1, 0.05), a(0.1, -0.2, 2.0);
  const auto r = tiltctl::rotor_from_axis(p, a, 1);
  REQUIRE(r.ok());
  const Eigen::Matrix3d& R0 = r.value().R_mount;
  CHECK((R0.transpose() * R0 - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-15);
  CHECK(R0.determinant() == Approx(1.0).margin(1e-15));
  CHECK((R0.col(2) - a.normalized()).norm() < 1e-15);
  CHECK(R0.col(0).dot(p) > 0.0);
  CHECK(std::abs(R0.col(0).dot(a)) < 1e-15);
  // A rotor on the CG, or above it, still gets a frame.
  CHECK(tiltctl::rotor_from_axis(Eigen::Vector3d::Zero().eval(), a, 1).ok());
  CHECK(tiltctl::rotor_from_axis(Eigen::Vector3d(0, 0, 0.1), Eigen::Vector3d(0, 0, 1), 1).ok());
  const auto bad = tiltctl::rotor_from_axis(p, Eigen::Vector3d::Zero().eval(), 1);
  CHECK_FALSE(bad.ok());
  CHECK(rotor_test_contains(bad.message(), "rotor_from_axis: axis (0, 0, 0)"));
  CHECK(rotor_test_contains(bad.message(), "non-zero length"));
}
