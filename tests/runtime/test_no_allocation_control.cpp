// Every run-time step of the control module runs without a single heap allocation.

#include <catch2/catch.hpp>

#include <tiltctl/control.hpp>

#include "tiltctl_test/json.hpp"
#include "tiltctl_test/no_allocation.hpp"

TEST_CASE("control run-time steps do not allocate", "[runtime][control]") {
  const auto c = tiltctl_test::thesis_case("observer_model_sec8_2");
  const Eigen::MatrixXd A = c["Ad"].matrix(), B = c["Bd"].matrix(), C = c["C"].matrix();
  const auto g = tiltctl::design_lqe(A, C, c["Q_obs_assumed"].matrix(), c["R_obs"].matrix());
  REQUIRE(g.ok());
  const auto obs = tiltctl::make_observer<10, 4, 6>(A, B, C, g.value().L, g.value().L_filter);
  REQUIRE(obs.ok());
  const auto lqr = tiltctl::make_lqr_law<10, 4>(Eigen::MatrixXd::Constant(4, 10, 0.1));
  REQUIRE(lqr.ok());
  auto servo = tiltctl::make_servo_law<10, 4, 2>(Eigen::MatrixXd::Constant(4, 2, 0.2),
                                                 Eigen::MatrixXd::Constant(4, 10, 0.1),
                                                 Eigen::MatrixXd::Identity(2, 10), 0.02);
  REQUIRE(servo.ok());
  servo.value().anti_windup = tiltctl::AntiWindup::Clamp;
  servo.value().u_max.setConstant(-1.0);  // always saturated: the anti-windup path runs too

  tiltctl::ObserverState<double, 10> st;
  tiltctl::ServoState<double, 2> servo_state;
  Eigen::Vector4d u = Eigen::Vector4d::Zero();
  Eigen::Matrix<double, 6, 1> y = Eigen::Matrix<double, 6, 1>::Constant(0.01);
  const Eigen::Matrix<double, 10, 1> x_ref = Eigen::Matrix<double, 10, 1>::Zero();
  const Eigen::Vector2d r(0.1, -0.1);
  int ok = 0;
  int saturated = 0;
  tiltctl_test::NoAllocationScope guard;
  for (int k = 0; k < 100; ++k) {
    ok += tiltctl::observer_step(obs.value(), st, u, y) == tiltctl::Status::Ok;
    ok += tiltctl::observer_correct(obs.value(), st, y) == tiltctl::Status::Ok;
    ok += tiltctl::observer_predict(obs.value(), st, u) == tiltctl::Status::Ok;
    ok += tiltctl::lqr_step(lqr.value(), st.x_pred, x_ref, u) == tiltctl::Status::Ok;
    ok += tiltctl::servo_step(servo.value(), servo_state, st.x_pred, r, u) == tiltctl::Status::Ok;
    saturated += servo_state.saturated ? 1 : 0;
  }
  y(0) = std::nan("");  // the fallback paths too
  tiltctl::observer_step(obs.value(), st, u, y);
  tiltctl::lqr_step(lqr.value(), Eigen::Matrix<double, 10, 1>::Constant(std::nan("")), x_ref, u);
  const auto nan_servo = tiltctl::servo_step(
      servo.value(), servo_state, Eigen::Matrix<double, 10, 1>::Constant(std::nan("")), r, u);
  const std::size_t allocations = guard.release();
  CHECK(allocations == 0);
  CHECK(ok == 500);
  CHECK(saturated == 100);
  CHECK(nan_servo == tiltctl::Status::InvalidArgument);
}

TEST_CASE("float run-time steps do not allocate", "[runtime][control]") {
  const auto lqr = tiltctl::make_lqr_law<4, 2>(Eigen::Matrix<float, 2, 4>::Constant(0.5f).eval());
  REQUIRE(lqr.ok());
  const auto servo =
      tiltctl::make_servo_law<4, 2, 1>(Eigen::Matrix<float, 2, 1>::Constant(0.2f).eval(),
                                       Eigen::Matrix<float, 2, 4>::Constant(0.1f).eval(),
                                       Eigen::Matrix<float, 1, 4>::Constant(1.0f).eval(), 0.02f);
  REQUIRE(servo.ok());
  const auto obs = tiltctl::make_observer<4, 2, 1>(
      Eigen::Matrix4f::Identity().eval(), Eigen::Matrix<float, 4, 2>::Constant(0.1f).eval(),
      Eigen::Matrix<float, 1, 4>::Constant(1.0f).eval(), Eigen::Vector4f::Constant(0.1f).eval(),
      Eigen::Vector4f::Constant(0.1f).eval());
  REQUIRE(obs.ok());
  tiltctl::ServoState<float, 1> servo_state;
  tiltctl::ObserverState<float, 4> obs_state;
  Eigen::Vector4f x = Eigen::Vector4f::Constant(0.1f);
  Eigen::Vector2f u;
  const Eigen::Matrix<float, 1, 1> y(0.3f);
  tiltctl_test::NoAllocationScope guard;
  int ok = 0;
  ok += tiltctl::lqr_step(lqr.value(), x, Eigen::Vector4f::Zero().eval(), u) == tiltctl::Status::Ok;
  ok += tiltctl::servo_step(servo.value(), servo_state, x, y, u) == tiltctl::Status::Ok;
  ok += tiltctl::observer_step(obs.value(), obs_state, u, y) == tiltctl::Status::Ok;
  ok += tiltctl::observer_correct(obs.value(), obs_state, y) == tiltctl::Status::Ok;
  ok += tiltctl::observer_predict(obs.value(), obs_state, u) == tiltctl::Status::Ok;
  CHECK(guard.release() == 0);
  CHECK(ok == 5);
}
