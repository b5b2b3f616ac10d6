// observer_step / observer_correct / observer_predict: both forms, their equivalence, and
// the handling of bad measurements.

#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include <tiltctl/control/lqe.hpp>
#include <tiltctl/control/observer.hpp>

#include "tiltctl_test/json.hpp"

namespace {
using Obs = tiltctl::Observer<double, 10, 4, 6>;
Obs observer_of_thesis_sec8_2() {
  const auto c = tiltctl_test::thesis_case("observer_model_sec8_2");
  const Eigen::MatrixXd A = c["Ad"].matrix(), B = c["Bd"].matrix(), C = c["C"].matrix();
  const auto g = tiltctl::design_lqe(A, C, c["Q_obs_assumed"].matrix(), c["R_obs"].matrix());
  REQUIRE(g.ok());
  auto obs = tiltctl::make_observer<10, 4, 6>(A, B, C, g.value().L, g.value().L_filter);
  REQUIRE(obs.ok());
  return obs.value();
}
}  // namespace

TEST_CASE("observer: predictor and filter forms give the same prediction", "[control][observer]") {
  const Obs obs = observer_of_thesis_sec8_2();
  tiltctl::ObserverState<double, 10> pred, filt;
  Eigen::Matrix<double, 10, 1> x;
  x << 0.1, -0.2, 0.05, 0.0, -0.1, 0.3, 0.02, -0.02, 0.1, 0.1;
  const double e0 = x.norm();
  double filter_error = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector4d u = Eigen::Vector4d::Constant(0.1 * std::sin(0.02 * k));
    const Eigen::Matrix<double, 6, 1> y = obs.C * x;
    REQUIRE(tiltctl::observer_step(obs, pred, u, y) == tiltctl::Status::Ok);
    REQUIRE(tiltctl::observer_correct(obs, filt, y) == tiltctl::Status::Ok);
    filter_error = (x - filt.x_filt).norm();  // x(k) against xhat(k|k)
    REQUIRE(tiltctl::observer_predict(obs, filt, u) == tiltctl::Status::Ok);
    // L = A L_filter, so both recursions are one and the same.
    REQUIRE((pred.x_pred - filt.x_pred).norm() <= 1e-12 * std::max(1.0, x.norm()));
    x = obs.A * x + obs.B * u;
  }
  CHECK((x - pred.x_pred).norm() < 1e-6 * e0);
  CHECK(filter_error < 1e-6 * e0);
}

TEST_CASE("observer: a NaN measurement is skipped and reported", "[control][observer]") {
  const Obs obs = observer_of_thesis_sec8_2();
  tiltctl::ObserverState<double, 10> st;
  st.x_pred.setConstant(0.01);
  const Eigen::Vector4d u(0.1, 0.2, 0.0, 0.0);
  Eigen::Matrix<double, 6, 1> y = Eigen::Matrix<double, 6, 1>::Zero();
  y(2) = std::nan("");
  const Eigen::Matrix<double, 10, 1> open_loop = obs.A * st.x_pred + obs.B * u;
  CHECK(tiltctl::observer_step(obs, st, u, y) == tiltctl::Status::InvalidArgument);
  CHECK((st.x_pred - open_loop).norm() < 1e-15);
  CHECK(tiltctl::observer_correct(obs, st, y) == tiltctl::Status::InvalidArgument);
  CHECK(st.x_filt == st.x_pred);
  const Eigen::Matrix<double, 10, 1> before = st.x_pred;
  CHECK(tiltctl::observer_step(obs, st, Eigen::Vector4d::Constant(INFINITY),
                               Eigen::Matrix<double, 6, 1>::Zero()) ==
        tiltctl::Status::InvalidArgument);
  CHECK(st.x_pred == before);
}

TEST_CASE("make_observer refuses wrong dimensions", "[control][observer]") {
  const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(3, 3), B = Eigen::MatrixXd::Ones(3, 1);
  const Eigen::MatrixXd C = Eigen::MatrixXd::Ones(1, 3), L = Eigen::MatrixXd::Ones(3, 1);
  CHECK(tiltctl::make_observer<3, 1, 1>(A, B, C, L, L).ok());
  const auto bad = tiltctl::make_observer<3, 1, 1>(A, B, C, Eigen::MatrixXd::Ones(1, 3), L);
  CHECK(bad.status() == tiltctl::Status::InvalidArgument);
  CHECK(std::string(bad.message()).find("L is 1x3 but must be 3x1") != std::string::npos);
}
