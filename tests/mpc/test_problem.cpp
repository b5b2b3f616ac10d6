// MpcProblem validation: condense() refuses what cannot work and says what to fix.

#include <catch2/catch.hpp>

#include <limits>
#include <string>
#include <tuple>
#include <utility>

#include <tiltctl/mpc/condense.hpp>
#include <tiltctl/mpc/problem.hpp>

#include "mpc_test_support.hpp"

using mpc_test::Problem;
using tiltctl::Status;

namespace {

// Status and message of condense(p); the message must start with the function's name.
std::pair<Status, std::string> problem_test_refusal(const Problem& p) {
  const auto c = tiltctl::mpc::condense(p);
  const std::string msg = c.message();
  if (!c.ok()) {
    CHECK(msg.rfind("condense: ", 0) == 0);
  }
  return {c.status(), msg};
}

bool problem_test_mentions(const std::string& msg, const char* what) {
  return msg.find(what) != std::string::npos;
}

}  // namespace

TEST_CASE("MpcProblem: the thesis problem is valid", "[mpc][problem]") {
  const auto c = tiltctl::mpc::condense(mpc_test::thesis_problem());
  REQUIRE(c.ok());
  CHECK(std::string(c.message()).empty());
}

TEST_CASE("MpcProblem: horizons", "[mpc][problem]") {
  Problem p = mpc_test::thesis_problem();
  p.Nu = 19;
  auto [s, msg] = problem_test_refusal(p);
  CHECK(s == Status::InvalidArgument);
  CHECK(problem_test_mentions(msg, "Nu = 19 exceeds Nx = 18"));
  p.Nu = 0;
  std::tie(s, msg) = problem_test_refusal(p);
  CHECK(s == Status::InvalidArgument);
  CHECK(problem_test_mentions(msg, "Nu = 0"));
  p = mpc_test::thesis_problem();
  p.Nx = 0;
  std::tie(s, msg) = problem_test_refusal(p);
  CHECK(s == Status::InvalidArgument);
  CHECK(problem_test_mentions(msg, "Nx = 0"));
  p = mpc_test::thesis_problem();
  p.Nu = p.Nx;  // Nu = Nx is allowed
  CHECK(tiltctl::mpc::condense(p).ok());
}

TEST_CASE("MpcProblem: sizes and finiteness", "[mpc][problem]") {
  Problem p = mpc_test::thesis_problem();
  p.B = Eigen::MatrixXd::Zero(7, 2);
  auto [s, msg] = problem_test_refusal(p);
  CHECK(s == Status::InvalidArgument);
  CHECK(problem_test_mentions(msg, "B is 7x2 but must be 8x2"));
  p = mpc_test::thesis_problem();
  p.C = Eigen::MatrixXd::Zero(2, 7);
  std::tie(s, msg) = problem_test_refusal(p);
  CHECK(problem_test_mentions(msg, "C is 2x7"));
  p = mpc_test::thesis_problem();
  p.A(3, 4) = std::numeric_limits<double>::quiet_NaN();
  std::tie(s, msg) = problem_test_refusal(p);
  CHECK(s == Status::InvalidArgument);
  CHECK(problem_test_mentions(msg, "A(3,4) is NaN"));
  p = mpc_test::thesis_problem();
  p.Q = Eigen::MatrixXd::Identity(3, 3);
  std::tie(s, msg) = problem_test_refusal(p);
  CHECK(problem_test_mentions(msg, "Q is 3x3 but must be 2x2"));
  p = mpc_test::thesis_problem();
  p.K_inner = Eigen::MatrixXd::Zero(2, 7);
  std::tie(s, msg) = problem_test_refusal(p);
  CHECK(problem_test_mentions(msg, "K_inner is 2x7 but must be 2x8"));
  p = mpc_test::thesis_problem();
  p.u_max = Eigen::VectorXd();
  std::tie(s, msg) = problem_test_refusal(p);
  CHECK(problem_test_mentions(msg, "u_min and u_max have 2 and 0 entries"));
  p = mpc_test::thesis_problem();
  p.Q_terminal = Eigen::MatrixXd::Identity(9, 9);
  std::tie(s, msg) = problem_test_refusal(p);
  CHECK(problem_test_mentions(msg, "Q_terminal"));
}

TEST_CASE("MpcProblem: weights must be (semi)definite", "[mpc][problem]") {
  Problem p = mpc_test::thesis_problem();
  p.R(1, 1) = 0.0;
  auto [s, msg] = problem_test_refusal(p);
  CHECK(s == Status::NonConvex);
  CHECK(problem_test_mentions(msg, "R is not positive definite"));
  p = mpc_test::thesis_problem();
  p.Q(0, 0) = -1.0;
  std::tie(s, msg) = problem_test_refusal(p);
  CHECK(s == Status::NonConvex);
  CHECK(problem_test_mentions(msg, "Q is not positive semidefinite"));
  p = mpc_test::thesis_problem();
  p.Q(0, 1) = 0.5;  // asymmetric
  std::tie(s, msg) = problem_test_refusal(p);
  CHECK(s == Status::InvalidArgument);
  CHECK(problem_test_mentions(msg, "Q is not symmetric"));
  p = mpc_test::thesis_problem();
  p.Q(0, 0) = 0.0;  // semidefinite output weight is fine (R > 0 keeps H definite)
  CHECK(tiltctl::mpc::condense(p).ok());
}

TEST_CASE("MpcProblem: bound boxes", "[mpc][problem]") {
  Problem p = mpc_test::thesis_problem();
  p.u_min(1) = 0.4;
  auto [s, msg] = problem_test_refusal(p);
  CHECK(s == Status::InvalidArgument);
  CHECK(problem_test_mentions(msg, "empty feasible box: u_min(1) = 0.4 is not below u_max(1)"));
  p = mpc_test::thesis_problem();
  p.du_min = Eigen::Vector2d(-0.1, 0.01);
  p.du_max = Eigen::Vector2d(0.1, 0.1);
  std::tie(s, msg) = problem_test_refusal(p);
  CHECK(problem_test_mentions(msg, "du = 0 must be admissible"));
  p.du_min(1) = -0.1;
  CHECK(tiltctl::mpc::condense(p).ok());
  p.u_max(0) = -std::numeric_limits<double>::infinity();
  std::tie(s, msg) = problem_test_refusal(p);
  CHECK(problem_test_mentions(msg, "empty feasible box"));
  p = mpc_test::thesis_problem();
  p.u_min(0) = std::numeric_limits<double>::quiet_NaN();
  std::tie(s, msg) = problem_test_refusal(p);
  CHECK(problem_test_mentions(msg, "NaN"));
  p = mpc_test::thesis_problem();  // one-sided bounds are fine
  p.u_min(0) = -std::numeric_limits<double>::infinity();
  CHECK(tiltctl::mpc::condense(p).ok());
}

TEST_CASE("MpcProblem: soft output constraints", "[mpc][problem]") {
  Problem p = mpc_test::thesis_problem();
  p.y_min = Eigen::Vector2d(-1.0, -1.0);
  p.y_max = Eigen::Vector2d(1.0, 1.0);
  CHECK(tiltctl::mpc::condense(p).ok());
  p.soft_weight = 0.0;
  auto [s, msg] = problem_test_refusal(p);
  CHECK(problem_test_mentions(msg, "soft_weight = 0"));
  p.soft_weight = 1.0;
  p.soft_linear_weight = -1.0;
  std::tie(s, msg) = problem_test_refusal(p);
  CHECK(problem_test_mentions(msg, "soft_linear_weight = -1"));
  p.soft_linear_weight = 1.0;
  p.C_soft = Eigen::MatrixXd::Zero(1, 8);
  std::tie(s, msg) = problem_test_refusal(p);
  CHECK(problem_test_mentions(msg, "y_min and y_max have 2 and 2 entries but must both have 1"));
  p.y_min = Eigen::VectorXd::Constant(1, 0.0);
  p.y_max = Eigen::VectorXd::Constant(1, -0.1);
  std::tie(s, msg) = problem_test_refusal(p);
  CHECK(problem_test_mentions(msg, "empty feasible box: y_min(0)"));
}
