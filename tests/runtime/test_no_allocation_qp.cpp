// ActiveSetSolver::solve() allocates nothing: Eigen's malloc check (EIGEN_RUNTIME_NO_MALLOC)
// and the global operator-new counter, over a whole MPC sequence (warm and cold), infeasible,
// iteration-capped and invalid calls, for fixed and dynamic sizes, small and large working sets.
#include <catch2/catch.hpp>

#include <limits>
#include <memory>
#include <string>

#include <tiltctl/io/qp_file.hpp>
#include <tiltctl/qp.hpp>

#include "tiltctl_test/no_allocation.hpp"

using tiltctl::Status;

namespace {

template <class Solver, class Seq>
void run_sequence(Solver& s, const Seq& seq, bool cold) {
  using VNv = typename Solver::VectorNv;
  using VNc = typename Solver::VectorNc;
  for (const auto& q : seq.qps) {
    // Conversions (and their allocations, for Dynamic) happen outside the guarded block.
    const VNv f = q.f, lb = q.lb, ub = q.ub;
    const VNc lbA = q.lbA, ubA = q.ubA;
    tiltctl_test::NoAllocationScope guard;
    if (cold) s.reset_working_set();
    const Status st = s.solve(f, lb, ub, lbA, ubA);
    REQUIRE(guard.release() == 0);
    REQUIRE(st == Status::Ok);
  }
}

const auto& sequence() {
  static const auto seq = tiltctl::io::read_qps<double>(std::string(TILTCTL_TEST_DATA_DIR) +
                                                        "/qp_sequences/mpc18x6.qps");
  return seq;
}

/// The 80-variable sequence: its working sets grow past 16 entries, where the factor switches
/// to blocked triangular solves and several constraints are added per step.
const auto& large_sequence() {
  static const auto seq = tiltctl::io::read_qps<double>(std::string(TILTCTL_TEST_DATA_DIR) +
                                                        "/qp_sequences/mpc40x20.qps");
  return seq;
}

}  // namespace

TEST_CASE("QP solve allocates nothing (fixed sizes)", "[qp][runtime]") {
  REQUIRE(sequence().ok());
  const auto& seq = sequence().value();
  tiltctl::qp::ActiveSetSolver<double, 12, 12> s;
  REQUIRE(s.setup(seq.H, seq.A) == Status::Ok);
  run_sequence(s, seq, false);
  run_sequence(s, seq, true);
  tiltctl::qp::ActiveSetSolver<float, 12, 12> sf;
  REQUIRE(sf.setup(seq.H.cast<float>(), seq.A.cast<float>()) == Status::Ok);
  const auto& q = seq.qps[100];
  const Eigen::Matrix<float, 12, 1> f = q.f.cast<float>(), lb = q.lb.cast<float>(),
                                    ub = q.ub.cast<float>(), lbA = q.lbA.cast<float>(),
                                    ubA = q.ubA.cast<float>();
  tiltctl_test::NoAllocationScope guard;
  const Status st = sf.solve(f, lb, ub, lbA, ubA);
  REQUIRE(guard.release() == 0);
  CHECK(st == Status::Ok);
}

TEST_CASE("QP solve allocates nothing with large working sets (80 variables)", "[qp][runtime]") {
  REQUIRE(large_sequence().ok());
  const auto& seq = large_sequence().value();
  tiltctl::qp::ActiveSetSolver<double> dynamic;
  REQUIRE(dynamic.setup(seq.H, seq.A) == Status::Ok);
  run_sequence(dynamic, seq, false);
  run_sequence(dynamic, seq, true);
  // About 150 kB of fixed-size buffers: on the heap, created outside the guarded calls.
  auto fixed = std::make_unique<tiltctl::qp::ActiveSetSolver<double, 80, 80>>();
  REQUIRE(fixed->setup(seq.H, seq.A) == Status::Ok);
  run_sequence(*fixed, seq, false);
}

TEST_CASE("QP solve allocates nothing (dynamic sizes, every exit path)", "[qp][runtime]") {
  REQUIRE(sequence().ok());
  const auto& seq = sequence().value();
  tiltctl::qp::ActiveSetSolver<double> s;
  REQUIRE(s.setup(seq.H, seq.A) == Status::Ok);
  run_sequence(s, seq, false);
  run_sequence(s, seq, true);

  // Infeasible: rows u_prev + T du >= 1 cannot hold with |du| <= 0.05.
  const auto& q = seq.qps[10];
  Eigen::VectorXd lbA = Eigen::VectorXd::Constant(12, 1.0), ubA = q.ubA.cwiseMax(1.0);
  Eigen::VectorXd bad_f = q.f;
  bad_f(0) = std::numeric_limits<double>::quiet_NaN();
  {
    tiltctl_test::NoAllocationScope guard;
    const Status st = s.solve(q.f, q.lb, q.ub, lbA, ubA);
    const Status st2 = s.solve(bad_f, q.lb, q.ub, q.lbA, q.ubA);
    REQUIRE(guard.release() == 0);
    CHECK(st == Status::Infeasible);
    CHECK(st2 == Status::InvalidArgument);
  }
  // Iteration cap.
  tiltctl::qp::ActiveSetSolver<double>::Settings set;
  set.max_iterations = 1;
  REQUIRE(s.setup(seq.H, seq.A, set) == Status::Ok);
  const auto& q2 = seq.qps[1];
  const Eigen::VectorXd f100 = q2.f * 100.0;
  {
    tiltctl_test::NoAllocationScope guard;
    const Status st = s.solve(f100, q2.lb, q2.ub, q2.lbA, q2.ubA);
    REQUIRE(guard.release() == 0);
    CHECK((st == Status::MaxIterations || st == Status::Ok));
  }
}

TEST_CASE("QP solve takes views without copies: .head(), Map, fixed vectors", "[qp][runtime]") {
  REQUIRE(sequence().ok());
  const auto& seq = sequence().value();
  tiltctl::qp::ActiveSetSolver<double> dynamic;
  REQUIRE(dynamic.setup(seq.H, seq.A) == Status::Ok);
  tiltctl::qp::ActiveSetSolver<double, 12, 12> fixed;
  REQUIRE(fixed.setup(seq.H, seq.A) == Status::Ok);
  // One buffer holding f, lb, ub, lbA, ubA back to back (as a caller's workspace might), a
  // longer vector of which only the head is the QP's, and fixed-size copies.
  const auto& q = seq.qps[42];
  Eigen::VectorXd packed(60), longer(20);
  packed << q.f, q.lb, q.ub, q.lbA, q.ubA;
  longer.setConstant(99.0);
  longer.head(12) = q.f;
  const Eigen::Matrix<double, 12, 1> f12 = q.f, lb12 = q.lb, ub12 = q.ub, lbA12 = q.lbA,
                                     ubA12 = q.ubA;
  const Eigen::Map<const Eigen::VectorXd> mf(packed.data(), 12), mlb(packed.data() + 12, 12),
      mub(packed.data() + 24, 12), mlbA(packed.data() + 36, 12), mubA(packed.data() + 48, 12);
  Status s1, s2, s3, s4;
  Eigen::VectorXd x1, x2, x3, x4;
  {
    tiltctl_test::NoAllocationScope guard;
    s1 = dynamic.solve(longer.head(12), packed.segment(12, 12), packed.segment(24, 12),
                       packed.segment(36, 12), packed.segment(48, 12));
    REQUIRE(guard.release() == 0);
  }
  x1 = dynamic.x();
  {
    tiltctl_test::NoAllocationScope guard;
    s2 = dynamic.solve(mf, mlb, mub, mlbA, mubA);
    REQUIRE(guard.release() == 0);
  }
  x2 = dynamic.x();
  {
    tiltctl_test::NoAllocationScope guard;
    s3 = dynamic.solve(f12, lb12, ub12, lbA12, ubA12);  // fixed vectors, Dynamic solver
    REQUIRE(guard.release() == 0);
  }
  x3 = dynamic.x();
  {
    tiltctl_test::NoAllocationScope guard;
    s4 = fixed.solve(longer.head<12>(), mlb, mub, packed.segment<12>(36), mubA);
    REQUIRE(guard.release() == 0);
  }
  x4 = fixed.x();
  CHECK(s1 == Status::Ok);
  CHECK(s2 == Status::Ok);
  CHECK(s3 == Status::Ok);
  CHECK(s4 == Status::Ok);
  CHECK((x1 - x2).lpNorm<Eigen::Infinity>() == 0.0);
  CHECK((x1 - x3).lpNorm<Eigen::Infinity>() == 0.0);
  CHECK((x1 - x4).lpNorm<Eigen::Infinity>() < 1e-12 * (1.0 + x1.lpNorm<Eigen::Infinity>()));
}
