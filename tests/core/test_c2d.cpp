// Tests of tiltctl/core/c2d.hpp: zero-order-hold discretisation against a long-double series
// expansion and closed forms, result types for fixed/dynamic inputs, float inputs, and the
// argument checks.

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <type_traits>

#include <catch2/catch.hpp>

#include "tiltctl/core/c2d.hpp"

using tiltctl::c2d_zoh;
using tiltctl::DiscreteModel;
using tiltctl::Result;
using tiltctl::Status;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

using MatrixXl = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;

struct Series {
  MatrixXl Ad, Bd;
};

// Ad = sum_k (A Ts)^k / k!,  Bd = sum_k A^k Ts^(k+1) / (k+1)! B, in long double, summed until
// the terms no longer change the sum.
Series zoh_series(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double Ts) {
  const Eigen::Index n = A.rows();
  const MatrixXl Al = A.cast<long double>();
  const long double h = static_cast<long double>(Ts);
  MatrixXl term = MatrixXl::Identity(n, n);   // (A h)^k / k!
  MatrixXl iterm = MatrixXl::Identity(n, n) * h;  // A^k h^(k+1) / (k+1)!
  MatrixXl Ad = term, Int = iterm;
  for (int k = 1; k < 200; ++k) {
    term = (Al * term) * (h / static_cast<long double>(k));
    iterm = (Al * iterm) * (h / static_cast<long double>(k + 1));
    Ad += term;
    Int += iterm;
    if (term.norm() < 1e-40L && iterm.norm() < 1e-40L) break;
  }
  return {Ad, Int * B.cast<long double>()};
}

// Exact equality as a plain bool (no Eigen printing instantiated by Catch). Helper names
// differ from the other test files: the tests are compiled as unity batches.
bool identical(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
  return x.rows() == y.rows() && x.cols() == y.cols() && x == y;
}

double rel_error(const Eigen::MatrixXd& X, const MatrixXl& ref) {
  const long double den = ref.norm();
  const long double num = (X.cast<long double>() - ref).norm();
  return static_cast<double>(den > 0.0L ? num / den : num);
}

Eigen::MatrixXd random_entries(std::mt19937& gen, Eigen::Index r, Eigen::Index c) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd M(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) M(i, j) = u(gen);
  return M;
}

// k machine epsilons of T, as a double.
template <class T>
double tol_for(double k) {
  return k * static_cast<double>(std::numeric_limits<T>::epsilon());
}

// max_ij |X - Y| / max(1, |Y|_max)
template <class DX, class DY>
double max_rel_diff(const Eigen::MatrixBase<DX>& X, const Eigen::MatrixBase<DY>& Y) {
  const double scale = std::max(1.0, static_cast<double>(Y.cwiseAbs().maxCoeff()));
  return static_cast<double>((X - Y).cwiseAbs().maxCoeff()) / scale;
}

}  // namespace

TEST_CASE("c2d_zoh agrees with the series expansion on random small-norm systems",
          "[core][c2d]") {
  std::mt19937 gen(20261213u);
  std::uniform_int_distribution<int> nd(1, 6), md(1, 3);
  std::uniform_real_distribution<double> normd(0.05, 2.0);
  const double sample_times[] = {1e-3, 0.02, 0.1, 1.0};
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::Index n = nd(gen), m = md(gen);
    const double Ts = sample_times[trial % 4];
    Eigen::MatrixXd A = random_entries(gen, n, n);
    // ||A Ts||_2 in [0.05, 2]: well inside the series' fast-converging range.
    A *= normd(gen) / (A.operatorNorm() * Ts);
    const Eigen::MatrixXd B = random_entries(gen, n, m);
    const auto r = c2d_zoh(A, B, Ts);
    INFO("trial " << trial << ", n = " << n << ", m = " << m << ", Ts = " << Ts);
    REQUIRE(r.ok());
    const Series ref = zoh_series(A, B, Ts);
    REQUIRE(r.value().A.rows() == n);
    REQUIRE(r.value().A.cols() == n);
    REQUIRE(r.value().B.rows() == n);
    REQUIRE(r.value().B.cols() == m);
    CHECK(rel_error(r.value().A, ref.Ad) < 1e-13);
    CHECK(rel_error(r.value().B, ref.Bd) < 1e-13);
    CHECK(r.value().Ts == Ts);
  }
}

TEST_CASE("c2d_zoh obeys the semigroup law on larger-norm systems", "[core][c2d]") {
  // x(2Ts) from two steps of Ts:  Ad(2Ts) = Ad(Ts)^2,  Bd(2Ts) = Ad(Ts) Bd(Ts) + Bd(Ts).
  std::mt19937 gen(7u);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Index n = 2 + trial % 5, m = 1 + trial % 3;
    Eigen::MatrixXd A = random_entries(gen, n, n);
    const double Ts = 0.05;
    A *= 4.0 / (A.operatorNorm() * Ts);  // ||A Ts|| = 4: exercises scaling and squaring
    const Eigen::MatrixXd B = random_entries(gen, n, m);
    const auto one = c2d_zoh(A, B, Ts);
    const auto two = c2d_zoh(A, B, 2.0 * Ts);
    REQUIRE(one.ok());
    REQUIRE(two.ok());
    const Eigen::MatrixXd& Ad = one.value().A;
    const Eigen::MatrixXd& Bd = one.value().B;
    INFO("trial " << trial);
    CHECK((two.value().A - Ad * Ad).norm() <= 1e-12 * two.value().A.norm());
    CHECK((two.value().B - (Ad * Bd + Bd)).norm() <= 1e-12 * two.value().B.norm());
  }
}

TEST_CASE("c2d_zoh: double integrator closed form", "[core][c2d]") {
  Eigen::Matrix2d A;
  A << 0.0, 1.0, 0.0, 0.0;
  const Eigen::Vector2d B(0.0, 1.0);
  for (double Ts : {1e-3, 0.01, 0.02, 0.1, 0.5, 1.0}) {
    const auto r = c2d_zoh(A, B, Ts);
    REQUIRE(r.ok());
    Eigen::Matrix2d Ad;
    Ad << 1.0, Ts, 0.0, 1.0;
    const Eigen::Vector2d Bd(Ts * Ts / 2.0, Ts);
    INFO("Ts = " << Ts);
    CHECK((r.value().A - Ad).cwiseAbs().maxCoeff() <= 1e-15);
    CHECK((r.value().B - Bd).cwiseAbs().maxCoeff() <= 1e-15);
    CHECK(r.value().Ts == Ts);
  }
}

TEMPLATE_TEST_CASE("c2d_zoh: closed forms at the scalar's precision", "[core][c2d]", float,
                   double) {
  using T = TestType;
  using M2 = Eigen::Matrix<T, 2, 2>;
  using V2 = Eigen::Matrix<T, 2, 1>;
  using M1 = Eigen::Matrix<T, 1, 1>;

  SECTION("double integrator") {
    M2 A;
    A << T(0), T(1), T(0), T(0);
    const V2 B(T(0), T(1));
    const T Ts = T(0.02);
    const auto r = c2d_zoh(A, B, Ts);
    REQUIRE(r.ok());
    STATIC_REQUIRE(std::is_same<std::decay_t<decltype(r.value())>, DiscreteModel<T, 2, 1>>::value);
    M2 Ad;
    Ad << T(1), Ts, T(0), T(1);
    const V2 Bd(Ts * Ts / T(2), Ts);
    CHECK(max_rel_diff(r.value().A, Ad) <= tol_for<T>(2));
    CHECK(max_rel_diff(r.value().B / Ts, Bd / Ts) <= tol_for<T>(2));
    CHECK(r.value().Ts == Ts);
  }

  SECTION("first-order lag  xdot = -a x + b u") {
    for (double a : {0.5, 3.0, 40.0}) {
      for (double Ts : {0.001, 0.02, 0.25}) {
        const double b = 2.5;
        M1 A, B;
        A(0, 0) = static_cast<T>(-a);
        B(0, 0) = static_cast<T>(b);
        const auto r = c2d_zoh(A, B, static_cast<T>(Ts));
        REQUIRE(r.ok());
        // The reference from the exact (rounded) inputs the function saw.
        const double ae = -static_cast<double>(A(0, 0)), be = static_cast<double>(B(0, 0));
        const double he = static_cast<double>(static_cast<T>(Ts));
        const double ad = std::exp(-ae * he);
        const double bd = -std::expm1(-ae * he) / ae * be;
        // exp(x) has condition number |x|, and scaling and squaring adds to it: allow
        // 8 eps (1 + a Ts) relative (e^-10 comes out 42 eps off in double).
        const double k = 8.0 * (1.0 + ae * he);
        INFO("a = " << a << ", Ts = " << Ts);
        CHECK(std::abs(static_cast<double>(r.value().A(0, 0)) - ad) <= k * tol_for<T>(1) * ad);
        CHECK(std::abs(static_cast<double>(r.value().B(0, 0)) - bd) <= k * tol_for<T>(1) * bd);
      }
    }
  }

  SECTION("harmonic oscillator (rotation)") {
    const double w = 2.0 * 3.14159265358979323846 * 1.3;
    for (double Ts : {0.001, 0.02, 0.1, 1.0}) {
      M2 A;
      A << T(0), static_cast<T>(w), static_cast<T>(-w), T(0);
      const M2 B = M2::Identity();
      const auto r = c2d_zoh(A, B, static_cast<T>(Ts));
      REQUIRE(r.ok());
      const double we = static_cast<double>(A(0, 1));
      const double th = we * static_cast<double>(static_cast<T>(Ts));
      const double c = std::cos(th), s = std::sin(th);
      const double omc = 2.0 * std::sin(th / 2.0) * std::sin(th / 2.0);  // 1 - cos
      Eigen::Matrix2d Ad, Bd;
      Ad << c, s, -s, c;
      Bd << s / we, omc / we, -omc / we, s / we;
      INFO("Ts = " << Ts << ", theta = " << th);
      const Eigen::Matrix2d rA = r.value().A.template cast<double>();
      const Eigen::Matrix2d rB = r.value().B.template cast<double>();
      const double k = std::is_same<T, float>::value ? 2.0 : 8.0;  // double: <= 2.5 eps seen
      CHECK((rA - Ad).cwiseAbs().maxCoeff() <= k * tol_for<T>(1));
      CHECK((rB - Bd).cwiseAbs().maxCoeff() <= k * tol_for<T>(1) * Bd.cwiseAbs().maxCoeff());
      // Ad is a rotation: orthogonal with determinant one.
      CHECK((rA.transpose() * rA - Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff() <=
            4.0 * k * tol_for<T>(1));
    }
  }
}

TEST_CASE("c2d_zoh: float inputs are computed in double and rounded once", "[core][c2d]") {
  std::mt19937 gen(99u);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Index n = 1 + trial % 5, m = 1 + trial % 2;
    const Eigen::MatrixXf Af = (3.0 * random_entries(gen, n, n)).cast<float>();
    const Eigen::MatrixXf Bf = random_entries(gen, n, m).cast<float>();
    const float Ts = 0.02f;
    const auto rf = c2d_zoh(Af, Bf, Ts);
    const auto rd = c2d_zoh(Af.cast<double>(), Bf.cast<double>(), static_cast<double>(Ts));
    REQUIRE(rf.ok());
    REQUIRE(rd.ok());
    STATIC_REQUIRE(std::is_same<std::decay_t<decltype(rf.value())>, DiscreteModel<float>>::value);
    // Rounding a double result to nearest float is within half an ulp: u = 2^-24.
    const double u = 0.5 * static_cast<double>(std::numeric_limits<float>::epsilon());
    const Eigen::MatrixXd dA = rf.value().A.cast<double>() - rd.value().A;
    const Eigen::MatrixXd dB = rf.value().B.cast<double>() - rd.value().B;
    INFO("trial " << trial);
    CHECK((dA.array().abs() <= u * rd.value().A.array().abs()).all());
    CHECK((dB.array().abs() <= u * rd.value().B.array().abs()).all());
    CHECK(rf.value().Ts == Ts);
  }
}

TEST_CASE("c2d_zoh: fixed-size and dynamic inputs give the same numbers and typed results",
          "[core][c2d]") {
  std::mt19937 gen(4u);
  const Eigen::Matrix4d Af = random_entries(gen, 4, 4);
  const Eigen::Matrix<double, 4, 2> Bf = random_entries(gen, 4, 2);
  const Eigen::MatrixXd Ad = Af, Bd = Bf;
  const double Ts = 0.02;

  const auto ff = c2d_zoh(Af, Bf, Ts);
  const auto dd = c2d_zoh(Ad, Bd, Ts);
  const auto fd = c2d_zoh(Af, Bd, Ts);
  const auto df = c2d_zoh(Ad, Bf, Ts);
  const auto ex = c2d_zoh(2.0 * Af, Bf.leftCols<1>(), Ts / 2.0);  // expressions as arguments

  static_assert(std::is_same<decltype(ff), const Result<DiscreteModel<double, 4, 2>>>::value, "");
  static_assert(std::is_same<decltype(dd), const Result<DiscreteModel<double>>>::value, "");
  static_assert(
      std::is_same<decltype(fd), const Result<DiscreteModel<double, 4, Eigen::Dynamic>>>::value,
      "");
  static_assert(std::is_same<decltype(df), const Result<DiscreteModel<double, 4, 2>>>::value, "");
  static_assert(std::is_same<decltype(ex), const Result<DiscreteModel<double, 4, 1>>>::value, "");
  static_assert(std::is_same<decltype(c2d_zoh(Af.cast<float>(), Bf.cast<float>(), 0.5f)),
                             Result<DiscreteModel<float, 4, 2>>>::value,
                "");

  REQUIRE(ff.ok());
  REQUIRE(dd.ok());
  REQUIRE(fd.ok());
  REQUIRE(df.ok());
  REQUIRE(ex.ok());
  CHECK(identical(ff.value().A, dd.value().A));
  CHECK(identical(ff.value().B, dd.value().B));
  CHECK(identical(fd.value().A, dd.value().A));
  CHECK(identical(fd.value().B, dd.value().B));
  CHECK(identical(df.value().A, dd.value().A));
  CHECK(identical(df.value().B, dd.value().B));
  CHECK(ff.value().Ts == Ts);
  CHECK(dd.value().Ts == Ts);
  // (2A, b1, Ts/2) scales M = [A B; 0 0] Ts to [A b1 Ts; 0 0]... same Ad, half of Bd's column.
  CHECK((ex.value().A - dd.value().A).norm() <= 1e-14 * dd.value().A.norm());
  CHECK((2.0 * ex.value().B - dd.value().B.leftCols(1)).norm() <= 1e-14 * dd.value().B.norm());
  CHECK(ex.value().Ts == Ts / 2.0);
}

TEST_CASE("c2d_zoh: a model without inputs gives exp(A Ts)", "[core][c2d]") {
  Eigen::MatrixXd A(2, 2);
  A << 0.0, 1.0, -1.0, 0.0;
  const Eigen::MatrixXd B(2, 0);
  const auto r = c2d_zoh(A, B, 0.1);
  REQUIRE(r.ok());
  CHECK(r.value().B.rows() == 2);
  CHECK(r.value().B.cols() == 0);
  CHECK(std::abs(r.value().A(0, 0) - std::cos(0.1)) <= 1e-15);
  CHECK(std::abs(r.value().A(0, 1) - std::sin(0.1)) <= 1e-15);
}

TEST_CASE("c2d_zoh rejects bad arguments with a message naming them", "[core][c2d]") {
  Eigen::MatrixXd A(3, 3);
  A << 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, -1.0, -2.0, -3.0;
  Eigen::MatrixXd B(3, 1);
  B << 0.0, 0.0, 1.0;
  const double Ts = 0.02;
  auto expect_invalid = [](const Result<DiscreteModel<double>>& r, const char* what) {
    INFO("message: " << r.message());
    CHECK_FALSE(r.ok());
    CHECK(r.status() == Status::InvalidArgument);
    CHECK_THAT(std::string(r.message()), StartsWith("c2d_zoh: "));
    CHECK_THAT(std::string(r.message()), Contains(what));
  };

  SECTION("non-square A") {
    expect_invalid(c2d_zoh(Eigen::MatrixXd(A.leftCols(2)), B, Ts), "A is 3x2");
  }
  SECTION("B with the wrong number of rows") {
    expect_invalid(c2d_zoh(A, Eigen::MatrixXd(B.topRows(2)), Ts), "B is 2x1 but must be 3x1");
  }
  SECTION("NaN in A") {
    A(1, 2) = std::numeric_limits<double>::quiet_NaN();
    expect_invalid(c2d_zoh(A, B, Ts), "A(1,2) is NaN");
  }
  SECTION("inf in B") {
    B(2, 0) = -std::numeric_limits<double>::infinity();
    expect_invalid(c2d_zoh(A, B, Ts), "B(2,0) is inf");
  }
  SECTION("Ts = 0") { expect_invalid(c2d_zoh(A, B, 0.0), "Ts = 0 s"); }
  SECTION("Ts < 0") { expect_invalid(c2d_zoh(A, B, -0.02), "Ts = -0.02 s"); }
  SECTION("Ts = NaN") {
    expect_invalid(c2d_zoh(A, B, std::numeric_limits<double>::quiet_NaN()), "Ts = ");
  }
  SECTION("Ts = inf") {
    expect_invalid(c2d_zoh(A, B, std::numeric_limits<double>::infinity()), "Ts = ");
  }
}

TEST_CASE("c2d_zoh: fixed-size and float inputs report the same errors", "[core][c2d]") {
  Eigen::Matrix2d A = Eigen::Matrix2d::Identity();
  A(0, 1) = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector2d B(0.0, 1.0);
  const auto r = c2d_zoh(A, B, 0.02);
  CHECK(r.status() == Status::InvalidArgument);
  CHECK_THAT(std::string(r.message()), StartsWith("c2d_zoh: A(0,1) is NaN"));

  const Eigen::Matrix2f Af = Eigen::Matrix2f::Identity();
  const auto f = c2d_zoh(Af, B.cast<float>(), -1.0f);
  CHECK(f.status() == Status::InvalidArgument);
  CHECK_THAT(std::string(f.message()), Contains("Ts = -1 s"));

  // Mismatched fixed sizes get through the type system and are refused at run time.
  const Eigen::Vector3d B3(0.0, 0.0, 1.0);
  const auto m = c2d_zoh(Eigen::Matrix2d::Identity(), B3, 0.02);
  CHECK(m.status() == Status::InvalidArgument);
  CHECK_THAT(std::string(m.message()), Contains("B is 3x1 but must be 2x1"));
}

TEST_CASE("c2d_zoh reports an overflowing exponential as NotConverged", "[core][c2d]") {
  Eigen::MatrixXd A(1, 1), B(1, 1);
  A << 1000.0;
  B << 1.0;
  const auto r = c2d_zoh(A, B, 1.0);  // e^1000 overflows a double
  CHECK_FALSE(r.ok());
  CHECK(r.status() == Status::NotConverged);
  CHECK_THAT(std::string(r.message()), StartsWith("c2d_zoh: "));
}
