// Tests of tiltctl/core/controllability.hpp: Kalman matrices, numerical_rank, and the PBH
// controllability / observability / stabilizability / detectability tests, in discrete and
// continuous time, on systems whose answer is known by construction.

#include <algorithm>
#include <cmath>
#include <complex>
#include <random>
#include <type_traits>
#include <vector>

#include <catch2/catch.hpp>

#include "tiltctl/core/c2d.hpp"
#include "tiltctl/core/controllability.hpp"

using tiltctl::LostMode;
using tiltctl::RankTolerance;
using tiltctl::TimeDomain;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using cd = std::complex<double>;

namespace {

// Most cases call the library through these MatrixXd wrappers (renamed where a TimeDomain
// argument would make ADL find the library template too): one instantiation of each
// function template instead of one per argument type keeps the compile time down. Fixed-size,
// expression and float arguments have their own test cases below, calling tiltctl:: directly.
MatrixXd controllability_matrix(const MatrixXd& A, const MatrixXd& B) {
  return tiltctl::controllability_matrix(A, B);
}
MatrixXd observability_matrix(const MatrixXd& A, const MatrixXd& C) {
  return tiltctl::observability_matrix(A, C);
}
Eigen::Index numerical_rank(const MatrixXd& M, double rel_tol = -1.0) {
  return tiltctl::numerical_rank(M, rel_tol);
}
bool is_controllable(const MatrixXd& A, const MatrixXd& B) {
  return tiltctl::is_controllable(A, B);
}
bool is_observable(const MatrixXd& A, const MatrixXd& C) { return tiltctl::is_observable(A, C); }
bool stabilizable(const MatrixXd& A, const MatrixXd& B, TimeDomain d) {
  return tiltctl::is_stabilizable(A, B, d);
}
bool detectable(const MatrixXd& A, const MatrixXd& C, TimeDomain d) {
  return tiltctl::is_detectable(A, C, d);
}
std::vector<LostMode<double>> lost_modes(const MatrixXd& A, const MatrixXd& B,
                                                   TimeDomain d,
                                                   const RankTolerance<double>& tol = {}) {
  return tiltctl::unstabilizable_modes(A, B, d, tol);
}
std::vector<LostMode<double>> hidden_modes(const MatrixXd& A, const MatrixXd& C,
                                                 TimeDomain d,
                                                 const RankTolerance<double>& tol = {}) {
  return tiltctl::undetectable_modes(A, C, d, tol);
}

// Exact equality as a plain bool: keeps Catch from instantiating Eigen's printing for every
// expression type it would otherwise stringify.
bool equal(const MatrixXd& x, const MatrixXd& y) {
  return x.rows() == y.rows() && x.cols() == y.cols() && x == y;
}

MatrixXd random_matrix(std::mt19937& gen, Eigen::Index r, Eigen::Index c) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MatrixXd M(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) M(i, j) = u(gen);
  return M;
}

// A well-conditioned change of coordinates.
MatrixXd random_similarity(std::mt19937& gen, Eigen::Index n) {
  return MatrixXd::Identity(n, n) + 0.3 * random_matrix(gen, n, n);
}

MatrixXd diag(std::initializer_list<double> d) {
  VectorXd v(static_cast<Eigen::Index>(d.size()));
  Eigen::Index i = 0;
  for (double x : d) v(i++) = x;
  return v.asDiagonal();
}

// 2x2 real block with eigenvalues re +- i im.
Eigen::Matrix2d complex_block(double re, double im) {
  Eigen::Matrix2d M;
  M << re, im, -im, re;
  return M;
}

// Every expected eigenvalue appears among the lost modes (within tol) and vice versa.
bool same_modes(const std::vector<LostMode<double>>& lost, const std::vector<cd>& expected,
                double tol) {
  if (lost.size() != expected.size()) return false;
  std::vector<bool> used(lost.size(), false);
  for (const cd& e : expected) {
    bool found = false;
    for (std::size_t i = 0; i < lost.size() && !found; ++i) {
      if (!used[i] && std::abs(lost[i].eigenvalue - e) <= tol) used[i] = found = true;
    }
    if (!found) return false;
  }
  return true;
}

std::string describe(const std::vector<LostMode<double>>& lost) {
  std::string s = "lost modes:";
  for (const auto& l : lost) {
    s += " (" + std::to_string(l.eigenvalue.real()) + "," + std::to_string(l.eigenvalue.imag()) +
         "; sigma " + std::to_string(l.sigma_min) + ")";
  }
  return s;
}

// (A, B) = T [A11 A12; 0 A22] T^-1, T [B1; 0]: the modes of A22 cannot be moved by B.
struct Uncontrollable {
  MatrixXd A, B;
};
Uncontrollable make_uncontrollable(std::mt19937& gen, Eigen::Index n1, Eigen::Index m,
                                   const MatrixXd& A22) {
  const Eigen::Index n2 = A22.rows(), n = n1 + n2;
  MatrixXd Ab = MatrixXd::Zero(n, n);
  Ab.topLeftCorner(n1, n1) = 0.5 * random_matrix(gen, n1, n1);
  Ab.topRightCorner(n1, n2) = random_matrix(gen, n1, n2);
  Ab.bottomRightCorner(n2, n2) = A22;
  MatrixXd Bb = MatrixXd::Zero(n, m);
  Bb.topRows(n1) = random_matrix(gen, n1, m);
  const MatrixXd T = random_similarity(gen, n);
  return {T * Ab * T.inverse(), T * Bb};
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Kalman matrices and numerical rank

TEST_CASE("controllability_matrix of a known chain", "[core][controllability]") {
  // A = [a 1 0; 0 b 1; 0 0 c], B = e3:  [B, AB, A^2 B] = [0 0 1; 0 1 b+c; 1 c c^2].
  const double a = 2.0, b = 3.0, c = 5.0;
  Eigen::Matrix3d A;
  A << a, 1.0, 0.0, 0.0, b, 1.0, 0.0, 0.0, c;
  const Eigen::Vector3d B(0.0, 0.0, 1.0);
  const auto Co = tiltctl::controllability_matrix(A, B);  // fixed-size in, dynamic out
  STATIC_REQUIRE(std::is_same<std::decay_t<decltype(Co)>, MatrixXd>::value);
  REQUIRE(Co.rows() == 3);
  REQUIRE(Co.cols() == 3);
  Eigen::Matrix3d expected;
  expected << 0.0, 0.0, 1.0, 0.0, 1.0, b + c, 1.0, c, c * c;
  CHECK(equal(Co, expected));
  CHECK(numerical_rank(Co) == 3);

  SECTION("two inputs: blocks [B, AB, A^2 B], n x (n m)") {
    Eigen::Matrix<double, 3, 2> B2;
    B2 << 0.0, 1.0, 0.0, 0.0, 1.0, 0.0;  // e3 and e1
    const MatrixXd Co2 = tiltctl::controllability_matrix(A, B2);
    REQUIRE(Co2.rows() == 3);
    REQUIRE(Co2.cols() == 6);
    CHECK(equal(Co2.middleCols(0, 2), MatrixXd(B2)));
    CHECK(equal(Co2.middleCols(2, 2), MatrixXd(A * B2)));
    CHECK(equal(Co2.middleCols(4, 2), MatrixXd(A * A * B2)));
    CHECK(equal(Co2.col(0), expected.col(0)));  // e3 column: as above
    CHECK(equal(Co2.col(2), expected.col(1)));
    CHECK(equal(Co2.col(4), expected.col(2)));
    CHECK(Co2(0, 5) == a * a);  // A^2 e1 = a^2 e1
  }
  SECTION("no inputs: n x 0") {
    const MatrixXd Co0 = controllability_matrix(A, MatrixXd(3, 0));
    CHECK(Co0.rows() == 3);
    CHECK(Co0.cols() == 0);
    CHECK(numerical_rank(Co0) == 0);
  }
}

TEST_CASE("observability_matrix of a known chain", "[core][controllability]") {
  // C = e1':  [C; CA; CA^2] = [1 0 0; a 1 0; a^2 a+b 1].
  const double a = 2.0, b = 3.0, c = 5.0;
  MatrixXd A(3, 3);
  A << a, 1.0, 0.0, 0.0, b, 1.0, 0.0, 0.0, c;
  MatrixXd C(1, 3);
  C << 1.0, 0.0, 0.0;
  const MatrixXd Ob = observability_matrix(A, C);
  REQUIRE(Ob.rows() == 3);
  REQUIRE(Ob.cols() == 3);
  Eigen::Matrix3d expected;
  expected << 1.0, 0.0, 0.0, a, 1.0, 0.0, a * a, a + b, 1.0;
  CHECK(equal(Ob, expected));

  SECTION("two outputs: blocks [C; CA; CA^2], (n p) x n") {
    MatrixXd C2(2, 3);
    C2 << 1.0, 0.0, 0.0, 0.0, 0.0, 1.0;
    const MatrixXd Ob2 = observability_matrix(A, C2);
    REQUIRE(Ob2.rows() == 6);
    REQUIRE(Ob2.cols() == 3);
    CHECK(equal(Ob2.middleRows(0, 2), C2));
    CHECK(equal(Ob2.middleRows(2, 2), C2 * A));
    CHECK(equal(Ob2.middleRows(4, 2), C2 * A * A));
    CHECK(equal(Ob2.row(2), expected.row(1)));
    CHECK(equal(Ob2.row(5), Eigen::RowVector3d(0.0, 0.0, c * c)));
  }
}

TEST_CASE("numerical_rank", "[core][controllability]") {
  std::mt19937 gen(11u);
  CHECK(numerical_rank(diag({1.0, 1e-3, 0.0})) == 2);
  CHECK(numerical_rank(MatrixXd::Zero(3, 4)) == 0);
  CHECK(numerical_rank(MatrixXd(0, 3)) == 0);
  CHECK(numerical_rank(MatrixXd::Identity(5, 5)) == 5);
  CHECK(numerical_rank(random_matrix(gen, 4, 6)) == 4);
  CHECK(numerical_rank(random_matrix(gen, 6, 4)) == 4);
  // Products of thin factors: rank 1 and 2.
  CHECK(numerical_rank(MatrixXd(random_matrix(gen, 5, 1) * random_matrix(gen, 1, 7))) == 1);
  CHECK(numerical_rank(MatrixXd(random_matrix(gen, 5, 2) * random_matrix(gen, 2, 7))) == 2);
  // Scale does not matter, the tolerance is relative.
  CHECK(numerical_rank(MatrixXd(1e-200 * diag({1.0, 1e-3, 0.0}))) == 2);
  CHECK(numerical_rank(MatrixXd(1e200 * diag({1.0, 1e-3, 0.0}))) == 2);

  SECTION("the tolerance is relative to sigma_max, default n eps") {
    const MatrixXd D = diag({1.0, 1e-3, 1e-9});
    CHECK(numerical_rank(D) == 3);         // 1e-9 > 3 eps
    CHECK(numerical_rank(D, 1e-6) == 2);   // 1e-9 < 1e-6
    CHECK(numerical_rank(D, 1e-2) == 1);
    CHECK(numerical_rank(D, 0.0) == 3);
    CHECK(numerical_rank(diag({1.0, 1e-16})) == 1);  // below 2 eps
  }
  SECTION("float uses float's epsilon") {
    Eigen::MatrixXf D = Eigen::MatrixXf::Zero(3, 3);
    D.diagonal() << 1.0f, 1e-3f, 1e-9f;
    CHECK(tiltctl::numerical_rank(D) == 2);  // 1e-9 < 3 * 1.2e-7
    CHECK(tiltctl::numerical_rank(D, 1e-12f) == 3);
  }
  SECTION("fixed-size input and an expression") {
    Eigen::Matrix<double, 2, 3> M;
    M << 1.0, 2.0, 3.0, 2.0, 4.0, 6.0;
    CHECK(tiltctl::numerical_rank(M) == 1);
    CHECK(tiltctl::numerical_rank(M.transpose()) == 1);
  }
}

// ---------------------------------------------------------------------------------------------
// Controllability and observability on systems with a known answer

TEST_CASE("is_controllable / is_observable on known systems", "[core][controllability]") {
  SECTION("a chain driven from its end") {
    Eigen::Matrix3d A;
    A << 2.0, 1.0, 0.0, 0.0, 3.0, 1.0, 0.0, 0.0, 5.0;
    CHECK(is_controllable(A, Eigen::Vector3d(0.0, 0.0, 1.0)));
    CHECK_FALSE(is_controllable(A, Eigen::Vector3d(1.0, 0.0, 0.0)));  // moves x1 only
    CHECK(is_observable(A, Eigen::RowVector3d(1.0, 0.0, 0.0)));
    CHECK_FALSE(is_observable(A, Eigen::RowVector3d(0.0, 0.0, 1.0)));  // sees x3 only
  }
  SECTION("distinct eigenvalues: every mode must be reached") {
    const MatrixXd A = diag({1.0, 2.0});
    CHECK(is_controllable(A, Eigen::Vector2d(1.0, 1.0)));
    CHECK_FALSE(is_controllable(A, Eigen::Vector2d(1.0, 0.0)));
    CHECK_FALSE(is_controllable(A, Eigen::Vector2d(0.0, 1.0)));
    CHECK(is_observable(A, Eigen::RowVector2d(1.0, 1.0)));
    CHECK_FALSE(is_observable(A, Eigen::RowVector2d(0.0, 1.0)));
    // Empty B: nothing moves.
    CHECK_FALSE(is_controllable(A, MatrixXd(2, 0)));
    CHECK_FALSE(is_controllable(A, MatrixXd::Zero(2, 1)));
  }
  SECTION("a repeated eigenvalue with a single input is never controllable") {
    std::mt19937 gen(3u);
    const MatrixXd A = 0.7 * MatrixXd::Identity(3, 3);
    for (int t = 0; t < 5; ++t) {
      const MatrixXd b = random_matrix(gen, 3, 1);
      CHECK_FALSE(is_controllable(A, b));
      CHECK(numerical_rank(controllability_matrix(A, b)) == 1);
    }
    CHECK(is_controllable(A, MatrixXd::Identity(3, 3)));  // three inputs: yes
    const MatrixXd A2 = diag({0.7, 0.7, 0.2});
    CHECK_FALSE(is_controllable(A2, random_matrix(gen, 3, 1)));
    CHECK(is_controllable(A2, random_matrix(gen, 3, 2)));  // two inputs for the double mode
    // The lost mode is the repeated one, not 0.2 (all modes are unstable in continuous time).
    const MatrixXd b = random_matrix(gen, 3, 1);
    const auto lost = lost_modes(A2, b, TimeDomain::Continuous);
    INFO(describe(lost));
    REQUIRE_FALSE(lost.empty());
    for (const auto& l : lost) CHECK(l.eigenvalue == cd(0.7, 0.0));
    CHECK(stabilizable(A2, b, TimeDomain::Discrete));  // |0.7| < 1
  }
  SECTION("a Jordan block is controlled from its last state only") {
    const double l = 0.9;
    Eigen::Matrix3d J;
    J << l, 1.0, 0.0, 0.0, l, 1.0, 0.0, 0.0, l;
    CHECK(is_controllable(J, Eigen::Vector3d(0.0, 0.0, 1.0)));
    CHECK(numerical_rank(controllability_matrix(J, Eigen::Vector3d(0.0, 0.0, 1.0))) == 3);
    CHECK_FALSE(is_controllable(J, Eigen::Vector3d(1.0, 0.0, 0.0)));
    CHECK_FALSE(is_controllable(J, Eigen::Vector3d(0.0, 1.0, 0.0)));
    CHECK(is_controllable(J, Eigen::Vector3d(-2.0, 0.5, 1.0)));  // any b with b3 != 0
    // Dually observed from its first state only.
    CHECK(is_observable(J, Eigen::RowVector3d(1.0, 0.0, 0.0)));
    CHECK_FALSE(is_observable(J, Eigen::RowVector3d(0.0, 0.0, 1.0)));
    CHECK_FALSE(is_observable(J, Eigen::RowVector3d(0.0, 1.0, 0.0)));
  }
  SECTION("a complex pair") {
    const Eigen::Matrix2d R = complex_block(0.6, 0.7);
    CHECK(is_controllable(R, Eigen::Vector2d(1.0, 0.0)));  // one input suffices for a pair
    CHECK(is_observable(R, Eigen::RowVector2d(0.0, 1.0)));
    MatrixXd A = MatrixXd::Zero(3, 3);
    A(0, 0) = 0.1;
    A.bottomRightCorner(2, 2) = R;
    CHECK_FALSE(is_controllable(A, Eigen::Vector3d(1.0, 0.0, 0.0)));
    CHECK(is_controllable(A, Eigen::Vector3d(1.0, 1.0, 0.0)));
  }
}

TEST_CASE("PBH agrees with the Kalman rank on random and structured systems",
          "[core][controllability]") {
  std::mt19937 gen(2026u);
  for (int t = 0; t < 20; ++t) {
    const Eigen::Index n = 2 + t % 4, m = 1 + t % 2;
    INFO("trial " << t << ", n = " << n << ", m = " << m);
    // Generic: controllable and observable.
    const MatrixXd A = random_matrix(gen, n, n), B = random_matrix(gen, n, m);
    CHECK(is_controllable(A, B));
    CHECK(numerical_rank(controllability_matrix(A, B), 1e-10) == n);
    CHECK(is_observable(A, MatrixXd(B.transpose())));
    // By construction: one uncontrollable mode.
    const auto u = make_uncontrollable(gen, n - 1, m, diag({0.25}));
    CHECK_FALSE(is_controllable(u.A, u.B));
    CHECK(numerical_rank(controllability_matrix(u.A, u.B), 1e-10) == n - 1);
    CHECK_FALSE(is_observable(MatrixXd(u.A.transpose()), MatrixXd(u.B.transpose())));
  }
}

// ---------------------------------------------------------------------------------------------
// Stabilizability and detectability (PBH), discrete and continuous

TEST_CASE("Which uncontrollable modes matter depends on the time domain",
          "[core][controllability]") {
  // A = diag(0.1, lambda), B = e1: lambda cannot be moved.
  struct Case {
    double lambda;
    bool stabilizable_discrete;    // |lambda| < 1
    bool stabilizable_continuous;  // Re lambda < 0
  };
  const Case cases[] = {
      {0.5, true, false},    // stable sampled, unstable continuous
      {-2.0, false, true},   // unstable sampled, stable continuous
      {1.5, false, false},   // unstable in both
      {-0.5, true, true},    // stable in both
      {1.0, false, false},   // on the unit circle: must move (discrete)
      {-1.0, false, true},   // on the unit circle
      {0.0, true, false},    // on the imaginary axis: must move (continuous)
      {0.999, true, false},  // just inside the unit circle
      {-1e-3, true, true},   // just left of the imaginary axis
  };
  for (const Case& c : cases) {
    const MatrixXd A = diag({0.1, c.lambda});
    const Eigen::Vector2d B(1.0, 0.0);
    INFO("lambda = " << c.lambda);
    CHECK_FALSE(is_controllable(A, B));
    CHECK(stabilizable(A, B, TimeDomain::Discrete) == c.stabilizable_discrete);
    CHECK(stabilizable(A, B, TimeDomain::Continuous) == c.stabilizable_continuous);
    for (TimeDomain d : {TimeDomain::Discrete, TimeDomain::Continuous}) {
      const auto lost = lost_modes(A, B, d);
      const bool stab = d == TimeDomain::Discrete ? c.stabilizable_discrete
                                                  : c.stabilizable_continuous;
      INFO(describe(lost));
      if (stab) {
        CHECK(lost.empty());
      } else {
        REQUIRE(lost.size() == 1);
        CHECK(lost[0].eigenvalue == cd(c.lambda, 0.0));  // diagonal A: exact eigenvalue
        CHECK(lost[0].sigma_min <= RankTolerance<double>{}.pbh);
      }
    }
    // Dually: the same mode invisible to C = e1'.
    const Eigen::RowVector2d C(1.0, 0.0);
    CHECK_FALSE(is_observable(A, C));
    CHECK(detectable(A, C, TimeDomain::Discrete) == c.stabilizable_discrete);
    CHECK(detectable(A, C, TimeDomain::Continuous) == c.stabilizable_continuous);
  }
  // And a controllable system is stabilizable whatever its modes.
  const MatrixXd A = diag({3.0, -2.0});
  CHECK(stabilizable(A, Eigen::Vector2d(1.0, 1.0), TimeDomain::Discrete));
  CHECK(stabilizable(A, Eigen::Vector2d(1.0, 1.0), TimeDomain::Continuous));
}

TEST_CASE("Uncontrollable modes of a system in general coordinates are found",
          "[core][controllability]") {
  // (A, B) = T [A11 A12; 0 A22] T^-1, T [B1; 0] with the uncontrollable A22 known.
  std::mt19937 gen(5150u);
  SECTION("discrete time") {
    const MatrixXd A22 = diag({0.5, 1.5, -1.2, 0.95});
    const std::vector<cd> unstable = {cd(1.5, 0.0), cd(-1.2, 0.0)};
    for (int t = 0; t < 8; ++t) {
      const auto s = make_uncontrollable(gen, 2 + t % 3, 1 + t % 2, A22);
      const auto lost = lost_modes(s.A, s.B, TimeDomain::Discrete);
      INFO("trial " << t << "; " << describe(lost));
      CHECK(same_modes(lost, unstable, 1e-9));
      CHECK_FALSE(stabilizable(s.A, s.B, TimeDomain::Discrete));
      CHECK_FALSE(is_controllable(s.A, s.B));
      // Only the stable ones left uncontrollable: stabilizable.
      const auto st = make_uncontrollable(gen, 2 + t % 3, 1 + t % 2, diag({0.5, -0.95, 0.0}));
      CHECK(stabilizable(st.A, st.B, TimeDomain::Discrete));
      CHECK_FALSE(is_controllable(st.A, st.B));
    }
  }
  SECTION("continuous time") {
    const MatrixXd A22 = diag({-0.5, 0.3, -0.01, 0.0});
    const std::vector<cd> unstable = {cd(0.3, 0.0), cd(0.0, 0.0)};
    for (int t = 0; t < 8; ++t) {
      const auto s = make_uncontrollable(gen, 2 + t % 3, 1 + t % 2, A22);
      const auto lost = lost_modes(s.A, s.B, TimeDomain::Continuous);
      INFO("trial " << t << "; " << describe(lost));
      CHECK(same_modes(lost, unstable, 1e-9));
      CHECK_FALSE(stabilizable(s.A, s.B, TimeDomain::Continuous));
      const auto st = make_uncontrollable(gen, 2 + t % 3, 1 + t % 2, diag({-0.5, -3.0}));
      CHECK(stabilizable(st.A, st.B, TimeDomain::Continuous));
      CHECK_FALSE(is_controllable(st.A, st.B));
    }
  }
}

TEST_CASE("An uncontrollable complex pair is reported once, with Im > 0",
          "[core][controllability]") {
  std::mt19937 gen(8u);
  SECTION("discrete, outside the unit circle") {
    MatrixXd A22 = complex_block(0.9, 0.7);  // |lambda| = 1.14
    const auto s = make_uncontrollable(gen, 3, 1, A22);
    const auto lost = lost_modes(s.A, s.B, TimeDomain::Discrete);
    INFO(describe(lost));
    REQUIRE(lost.size() == 1);
    CHECK(std::abs(lost[0].eigenvalue - cd(0.9, 0.7)) <= 1e-9);
    CHECK_FALSE(stabilizable(s.A, s.B, TimeDomain::Discrete));
    // ... but stable in continuous time? No: Re = 0.9 >= 0.
    CHECK_FALSE(stabilizable(s.A, s.B, TimeDomain::Continuous));
  }
  SECTION("discrete, inside the unit circle") {
    const auto s = make_uncontrollable(gen, 3, 1, complex_block(0.6, 0.7));  // |lambda| = 0.92
    CHECK(stabilizable(s.A, s.B, TimeDomain::Discrete));
    CHECK_FALSE(is_controllable(s.A, s.B));
  }
  SECTION("continuous, right and left half plane") {
    const auto r = make_uncontrollable(gen, 2, 1, complex_block(0.2, 3.0));
    const auto lost = lost_modes(r.A, r.B, TimeDomain::Continuous);
    INFO(describe(lost));
    REQUIRE(lost.size() == 1);
    CHECK(std::abs(lost[0].eigenvalue - cd(0.2, 3.0)) <= 1e-9);
    const auto l = make_uncontrollable(gen, 2, 1, complex_block(-0.2, 3.0));
    CHECK(stabilizable(l.A, l.B, TimeDomain::Continuous));
    CHECK_FALSE(stabilizable(l.A, l.B, TimeDomain::Discrete));  // |lambda| = 3.01
  }
  SECTION("an undamped pair sits on the imaginary axis: not stabilizable") {
    const auto s = make_uncontrollable(gen, 2, 1, complex_block(0.0, 2.0));
    const auto lost = lost_modes(s.A, s.B, TimeDomain::Continuous);
    REQUIRE(lost.size() == 1);
    CHECK(std::abs(lost[0].eigenvalue - cd(0.0, 2.0)) <= 1e-9);
  }
}

TEST_CASE("Tiny but nonzero B (a 50 Hz model) is still controllable", "[core][controllability]") {
  // x = [p, v, theta, omega]: p' = v, v' = g theta, theta' = omega, omega' = k u with a small
  // input gain; sampled at 50 Hz, Bd = [3e-14 .. 1e-6].
  MatrixXd Ac = MatrixXd::Zero(4, 4);
  Ac(0, 1) = 1.0;
  Ac(1, 2) = 9.81;
  Ac(2, 3) = 1.0;
  MatrixXd Bc = MatrixXd::Zero(4, 1);
  Bc(3, 0) = 5e-5;
  const auto d = tiltctl::c2d_zoh(Ac, Bc, 0.02);
  REQUIRE(d.ok());
  const MatrixXd& Ad = d.value().A;
  const MatrixXd& Bd = d.value().B;
  REQUIRE(Bd.cwiseAbs().maxCoeff() < 2e-6);
  CHECK(is_controllable(Ad, Bd));
  CHECK(stabilizable(Ad, Bd, TimeDomain::Discrete));  // four modes at lambda = 1
  CHECK(is_controllable(Ac, Bc));
  CHECK(stabilizable(Ac, Bc, TimeDomain::Continuous));
  // Observable from the position alone.
  const MatrixXd C = MatrixXd::Identity(1, 4);
  CHECK(is_observable(Ad, C));
  CHECK(detectable(Ad, C, TimeDomain::Discrete));
  // Drop the coupling theta -> v: p, v are then out of reach, and at lambda = 1.
  MatrixXd Ac2 = Ac;
  Ac2(1, 2) = 0.0;
  const auto d2 = tiltctl::c2d_zoh(Ac2, Bc, 0.02);
  REQUIRE(d2.ok());
  CHECK_FALSE(stabilizable(d2.value().A, d2.value().B, TimeDomain::Discrete));

  SECTION("random systems with B scaled down to 1e-6 and 1e-9") {
    std::mt19937 gen(50u);
    for (int t = 0; t < 10; ++t) {
      const MatrixXd A = MatrixXd::Identity(4, 4) + 0.02 * random_matrix(gen, 4, 4);
      const MatrixXd B = random_matrix(gen, 4, 2);
      INFO("trial " << t);
      CHECK(is_controllable(A, MatrixXd(1e-6 * B)));
      CHECK(is_controllable(A, MatrixXd(1e-9 * B)));
      CHECK(stabilizable(A, MatrixXd(1e-9 * B), TimeDomain::Discrete));
    }
  }
}

TEST_CASE("The PBH result does not depend on the scaling of B's columns",
          "[core][controllability]") {
  std::mt19937 gen(77u);
  const double scales[][3] = {{1.0, 1.0, 1.0}, {1e-9, 1.0, 1e6}, {1e6, 1e-12, 3.0},
                              {-1e-6, 2.0, -1e-3}};
  for (int t = 0; t < 6; ++t) {
    const MatrixXd A22 = t % 2 == 0 ? diag({1.2, 0.4}) : MatrixXd(complex_block(0.2, 1.1));
    const auto s = make_uncontrollable(gen, 3, 3, A22);
    const MatrixXd Bc = random_matrix(gen, 5, 3);  // a controllable alternative
    const auto ref = lost_modes(s.A, s.B, TimeDomain::Discrete);
    const auto ref_all = lost_modes(s.A, s.B, TimeDomain::Continuous);
    REQUIRE_FALSE(ref.empty());
    for (const auto& sc : scales) {
      const Eigen::Vector3d S(sc[0], sc[1], sc[2]);
      const MatrixXd Bs = s.B * S.asDiagonal();
      INFO("trial " << t << ", scales " << sc[0] << " " << sc[1] << " " << sc[2]);
      const auto lost = lost_modes(s.A, Bs, TimeDomain::Discrete);
      REQUIRE(lost.size() == ref.size());
      for (std::size_t i = 0; i < lost.size(); ++i) {
        CHECK(lost[i].eigenvalue == ref[i].eigenvalue);  // from A alone
        CHECK(std::abs(lost[i].sigma_min - ref[i].sigma_min) <= 1e-12);
      }
      CHECK(lost_modes(s.A, Bs, TimeDomain::Continuous).size() == ref_all.size());
      CHECK(is_controllable(s.A, MatrixXd(Bc * S.asDiagonal())));
      CHECK_FALSE(is_controllable(s.A, Bs));
    }
  }
}

TEST_CASE("Duality: detectable(A, C) == stabilizable(A', C')", "[core][controllability]") {
  std::mt19937 gen(31u);
  const MatrixXd hidden[] = {diag({0.5}), diag({1.5}), diag({-1.0, 0.3}),
                             MatrixXd(complex_block(0.1, 1.2)), diag({-0.2, -3.0})};
  for (int t = 0; t < 10; ++t) {
    // (A', C') uncontrollable  <=>  (A, C) unobservable, with the same modes.
    const auto s = make_uncontrollable(gen, 3, 1 + t % 2, hidden[t % 5]);
    const MatrixXd A = s.A.transpose(), C = s.B.transpose();
    for (TimeDomain d : {TimeDomain::Discrete, TimeDomain::Continuous}) {
      INFO("trial " << t << ", domain " << (d == TimeDomain::Discrete ? "discrete" : "continuous"));
      CHECK(detectable(A, C, d) == stabilizable(s.A, s.B, d));
      const auto und = hidden_modes(A, C, d);
      const auto uns = lost_modes(s.A, s.B, d);
      REQUIRE(und.size() == uns.size());
      for (std::size_t i = 0; i < und.size(); ++i) {
        CHECK(std::abs(und[i].eigenvalue - uns[i].eigenvalue) <= 1e-9);
      }
    }
    CHECK_FALSE(is_observable(A, C));
    // A generic C sees everything.
    const MatrixXd Cg = random_matrix(gen, 1, A.rows());
    CHECK(is_observable(A, Cg));
    CHECK(detectable(A, Cg, TimeDomain::Discrete));
    CHECK(stabilizable(MatrixXd(A.transpose()), MatrixXd(Cg.transpose()),
                          TimeDomain::Discrete));
  }
  // Known by hand: diag(0.5, 2) seen through x1 only hides lambda = 2.
  const MatrixXd A = diag({0.5, 2.0});
  const Eigen::RowVector2d C(1.0, 0.0);
  const auto und = hidden_modes(A, C, TimeDomain::Discrete);
  REQUIRE(und.size() == 1);
  CHECK(und[0].eigenvalue == cd(2.0, 0.0));
  CHECK_FALSE(detectable(A, C, TimeDomain::Discrete));
  CHECK(detectable(A, Eigen::RowVector2d(0.0, 1.0), TimeDomain::Discrete));
}

TEST_CASE("RankTolerance is honoured", "[core][controllability]") {
  const RankTolerance<double> def{};
  CHECK(def.pbh > 0.0);
  CHECK(def.pbh < 1e-6);
  CHECK(def.boundary > 0.0);
  CHECK(def.boundary < 1e-6);
  SECTION("pbh: a weakly controllable mode is lost under a loose tolerance") {
    // One input and two modes 1e-7 apart: weakly controllable whatever the units (a small
    // entry of B alone is only a unit and is balanced away; see test_balance.cpp).
    const MatrixXd A = diag({2.0, 2.0 + 1e-7});
    const Eigen::Vector2d B(1.0, 1.0);
    CHECK(lost_modes(A, B, TimeDomain::Discrete).empty());
    RankTolerance<double> loose;
    loose.pbh = 1e-4;
    const auto lost = lost_modes(A, B, TimeDomain::Discrete, loose);
    REQUIRE(lost.size() == 1);
    CHECK(std::abs(lost[0].eigenvalue - cd(2.0, 0.0)) < 1e-6);
    CHECK(lost[0].sigma_min > def.pbh);
    CHECK(lost[0].sigma_min <= loose.pbh);
    CHECK(hidden_modes(A, Eigen::RowVector2d(1.0, 1.0), TimeDomain::Discrete, loose)
              .size() == 1);
  }
  SECTION("boundary: how close to the unit circle / imaginary axis is 'on' it") {
    const MatrixXd A = diag({0.3, 0.995});
    const Eigen::Vector2d B(1.0, 0.0);
    CHECK(lost_modes(A, B, TimeDomain::Discrete).empty());
    RankTolerance<double> wide;
    wide.boundary = 1e-2;
    const auto lost = lost_modes(A, B, TimeDomain::Discrete, wide);
    REQUIRE(lost.size() == 1);
    CHECK(lost[0].eigenvalue == cd(0.995, 0.0));
    const MatrixXd Ac = diag({0.3, -0.005});
    CHECK(lost_modes(Ac, B, TimeDomain::Continuous).empty());
    CHECK(lost_modes(Ac, B, TimeDomain::Continuous, wide).size() == 1);
  }
}

TEST_CASE("The PBH tests work for float", "[core][controllability]") {
  using Eigen::MatrixXf;
  const RankTolerance<float> tf{};
  CHECK(tf.pbh > static_cast<float>(RankTolerance<double>{}.pbh));
  MatrixXf A(3, 3);
  A << 2.0f, 1.0f, 0.0f, 0.0f, 3.0f, 1.0f, 0.0f, 0.0f, 5.0f;
  MatrixXf e1 = MatrixXf::Zero(3, 1), e3 = MatrixXf::Zero(3, 1);
  e1(0) = 1.0f;
  e3(2) = 1.0f;
  CHECK(tiltctl::is_controllable(A, e3));
  CHECK_FALSE(tiltctl::is_controllable(A, e1));
  CHECK(tiltctl::is_observable(A, MatrixXf(e1.transpose())));
  MatrixXf D = MatrixXf::Zero(2, 2);
  D.diagonal() << 0.5f, 1.5f;
  const MatrixXf b1 = MatrixXf::Identity(2, 1), b2 = MatrixXf::Identity(2, 2).rightCols(1);
  const auto lost = tiltctl::unstabilizable_modes(D, b1, TimeDomain::Discrete);
  STATIC_REQUIRE(std::is_same<std::decay_t<decltype(lost)>, std::vector<LostMode<float>>>::value);
  REQUIRE(lost.size() == 1);
  CHECK(lost[0].eigenvalue == std::complex<float>(1.5f, 0.0f));
  CHECK(tiltctl::is_stabilizable(D, b2, TimeDomain::Discrete));
  CHECK(tiltctl::is_detectable(D, MatrixXf(b2.transpose()), TimeDomain::Discrete));
  CHECK_FALSE(tiltctl::is_detectable(D, MatrixXf(b1.transpose()), TimeDomain::Discrete));
}

TEST_CASE("Fixed-size and expression arguments give the dynamic answers",
          "[core][controllability]") {
  Eigen::Matrix3d A;
  A << 0.9, 1.0, 0.0, 0.0, 1.2, 0.0, 0.0, 0.0, 0.4;
  const Eigen::Vector3d b(0.0, 1.0, 0.0);  // reaches x1, x2 but not x3 (lambda = 0.4)
  CHECK_FALSE(tiltctl::is_controllable(A, b));
  CHECK(tiltctl::is_stabilizable(A, b, TimeDomain::Discrete));
  CHECK_FALSE(tiltctl::is_stabilizable(A, b, TimeDomain::Continuous));
  CHECK(tiltctl::is_observable(A.transpose(), b.transpose()) ==
        tiltctl::is_controllable(A, b));
  CHECK(tiltctl::is_detectable(A.transpose(), b.transpose(), TimeDomain::Discrete));
  const auto lost = tiltctl::unstabilizable_modes(A, b, TimeDomain::Continuous);
  REQUIRE(lost.size() == 1);
  CHECK(lost[0].eigenvalue == cd(0.4, 0.0));
  CHECK(tiltctl::undetectable_modes(A.transpose(), b.transpose(), TimeDomain::Continuous)
            .size() == 1);
  CHECK(equal(tiltctl::observability_matrix(A, b.transpose()),
              observability_matrix(MatrixXd(A), MatrixXd(b.transpose()))));
}

// A defective eigenvalue (a Jordan block) in general coordinates is computed ~sqrt(eps) off,
// and the PBH matrix at each perturbed eigenvalue is ~1e-8 from singular, above the 3.7e-9
// tolerance; the test must also look at the cluster's mean.
TEST_CASE("An uncontrollable Jordan block in general coordinates is found",
          "[core][controllability][jordan]") {
  std::mt19937 gen(1u);
  int missed = 0;
  for (int t = 0; t < 200; ++t) {
    Eigen::Matrix3d J;
    J << 0.9, 1.0, 0.0, 0.0, 0.9, 0.0, 0.0, 0.0, 0.3;
    const Eigen::Matrix3d T = Eigen::Matrix3d::Identity() * 2.0 + random_matrix(gen, 3, 3);
    const Eigen::Matrix3d A = T * J * T.inverse();
    const Eigen::Vector3d b = T * Eigen::Vector3d(1.0, 0.0, 1.0);  // misses the chain's head
    if (is_controllable(A, b)) ++missed;
  }
  CHECK(missed == 0);
}
