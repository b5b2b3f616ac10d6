// Tests of tiltctl/core/state_space.hpp: default construction and fixed/dynamic instantiation
// of ContinuousModel and DiscreteModel.

#include <type_traits>

#include <catch2/catch.hpp>

#include "tiltctl/core/state_space.hpp"

// Explicit instantiations: every member of the class templates must compile for these.
template struct tiltctl::DiscreteModel<double, 4, 2>;
template struct tiltctl::DiscreteModel<float, 4, 2>;
template struct tiltctl::DiscreteModel<double>;
template struct tiltctl::DiscreteModel<double, 3, Eigen::Dynamic>;
template struct tiltctl::ContinuousModel<double, 4, 2, 1>;
template struct tiltctl::ContinuousModel<float, 6, 3, 2>;
template struct tiltctl::ContinuousModel<double, 3, 1, 0>;  // no outputs
template struct tiltctl::ContinuousModel<double>;

using tiltctl::ContinuousModel;
using tiltctl::DiscreteModel;

TEST_CASE("Default template arguments are double and Dynamic", "[core][state_space]") {
  STATIC_REQUIRE(std::is_same<ContinuousModel<>, ContinuousModel<double, Eigen::Dynamic,
                                                                 Eigen::Dynamic, Eigen::Dynamic>>::value);
  STATIC_REQUIRE(
      std::is_same<DiscreteModel<>, DiscreteModel<double, Eigen::Dynamic, Eigen::Dynamic>>::value);
  STATIC_REQUIRE(std::is_same<decltype(ContinuousModel<>::A), Eigen::MatrixXd>::value);
  STATIC_REQUIRE(std::is_same<decltype(DiscreteModel<>::B), Eigen::MatrixXd>::value);
  STATIC_REQUIRE(std::is_same<decltype(DiscreteModel<>::Ts), double>::value);
  STATIC_REQUIRE(std::is_same<decltype(DiscreteModel<float, 2, 1>::Ts), float>::value);
}

TEST_CASE("Fixed-size members have the documented shapes", "[core][state_space]") {
  using CM = ContinuousModel<double, 4, 2, 3>;
  STATIC_REQUIRE(std::is_same<decltype(CM::A), Eigen::Matrix<double, 4, 4>>::value);
  STATIC_REQUIRE(std::is_same<decltype(CM::B), Eigen::Matrix<double, 4, 2>>::value);
  STATIC_REQUIRE(std::is_same<decltype(CM::C), Eigen::Matrix<double, 3, 4>>::value);
  STATIC_REQUIRE(std::is_same<decltype(CM::D), Eigen::Matrix<double, 3, 2>>::value);
  using DM = DiscreteModel<float, 4, 2>;
  STATIC_REQUIRE(std::is_same<decltype(DM::A), Eigen::Matrix<float, 4, 4>>::value);
  STATIC_REQUIRE(std::is_same<decltype(DM::B), Eigen::Matrix<float, 4, 2>>::value);
  using Mixed = DiscreteModel<double, 3, Eigen::Dynamic>;
  STATIC_REQUIRE(std::is_same<decltype(Mixed::A), Eigen::Matrix3d>::value);
  STATIC_REQUIRE(std::is_same<decltype(Mixed::B), Eigen::Matrix<double, 3, Eigen::Dynamic>>::value);
}

TEST_CASE("Default-constructed models", "[core][state_space]") {
  SECTION("dynamic models are empty, Ts is zero") {
    const DiscreteModel<> d;
    CHECK(d.A.size() == 0);
    CHECK(d.B.size() == 0);
    CHECK(d.Ts == 0.0);
    const ContinuousModel<> c;
    CHECK(c.A.size() == 0);
    CHECK(c.B.size() == 0);
    CHECK(c.C.size() == 0);
    CHECK(c.D.size() == 0);
  }
  SECTION("fixed models have their sizes and Ts = 0") {
    const DiscreteModel<double, 4, 2> d{};
    CHECK(d.A.rows() == 4);
    CHECK(d.A.cols() == 4);
    CHECK(d.B.rows() == 4);
    CHECK(d.B.cols() == 2);
    CHECK(d.Ts == 0.0);
    const DiscreteModel<float, 3, 1> f;
    CHECK(f.Ts == 0.0f);
    const ContinuousModel<double, 3, 1, 0> c{};
    CHECK(c.C.rows() == 0);
    CHECK(c.C.cols() == 3);
    CHECK(c.D.rows() == 0);
    CHECK(c.D.cols() == 1);
  }
}

TEST_CASE("Models are aggregates holding what they are given", "[core][state_space]") {
  STATIC_REQUIRE(std::is_aggregate<DiscreteModel<double, 2, 1>>::value);
  STATIC_REQUIRE(std::is_aggregate<ContinuousModel<double, 2, 1, 1>>::value);

  Eigen::Matrix2d A;
  A << 1.0, 0.02, 0.0, 1.0;
  const Eigen::Vector2d B(2e-4, 0.02);
  const DiscreteModel<double, 2, 1> d{A, B, 0.02};
  CHECK(d.A.isApprox(A, 0.0));
  CHECK(d.B.isApprox(B, 0.0));
  CHECK(d.Ts == 0.02);

  ContinuousModel<> c;
  c.A = Eigen::MatrixXd::Identity(5, 5);
  c.B = Eigen::MatrixXd::Ones(5, 2);
  c.C = Eigen::MatrixXd::Zero(0, 5);  // no outputs
  c.D = Eigen::MatrixXd::Zero(0, 2);
  const ContinuousModel<> copy = c;
  CHECK(copy.A.isIdentity(0.0));
  CHECK(copy.B.cols() == 2);
  CHECK(copy.C.rows() == 0);
  CHECK(copy.D.cols() == 2);
}
