// Tests of tiltctl/core/types.hpp: the Eigen aliases and the compile-time size helpers.

#include <complex>
#include <type_traits>

#include <catch2/catch.hpp>

#include "tiltctl/core/types.hpp"

namespace {
constexpr int Dyn = Eigen::Dynamic;
}

TEST_CASE("The aliases are the Eigen types they name", "[core][types]") {
  STATIC_REQUIRE(std::is_same<tiltctl::Vector<double, 3>, Eigen::Vector3d>::value);
  STATIC_REQUIRE(std::is_same<tiltctl::Vector<float, 4>, Eigen::Vector4f>::value);
  STATIC_REQUIRE(std::is_same<tiltctl::Vector<double, Dyn>, Eigen::VectorXd>::value);
  STATIC_REQUIRE(std::is_same<tiltctl::Matrix<double, 2, 3>, Eigen::Matrix<double, 2, 3>>::value);
  STATIC_REQUIRE(std::is_same<tiltctl::Matrix<float, 4, 4>, Eigen::Matrix4f>::value);
  STATIC_REQUIRE(std::is_same<tiltctl::Matrix<double, Dyn, 2>, Eigen::MatrixX2d>::value);
  STATIC_REQUIRE(std::is_same<tiltctl::MatrixX<double>, Eigen::MatrixXd>::value);
  STATIC_REQUIRE(std::is_same<tiltctl::MatrixX<float>, Eigen::MatrixXf>::value);
  STATIC_REQUIRE(std::is_same<tiltctl::VectorX<double>, Eigen::VectorXd>::value);
  STATIC_REQUIRE(std::is_same<tiltctl::VectorX<float>, Eigen::VectorXf>::value);
  STATIC_REQUIRE(std::is_same<tiltctl::ComplexVectorX<double>, Eigen::VectorXcd>::value);
  STATIC_REQUIRE(std::is_same<tiltctl::ComplexVectorX<float>, Eigen::VectorXcf>::value);
  // Column vectors, not row vectors.
  STATIC_REQUIRE(tiltctl::Vector<double, 5>::ColsAtCompileTime == 1);
  STATIC_REQUIRE(tiltctl::Vector<double, 5>::RowsAtCompileTime == 5);
}

TEST_CASE("detail::add_sizes adds fixed sizes and propagates Dynamic", "[core][types]") {
  using tiltctl::detail::add_sizes;
  STATIC_REQUIRE(add_sizes(3, 4) == 7);
  STATIC_REQUIRE(add_sizes(0, 5) == 5);
  STATIC_REQUIRE(add_sizes(5, 0) == 5);
  STATIC_REQUIRE(add_sizes(0, 0) == 0);
  STATIC_REQUIRE(add_sizes(1, 1) == 2);  // -1 + ... must not be confused with Dynamic
  STATIC_REQUIRE(add_sizes(Dyn, 4) == Dyn);
  STATIC_REQUIRE(add_sizes(4, Dyn) == Dyn);
  STATIC_REQUIRE(add_sizes(Dyn, Dyn) == Dyn);
  STATIC_REQUIRE(add_sizes(Dyn, 1) == Dyn);  // naive -1 + 1 would give 0
  STATIC_REQUIRE(add_sizes(1, Dyn) == Dyn);
  // Usable as a template argument: the augmented size of the servo design (Ny + Nx).
  using Aug = tiltctl::Matrix<double, add_sizes(2, 6), add_sizes(2, 6)>;
  STATIC_REQUIRE(Aug::RowsAtCompileTime == 8);
  CHECK(add_sizes(12, 6) == 18);  // run-time call as well
}

TEST_CASE("detail::common_size prefers a fixed size", "[core][types]") {
  using tiltctl::detail::common_size;
  STATIC_REQUIRE(common_size(3, 3) == 3);
  STATIC_REQUIRE(common_size(Dyn, 3) == 3);
  STATIC_REQUIRE(common_size(3, Dyn) == 3);
  STATIC_REQUIRE(common_size(Dyn, Dyn) == Dyn);
  STATIC_REQUIRE(common_size(0, Dyn) == 0);
  STATIC_REQUIRE(common_size(Dyn, 0) == 0);
  // Mismatched fixed sizes are the caller's run-time check; the first one is kept.
  STATIC_REQUIRE(common_size(3, 4) == 3);
  CHECK(common_size(Dyn, 7) == 7);
}
