// lqr_step: the law, its set-up checks and its safe fallback.

#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include <tiltctl/control/lqr.hpp>
#include <tiltctl/control/lqr_law.hpp>

#include "tiltctl_test/json.hpp"

TEST_CASE("lqr_step computes u = u_trim - K (x - x_ref)", "[control][lqr_law]") {
  Eigen::Matrix<double, 2, 3> K;
  K << 1, 2, 3, -1, 0.5, 0;
  const Eigen::Vector2d u_trim(1.7, 1.7);
  const auto law = tiltctl::make_lqr_law<3, 2>(K, u_trim);
  REQUIRE(law.ok());
  const Eigen::Vector3d x(0.1, -0.2, 0.3), x_ref(0.0, 0.1, 0.0);
  Eigen::Vector2d u;
  REQUIRE(tiltctl::lqr_step(law.value(), x, x_ref, u) == tiltctl::Status::Ok);
  const Eigen::Vector2d expected = u_trim - K * (x - x_ref);
  CHECK((u - expected).cwiseAbs().maxCoeff() < 1e-15);
}

TEST_CASE("lqr_step regulates the thesis attitude loop to its reference", "[control][lqr_law]") {
  const auto c = tiltctl_test::thesis_case("att_lqr_eq7_15");
  const Eigen::Matrix2d Ad = c["Ad"].matrix(), Bd = c["Bd"].matrix();
  const auto g = tiltctl::design_lqr(Ad, Bd, Eigen::Matrix2d(c["Q"].matrix()),
                                     Eigen::Matrix2d(c["R"].matrix()));
  REQUIRE(g.ok());
  const auto law = tiltctl::make_lqr_law<2, 2>(g.value().K);
  REQUIRE(law.ok());
  Eigen::Vector2d x(0.2, 0.0), u;
  const Eigen::Vector2d x_ref = Eigen::Vector2d::Zero();
  for (int k = 0; k < 500; ++k) {
    REQUIRE(tiltctl::lqr_step(law.value(), x, x_ref, u) == tiltctl::Status::Ok);
    x = Ad * x + Bd * u;
  }
  CHECK(x.norm() < 1e-10);
}

TEST_CASE("lqr_step falls back to u_trim on a non-finite state", "[control][lqr_law]") {
  const auto law = tiltctl::make_lqr_law<2, 1>(Eigen::Matrix<double, 1, 2>(1.0, 2.0),
                                               Eigen::Matrix<double, 1, 1>(0.5));
  REQUIRE(law.ok());
  Eigen::Matrix<double, 1, 1> u;
  Eigen::Vector2d x(std::nan(""), 0.0);
  CHECK(tiltctl::lqr_step(law.value(), x, Eigen::Vector2d::Zero(), u) ==
        tiltctl::Status::InvalidArgument);
  CHECK(u(0) == 0.5);
  x << 0.0, 0.0;
  CHECK(tiltctl::lqr_step(law.value(), x, Eigen::Vector2d(INFINITY, 0.0), u) ==
        tiltctl::Status::InvalidArgument);
  CHECK(u(0) == 0.5);
}

TEST_CASE("make_lqr_law refuses wrong dimensions at set-up", "[control][lqr_law]") {
  const Eigen::MatrixXd K = Eigen::MatrixXd::Ones(2, 3);
  auto law = tiltctl::make_lqr_law<2, 2>(K);
  CHECK(law.status() == tiltctl::Status::InvalidArgument);
  CHECK(std::string(law.message()).find("K is 2x3 but must be 2x2") != std::string::npos);
  Eigen::MatrixXd Knan = Eigen::MatrixXd::Ones(2, 2);
  Knan(1, 1) = std::nan("");
  CHECK(tiltctl::make_lqr_law<2, 2>(Knan).status() == tiltctl::Status::InvalidArgument);
  // float law from a float design
  const auto lf = tiltctl::make_lqr_law<3, 2>(Eigen::Matrix<float, 2, 3>::Ones().eval());
  CHECK(lf.ok());
}
