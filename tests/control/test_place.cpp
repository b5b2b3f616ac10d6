// Tests of tiltctl/control/place.hpp: robust MIMO pole placement, Ackermann, observer duality.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <type_traits>

#include <Eigen/Dense>

#include "tiltctl/control/place.hpp"

namespace {

using cd = std::complex<double>;

// Reproducible across standard libraries: std::mt19937's output is specified, the
// distributions are not, so uniform and normal numbers are made here from the raw output.
class Rng {
 public:
  explicit Rng(std::uint32_t seed) : gen_(seed) {}
  double uniform() { return (static_cast<double>(gen_()) + 0.5) / 4294967296.0; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double normal() {  // Box-Muller
    const double u1 = uniform();
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  Eigen::MatrixXd normal(Eigen::Index r, Eigen::Index c) {
    Eigen::MatrixXd M(r, c);
    for (Eigen::Index j = 0; j < c; ++j) {
      for (Eigen::Index i = 0; i < r; ++i) M(i, j) = normal();
    }
    return M;
  }

 private:
  std::mt19937 gen_;
};

// n poles, real or in conjugate pairs: inside the unit disk (discrete) or in the open left
// half plane (continuous).
Eigen::VectorXcd random_poles(Rng& rng, Eigen::Index n, bool discrete) {
  Eigen::VectorXcd p(n);
  Eigen::Index k = 0;
  while (k < n) {
    const bool pair = k + 1 < n && rng.uniform() < 0.5;
    if (discrete) {
      const double r = rng.uniform(0.05, 0.9);
      const double th = rng.uniform(0.05, 3.1);
      if (pair) {
        p(k) = std::polar(r, th);
        p(k + 1) = std::conj(p(k));
        k += 2;
      } else {
        p(k++) = rng.uniform(-0.9, 0.9);
      }
    } else {
      const double re = rng.uniform(-5.0, -0.1);
      if (pair) {
        p(k) = cd(re, rng.uniform(0.1, 5.0));
        p(k + 1) = std::conj(p(k));
        k += 2;
      } else {
        p(k++) = re;
      }
    }
  }
  return p;
}

// Worst relative mismatch of eig(M) against the requested poles, optimally matched. The
// eigenvalues are computed here, independently of the library's own verification.
template <class Scalar>
double pole_error(const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& M,
                  const Eigen::VectorXcd& wanted) {
  const Eigen::MatrixXd Md = M.template cast<double>();
  Eigen::EigenSolver<Eigen::MatrixXd> es(Md, false);
  REQUIRE(es.info() == Eigen::Success);
  return tiltctl::detail::place_matched_pole_error<double>(es.eigenvalues(), wanted);
}

bool contains(const char* message, const std::string& what) {
  return std::string(message).find(what) != std::string::npos;
}

// The example of Kautsky, Nichols & Van Dooren (1985), also the example of scipy's
// place_poles documentation.
Eigen::Matrix4d knv_A() {
  Eigen::Matrix4d A;
  A << 1.380, -0.2077, 6.715, -5.676,  //
      -0.5814, -4.290, 0, 0.6750,      //
      1.067, 4.273, -6.654, 5.893,     //
      0.0480, 4.273, 1.343, -2.104;
  return A;
}
Eigen::Matrix<double, 4, 2> knv_B() {
  Eigen::Matrix<double, 4, 2> B;
  B << 0, 5.679,     //
      1.136, 1.136,  //
      0, 0,          //
      -3.146, 0;
  return B;
}

}  // namespace

TEST_CASE("place: bottleneck matching of pole sets", "[control][place]") {
  Eigen::VectorXcd computed(2), requested(2);
  // Nearest-first matching pairs 0.95 with 1.0 (0.05) and leaves 1.0 against 0.1 (0.9); the
  // bottleneck optimum pairs 0.95 with 0.1 (0.85) and 1.0 with 1.0 (0): worst error 0.85.
  computed << 0.95, 1.0;
  requested << 1.0, 0.1;
  CHECK(tiltctl::detail::place_matched_pole_error<double>(computed, requested) ==
        Approx(0.85).margin(1e-15));
  Eigen::VectorXcd c3(3), r3(3);
  c3 << cd(-1, 2), cd(-1, -2), 3.0;
  r3 << 3.0, cd(-1, -2), cd(-1, 2.1);
  CHECK(tiltctl::detail::place_matched_pole_error<double>(c3, r3) ==
        Approx(0.1 / std::abs(cd(-1, 2.1))).epsilon(1e-12));
}

TEST_CASE("place: textbook single-input example (Ogata)", "[control][place]") {
  // K. Ogata, Modern Control Engineering, example "pole placement, controllable canonical
  // form": poles -2 +- 4j, -10 give the published K = [199 55 8] (exact integers:
  // (s^2 + 4s + 20)(s + 10) = s^3 + 14 s^2 + 60 s + 200 against s^3 + 6 s^2 + 5 s + 1).
  Eigen::Matrix3d A;
  A << 0, 1, 0, 0, 0, 1, -1, -5, -6;
  const Eigen::Vector3d b(0, 0, 1);
  Eigen::Vector3cd p;
  p << cd(-2, 4), cd(-2, -4), -10.0;
  const Eigen::RowVector3d K_published(199, 55, 8);

  const auto K = tiltctl::place(A, b, p);
  REQUIRE(K.ok());
  static_assert(std::is_same<std::decay_t<decltype(K.value())>, Eigen::Matrix<double, 1, 3>>::value,
                "fixed-size in, fixed-size out");
  CHECK((K.value() - K_published).cwiseAbs().maxCoeff() < 1e-11);

  const auto Ka = tiltctl::place_ackermann(A, b, p);
  REQUIRE(Ka.ok());
  CHECK((Ka.value() - K_published).cwiseAbs().maxCoeff() < 1e-11);
}

TEST_CASE("place: KNV/scipy 4x4 example, converged Tits-Yang optimum", "[control][place]") {
  const Eigen::Matrix4d A = knv_A();
  const Eigen::Matrix<double, 4, 2> B = knv_B();
  Eigen::Vector4cd p;
  p << -0.2, -0.5, -5.0566, -8.6659;
  // Reference produced with Debian's python3-scipy 1.10.1:
  //   scipy.signal.place_poles(A, B, P, method='YT', rtol=1e-15, maxiter=100000)
  //   -> gain_matrix, and numpy.linalg.cond(result.X). (Its default rtol = 1e-3 stops earlier;
  //   the maximiser of |det X| is what both implementations converge to.)
  Eigen::Matrix<double, 2, 4> K_ref;
  K_ref << 0.1178009118119763, -0.9430494584675192, 0.16992412283211814, -0.09919751745159366,
      0.4929123745875446, 0.6289431510860236, 0.5094509681150899, -0.35297165790923285;
  const double cond_ref = 2.5274682051228954;

  tiltctl::PlaceDiagnostics<double> diag;
  tiltctl::PlaceSettings<double> settings;
  settings.diagnostics = &diag;
  settings.tolerance = 1e-14;
  settings.max_iterations = 1000;
  const auto K = tiltctl::place(A, B, p, settings);
  REQUIRE(K.ok());
  static_assert(std::is_same<std::decay_t<decltype(K.value())>, Eigen::Matrix<double, 2, 4>>::value,
                "fixed-size in, fixed-size out");
  CHECK((K.value() - K_ref).cwiseAbs().maxCoeff() < 1e-6);
  CHECK(diag.condition_number == Approx(cond_ref).epsilon(1e-7));
  CHECK(diag.converged);
  CHECK(diag.max_pole_error < 1e-13);
  const Eigen::MatrixXd Acl = A - B * K.value();
  CHECK(pole_error<double>(Acl, p) < 1e-13);

  // Default settings land on the same optimum to engineering accuracy.
  const auto K_default = tiltctl::place(A, B, p);
  REQUIRE(K_default.ok());
  CHECK((K_default.value() - K_ref).cwiseAbs().maxCoeff() < 1e-4);

  // The iteration improves on the starting eigenvectors.
  tiltctl::PlaceDiagnostics<double> diag0;
  tiltctl::PlaceSettings<double> no_iterations;
  no_iterations.max_iterations = 0;
  no_iterations.diagnostics = &diag0;
  REQUIRE(tiltctl::place(A, B, p, no_iterations).ok());
  CHECK(diag0.condition_number > diag.condition_number);
  CHECK_FALSE(diag0.converged);
}

TEST_CASE("place: KNV 4x4 example with a complex pair", "[control][place]") {
  const Eigen::MatrixXd A = knv_A();  // dynamic in, dynamic out
  const Eigen::MatrixXd B = knv_B();
  Eigen::VectorXcd p(4);
  p << cd(-1, 2), cd(-1, -2), -3.0, -4.0;
  // Reference: scipy 1.10.1, place_poles(A, B, P, method='YT', rtol=1e-15, maxiter=100000).
  Eigen::Matrix<double, 2, 4> K_ref;
  K_ref << -0.0827226834874654, -0.7195089402138819, -1.1046518900755984, 0.80234812028059,
      0.24883470524921117, -0.651041328014582, 1.476860687133955, -1.5337741427711775;
  const double cond_ref = 5.675867292133301;

  tiltctl::PlaceDiagnostics<double> diag;
  tiltctl::PlaceSettings<double> settings;
  settings.diagnostics = &diag;
  settings.tolerance = 1e-14;
  settings.max_iterations = 1000;
  const auto K = tiltctl::place(A, B, p, settings);
  REQUIRE(K.ok());
  static_assert(std::is_same<std::decay_t<decltype(K.value())>, Eigen::MatrixXd>::value,
                "dynamic in, dynamic out");
  REQUIRE(K.value().rows() == 2);
  REQUIRE(K.value().cols() == 4);
  CHECK((K.value() - K_ref).cwiseAbs().maxCoeff() < 1e-6);
  CHECK(diag.condition_number == Approx(cond_ref).epsilon(1e-7));
  CHECK(pole_error<double>(A - B * K.value(), p) < 1e-13);
}

TEST_CASE("place: random MIMO systems to 1e-8", "[control][place]") {
  Rng rng(20261213u);
  double worst = 0.0;
  int cases = 0;
  for (Eigen::Index n = 2; n <= 10; ++n) {
    for (Eigen::Index m = 2; m <= std::min<Eigen::Index>(4, n); ++m) {
      for (int trial = 0; trial < 12; ++trial) {
        const bool discrete = trial % 2 == 0;
        const Eigen::MatrixXd A = rng.normal(n, n);
        const Eigen::MatrixXd B = rng.normal(n, m);
        const Eigen::VectorXcd p = random_poles(rng, n, discrete);
        tiltctl::PlaceDiagnostics<double> diag;
        tiltctl::PlaceSettings<double> settings;
        settings.diagnostics = &diag;
        const auto K = tiltctl::place(A, B, p, settings);
        INFO("n = " << n << ", m = " << m << ", trial " << trial << ": " << K.message());
        REQUIRE(K.ok());
        const double err = pole_error<double>(A - B * K.value(), p);
        CHECK(err < 1e-8);
        CHECK(diag.max_pole_error < 1e-8);
        CHECK(diag.condition_number >= 1.0);
        CHECK(diag.iterations <= settings.max_iterations);
        worst = std::max(worst, err);
        ++cases;
      }
    }
  }
  CHECK(cases == 12 * 24);  // (n, m) combinations: 1 + 2 + 7 * 3
  CHECK(worst < 1e-8);
}

TEST_CASE("place: random single-input systems, and Ackermann agrees", "[control][place]") {
  // Single input leaves no freedom: X is fixed and for random systems often very ill
  // conditioned (cond(X) up to 1e9 for n = 10), so the achievable accuracy is about
  // cond(X) * eps * ||B K||. Where cond(X) <= 1e5 we demand 1e-8; beyond, place must either
  // succeed within its verification tolerance or say NotConverged.
  Rng rng(4242u);
  int ok_count = 0;
  int total = 0;
  for (Eigen::Index n = 2; n <= 10; ++n) {
    for (int trial = 0; trial < 10; ++trial) {
      const Eigen::MatrixXd A = rng.normal(n, n);
      const Eigen::MatrixXd b = rng.normal(n, 1);
      const Eigen::VectorXcd p = random_poles(rng, n, trial % 2 == 0);
      tiltctl::PlaceDiagnostics<double> diag;
      tiltctl::PlaceSettings<double> settings;
      settings.diagnostics = &diag;
      const auto K = tiltctl::place(A, b, p, settings);
      ++total;
      INFO("n = " << n << ", trial " << trial << ": " << K.message());
      if (!K.ok()) {
        CHECK(K.status() == tiltctl::Status::NotConverged);
        CHECK(contains(K.message(), "misses the requested pole"));
        continue;
      }
      ++ok_count;
      CHECK(diag.iterations == 0);
      const double err = pole_error<double>(A - b * K.value(), p);
      if (diag.condition_number <= 1e5) CHECK(err < 1e-8);
      CHECK(err < settings.verify_tolerance);
      if (n <= 6 && diag.condition_number <= 1e4) {
        const auto Ka = tiltctl::place_ackermann(A, b, p);
        REQUIRE(Ka.ok());
        const double scale = std::max(1.0, K.value().cwiseAbs().maxCoeff());
        CHECK((Ka.value() - K.value()).cwiseAbs().maxCoeff() < 1e-7 * scale);
      }
    }
  }
  CHECK(ok_count >= (9 * total) / 10);
}

TEST_CASE("place: repeated poles up to rank(B), and m = n", "[control][place]") {
  Rng rng(7u);
  {
    const Eigen::MatrixXd A = rng.normal(5, 5);
    const Eigen::MatrixXd B = rng.normal(5, 2);
    Eigen::VectorXcd p(5);
    p << -1.0, -1.0, cd(-0.5, 1.0), cd(-0.5, -1.0), -2.0;
    const auto K = tiltctl::place(A, B, p);
    REQUIRE(K.ok());
    CHECK(pole_error<double>(A - B * K.value(), p) < 1e-8);
  }
  {
    const Eigen::MatrixXd A = rng.normal(6, 6);
    const Eigen::MatrixXd B = rng.normal(6, 2);
    Eigen::VectorXcd p(6);
    p << cd(0.3, 0.4), cd(0.3, -0.4), cd(0.3, 0.4), cd(0.3, -0.4), 0.5, 0.5;
    const auto K = tiltctl::place(A, B, p);
    REQUIRE(K.ok());
    CHECK(pole_error<double>(A - B * K.value(), p) < 1e-8);
  }
  {
    // B square and invertible: every eigenvector is free; X ends (numerically) unitary.
    const Eigen::MatrixXd A = rng.normal(3, 3);
    const Eigen::MatrixXd B = rng.normal(3, 3);
    Eigen::VectorXcd p(3);
    p << cd(-1, 1), -2.0, cd(-1, -1);  // the pair need not be adjacent
    tiltctl::PlaceDiagnostics<double> diag;
    tiltctl::PlaceSettings<double> settings;
    settings.diagnostics = &diag;
    const auto K = tiltctl::place(A, B, p, settings);
    REQUIRE(K.ok());
    CHECK(pole_error<double>(A - B * K.value(), p) < 1e-12);
    CHECK(diag.condition_number == Approx(1.0).epsilon(1e-6));
  }
  {
    // Real-valued and row-vector pole arguments are accepted too.
    const Eigen::Matrix3d A = rng.normal(3, 3);
    const Eigen::Matrix<double, 3, 2> B = rng.normal(3, 2);
    const Eigen::RowVector3d p(-1.0, -2.0, -3.0);
    const auto K = tiltctl::place(A, B, p);
    REQUIRE(K.ok());
    Eigen::VectorXcd pc = p.transpose().cast<cd>();
    CHECK(pole_error<double>(A - B * K.value(), pc) < 1e-10);
  }
  {
    // Ackermann handles a pole repeated n times (a Jordan block), which place refuses.
    Eigen::Matrix3d A;
    A << 0, 1, 0, 0, 0, 1, 2, -1, 3;
    const Eigen::Vector3d b(0, 0, 1);
    const Eigen::Vector3cd p(-1.0, -1.0, -1.0);
    const auto Ka = tiltctl::place_ackermann(A, b, p);
    REQUIRE(Ka.ok());
    // (s + 1)^3 = s^3 + 3 s^2 + 3 s + 1; open loop s^3 - 3 s^2 + s - 2: K = [3, 2, 6].
    CHECK((Ka.value() - Eigen::RowVector3d(3, 2, 6)).cwiseAbs().maxCoeff() < 1e-12);
  }
  {
    // No states: an empty gain.
    const Eigen::MatrixXd A(0, 0);
    const Eigen::MatrixXd B(0, 2);
    const Eigen::VectorXcd p(0);
    const auto K = tiltctl::place(A, B, p);
    REQUIRE(K.ok());
    CHECK(K.value().rows() == 2);
    CHECK(K.value().cols() == 0);
  }
}

TEST_CASE("observer_gain_by_place: duality", "[control][place]") {
  Rng rng(99u);
  for (Eigen::Index n = 3; n <= 8; ++n) {
    const Eigen::MatrixXd A = rng.normal(n, n);
    const Eigen::MatrixXd C = rng.normal(2, n);
    const Eigen::VectorXcd p = random_poles(rng, n, true);
    const auto L = tiltctl::observer_gain_by_place(A, C, p);
    INFO("n = " << n << ": " << L.message());
    REQUIRE(L.ok());
    REQUIRE(L.value().rows() == n);
    REQUIRE(L.value().cols() == 2);
    CHECK(pole_error<double>(A - L.value() * C, p) < 1e-8);
    const auto K = tiltctl::place(A.transpose(), C.transpose(), p);
    REQUIRE(K.ok());
    CHECK((L.value() - K.value().transpose()).cwiseAbs().maxCoeff() == 0.0);
  }
  // Fixed sizes: L is Nx x Ny.
  const Eigen::Matrix4d A = knv_A();
  const Eigen::Matrix<double, 2, 4> C = knv_B().transpose();
  const Eigen::Vector4cd p(-0.2, -0.5, -5.0566, -8.6659);
  const auto L = tiltctl::observer_gain_by_place(A, C, p);
  REQUIRE(L.ok());
  static_assert(std::is_same<std::decay_t<decltype(L.value())>, Eigen::Matrix<double, 4, 2>>::value,
                "L is Nx x Ny");
  CHECK(pole_error<double>(A - L.value() * C, p) < 1e-12);
}

TEST_CASE("place: refusals name the argument", "[control][place]") {
  using tiltctl::Status;
  const Eigen::Matrix4d A = knv_A();
  const Eigen::Matrix<double, 4, 2> B = knv_B();
  const Eigen::Vector4cd p(-1.0, -2.0, -3.0, -4.0);

  SECTION("A not square") {
    const auto K = tiltctl::place(Eigen::MatrixXd::Ones(3, 4), Eigen::MatrixXd::Ones(3, 1),
                                  Eigen::VectorXcd::Ones(3));
    CHECK(K.status() == Status::InvalidArgument);
    CHECK(contains(K.message(), "A is 3x4"));
    CHECK(contains(K.message(), "square"));
  }
  SECTION("B rows") {
    const auto K = tiltctl::place(A, Eigen::MatrixXd::Ones(3, 2), p);
    CHECK(K.status() == Status::InvalidArgument);
    CHECK(contains(K.message(), "B has 3 rows"));
  }
  SECTION("number of poles") {
    const auto K = tiltctl::place(A, B, Eigen::Vector3cd(-1.0, -2.0, -3.0));
    CHECK(K.status() == Status::InvalidArgument);
    CHECK(contains(K.message(), "poles has 3 entries"));
  }
  SECTION("poles not a vector") {
    const auto K = tiltctl::place(A, B, Eigen::Matrix2cd::Identity());
    CHECK(K.status() == Status::InvalidArgument);
    CHECK(contains(K.message(), "poles is 2x2"));
  }
  SECTION("NaN and inf") {
    Eigen::Matrix4d An = A;
    An(1, 2) = std::nan("");
    auto K = tiltctl::place(An, B, p);
    CHECK(K.status() == Status::InvalidArgument);
    CHECK(contains(K.message(), "A(1,2) is NaN"));
    Eigen::Matrix<double, 4, 2> Bi = B;
    Bi(3, 1) = std::numeric_limits<double>::infinity();
    K = tiltctl::place(A, Bi, p);
    CHECK(K.status() == Status::InvalidArgument);
    CHECK(contains(K.message(), "B(3,1) is inf"));
    Eigen::Vector4cd pn = p;
    pn(2) = cd(std::nan(""), 0.0);
    K = tiltctl::place(A, B, pn);
    CHECK(K.status() == Status::InvalidArgument);
    CHECK(contains(K.message(), "poles(2)"));
    CHECK(contains(K.message(), "not finite"));
  }
  SECTION("complex poles without their conjugate") {
    Eigen::Vector4cd pc;
    pc << cd(-1, 1), cd(-1, 1), -3.0, -4.0;
    const auto K = tiltctl::place(A, B, pc);
    CHECK(K.status() == Status::InvalidArgument);
    CHECK(contains(K.message(), "poles(0)"));
    CHECK(contains(K.message(), "conjugate"));
  }
  SECTION("a pole repeated more than rank(B) times") {
    const auto K = tiltctl::place(A, B, Eigen::Vector4cd(-1.0, -1.0, -1.0, -4.0));
    CHECK(K.status() == Status::InvalidArgument);
    CHECK(contains(K.message(), "repeated 3 times"));
    CHECK(contains(K.message(), "rank(B) = 2"));
    const auto k1 = tiltctl::place(A, B.col(0), Eigen::Vector4cd(-1.0, -1.0, -3.0, -4.0));
    CHECK(k1.status() == Status::InvalidArgument);
    CHECK(contains(k1.message(), "place_ackermann"));
  }
  SECTION("B rank deficient") {
    Eigen::Matrix<double, 4, 2> Bd;
    Bd.col(0) = B.col(0);
    Bd.col(1) = 2.0 * B.col(0);
    const auto K = tiltctl::place(A, Bd, p);
    CHECK(K.status() == Status::InvalidArgument);
    CHECK(contains(K.message(), "B (4x2) has rank 1 < 2"));
    const auto K0 = tiltctl::place(A, Eigen::Matrix<double, 4, 2>::Zero(), p);
    CHECK(K0.status() == Status::InvalidArgument);
    CHECK(contains(K0.message(), "rank 0"));
  }
  SECTION("not controllable (PBH) names the eigenvalue") {
    Eigen::Matrix3d Au;
    Au << 0.5, 1.0, 0.0, 0.0, 0.7, 0.0, 0.0, 0.0, 1.25;
    const Eigen::Vector3d bu(0.0, 1.0, 0.0);  // the mode 1.25 is not reachable
    const auto K = tiltctl::place(Au, bu, Eigen::Vector3cd(0.1, 0.2, 0.3));
    CHECK(K.status() == Status::NotStabilizable);
    CHECK(contains(K.message(), "not controllable"));
    CHECK(contains(K.message(), "eigenvalue 1.25"));
    const auto Ka = tiltctl::place_ackermann(Au, bu, Eigen::Vector3cd(0.1, 0.2, 0.3));
    CHECK(Ka.status() == Status::NotStabilizable);
    CHECK(contains(Ka.message(), "eigenvalue 1.25"));
  }
  SECTION("verification failure reports the mismatch") {
    tiltctl::PlaceSettings<double> settings;
    settings.verify_tolerance = 1e-30;  // unattainable: forces the verification to refuse
    tiltctl::PlaceDiagnostics<double> diag;
    settings.diagnostics = &diag;
    const auto K = tiltctl::place(A, B, p, settings);
    CHECK(K.status() == Status::NotConverged);
    CHECK(contains(K.message(), "misses the requested pole"));
    CHECK(contains(K.message(), "tolerance 1e-30"));
    CHECK(std::isfinite(diag.condition_number));
  }
  SECTION("bad settings") {
    tiltctl::PlaceSettings<double> settings;
    settings.max_iterations = -1;
    const auto K = tiltctl::place(A, B, p, settings);
    CHECK(K.status() == Status::InvalidArgument);
    CHECK(contains(K.message(), "settings"));
  }
  SECTION("Ackermann is single-input only") {
    const auto K = tiltctl::place_ackermann(A, B, p);
    CHECK(K.status() == Status::InvalidArgument);
    CHECK(contains(K.message(), "b is 4x2"));
  }
  SECTION("observer: sizes and observability") {
    auto L = tiltctl::observer_gain_by_place(A, Eigen::MatrixXd::Ones(2, 3), p);
    CHECK(L.status() == Status::InvalidArgument);
    CHECK(contains(L.message(), "C has 3 columns"));
    Eigen::Matrix3d Au;
    Au << 0.5, 0.0, 0.0, 1.0, 0.7, 0.0, 0.0, 0.0, 1.25;
    const Eigen::RowVector3d c(0.0, 1.0, 0.0);  // the mode 1.25 is invisible in y
    const auto L3 = tiltctl::observer_gain_by_place(Au, c, Eigen::Vector3cd(0.1, 0.2, 0.3));
    CHECK(L3.status() == Status::NotDetectable);
    CHECK(contains(L3.message(), "not observable"));
    CHECK(contains(L3.message(), "eigenvalue 1.25"));
    Eigen::Matrix<double, 2, 4> Cd;
    Cd.row(0) = B.col(0).transpose();
    Cd.row(1) = B.col(0).transpose();
    const auto L2 = tiltctl::observer_gain_by_place(A, Cd, p);
    CHECK(L2.status() == Status::InvalidArgument);
    CHECK(contains(L2.message(), "C (2x4) has rank 1 < 2"));
  }
}

TEMPLATE_TEST_CASE("place: float and double", "[control][place]", float, double) {
  using S = TestType;
  using MatX = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  using VecXc = Eigen::Matrix<std::complex<S>, Eigen::Dynamic, 1>;
  // float gains are computed in double and rounded once; the rounding itself moves the poles
  // by about cond(X) * eps_float * ||B K||.
  const double tol = std::is_same<S, float>::value ? 1e-3 : 1e-8;

  // Textbook SISO case, both methods.
  Eigen::Matrix<S, 3, 3> A3;
  A3 << 0, 1, 0, 0, 0, 1, -1, -5, -6;
  const Eigen::Matrix<S, 3, 1> b3(0, 0, 1);
  Eigen::Matrix<std::complex<S>, 3, 1> p3;
  p3 << std::complex<S>(-2, 4), std::complex<S>(-2, -4), std::complex<S>(-10, 0);
  const auto K3 = tiltctl::place(A3, b3, p3);
  REQUIRE(K3.ok());
  const auto K3a = tiltctl::place_ackermann(A3, b3, p3);
  REQUIRE(K3a.ok());
  const Eigen::Matrix<S, 1, 3> K_published(199, 55, 8);
  CHECK((K3.value() - K_published).cwiseAbs().maxCoeff() < S(1e-3));
  CHECK((K3a.value() - K_published).cwiseAbs().maxCoeff() < S(1e-3));

  // The KNV example.
  const Eigen::Matrix<S, 4, 4> A4 = knv_A().cast<S>();
  const Eigen::Matrix<S, 4, 2> B4 = knv_B().cast<S>();
  Eigen::Matrix<std::complex<S>, 4, 1> p4;
  p4 << std::complex<S>(-1, 2), std::complex<S>(-1, -2), std::complex<S>(-3, 0),
      std::complex<S>(-4, 0);
  const auto K4 = tiltctl::place(A4, B4, p4);
  REQUIRE(K4.ok());
  CHECK(pole_error<S>(MatX(A4 - B4 * K4.value()), p4.template cast<cd>()) < tol);

  // Random MIMO systems, n <= 6.
  Rng rng(31337u);
  for (Eigen::Index n = 2; n <= 6; ++n) {
    for (Eigen::Index m = 2; m <= std::min<Eigen::Index>(3, n); ++m) {
      for (int trial = 0; trial < 6; ++trial) {
        const MatX A = rng.normal(n, n).cast<S>();
        const MatX B = rng.normal(n, m).cast<S>();
        const VecXc p = random_poles(rng, n, trial % 2 == 0).cast<std::complex<S>>();
        const auto K = tiltctl::place(A, B, p);
        INFO("n = " << n << ", m = " << m << ", trial " << trial << ": " << K.message());
        REQUIRE(K.ok());
        CHECK(pole_error<S>(MatX(A - B * K.value()), p.template cast<cd>()) < tol);
        const auto L = tiltctl::observer_gain_by_place(MatX(A.transpose()), MatX(B.transpose()), p);
        REQUIRE(L.ok());
        CHECK(pole_error<S>(MatX(A.transpose() - L.value() * B.transpose()),
                            p.template cast<cd>()) < tol);
      }
    }
  }
}

// Not run by default: the accuracy survey quoted in docs/control-place.md. Run it with
//   tiltctl_control_tests "[.accuracy]"
// (or the standalone test binary with the same argument); it reports through WARN.
TEST_CASE("place: accuracy survey", "[.accuracy][control][place]") {
  Rng rng(12345u);
  double worst_mimo = 0.0;
  double worst_m3 = 0.0;
  double worst_siso = 0.0;
  double cond_at_worst_mimo = 0.0;
  int refused_mimo = 0;
  int refused_siso = 0;
  int total_mimo = 0;
  int total_siso = 0;
  for (Eigen::Index n = 2; n <= 10; ++n) {
    for (Eigen::Index m = 1; m <= std::min<Eigen::Index>(4, n); ++m) {
      for (int trial = 0; trial < 50; ++trial) {
        const Eigen::MatrixXd A = rng.normal(n, n);
        const Eigen::MatrixXd B = rng.normal(n, m);
        const Eigen::VectorXcd p = random_poles(rng, n, trial % 2 == 0);
        tiltctl::PlaceDiagnostics<double> diag;
        tiltctl::PlaceSettings<double> settings;
        settings.diagnostics = &diag;
        const auto K = tiltctl::place(A, B, p, settings);
        (m == 1 ? total_siso : total_mimo)++;
        if (!K.ok()) {
          CHECK(K.status() == tiltctl::Status::NotConverged);
          (m == 1 ? refused_siso : refused_mimo)++;
          continue;
        }
        const double err = pole_error<double>(A - B * K.value(), p);
        if (m == 1) {
          worst_siso = std::max(worst_siso, err);
        } else {
          if (err > worst_mimo) cond_at_worst_mimo = diag.condition_number;
          worst_mimo = std::max(worst_mimo, err);
          if (m >= 3) worst_m3 = std::max(worst_m3, err);
        }
      }
    }
  }
  WARN("m >= 2: " << total_mimo << " systems, " << refused_mimo << " refused, worst error "
                  << worst_mimo << " (cond(X) there " << cond_at_worst_mimo << "); m >= 3 worst "
                  << worst_m3);
  WARN("m = 1: " << total_siso << " systems, " << refused_siso << " refused, worst error "
                 << worst_siso);
}
