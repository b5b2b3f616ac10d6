// solve_dare at the edges: a generated set of solvable and unsolvable DAREs under changes of
// units (x = T x', u = Tu u'), each answer checked independently in long double in the
// coordinates the case was built in; the certificate refuses a wrong P; the cross term.

#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <string>

#include <tiltctl/control/dare.hpp>
#include <tiltctl/control/lqr.hpp>

#include "tiltctl_test/json.hpp"

namespace dare_trust {
using Eigen::MatrixXd;
using Eigen::VectorXd;
using MatrixL = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
using tiltctl::Status;

struct Gen {
  std::mt19937 g;
  explicit Gen(unsigned seed) : g(seed) {}
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(g); }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(g); }
  MatrixXd gaussian(Eigen::Index r, Eigen::Index c) {
    std::normal_distribution<double> nd(0.0, 1.0);
    MatrixXd M(r, c);
    for (Eigen::Index j = 0; j < c; ++j)
      for (Eigen::Index i = 0; i < r; ++i) M(i, j) = nd(g);
    return M;
  }
  MatrixXd orthogonal(Eigen::Index n) {
    Eigen::HouseholderQR<MatrixXd> qr(gaussian(n, n));
    return qr.householderQ() * MatrixXd::Identity(n, n);
  }
  MatrixXd with_radius(Eigen::Index n, double rho) {
    MatrixXd A = gaussian(n, n);
    Eigen::EigenSolver<MatrixXd> es(A, false);
    return A * (rho / es.eigenvalues().cwiseAbs().maxCoeff());
  }
  MatrixXd psd(Eigen::Index n, Eigen::Index rank) {
    const MatrixXd F = gaussian(n, rank);
    return F * F.transpose();
  }
  // Units 10^U(-6, 6), or all ones.
  VectorXd units(Eigen::Index n, bool scaled) {
    VectorXd t = VectorXd::Ones(n);
    if (scaled)
      for (Eigen::Index i = 0; i < n; ++i) t(i) = std::pow(10.0, uniform(-6.0, 6.0));
    return t;
  }
};

// A DARE built in well-scaled base coordinates, and what the user sees after x0 = T x',
// u0 = Tu u': A' = T^-1 A T, B' = T^-1 B Tu, Q' = T Q T, R' = Tu R Tu.
struct Case {
  MatrixXd A, B, Q, R;      // base
  VectorXd T, Tu;           // units
  MatrixXd As, Bs, Qs, Rs;  // as the user sees them
  Status expected = Status::Ok;
};

void apply_units(Case& c) {
  const VectorXd Ti = c.T.cwiseInverse();
  c.As = Ti.asDiagonal() * c.A * c.T.asDiagonal();
  c.Bs = Ti.asDiagonal() * c.B * c.Tu.asDiagonal();
  c.Qs = c.T.asDiagonal() * c.Q * c.T.asDiagonal();
  c.Rs = c.Tu.asDiagonal() * c.R * c.Tu.asDiagonal();
}

Case make_case(Gen& g, int k) {
  Case c;
  const int kind = k % 5;
  const Eigen::Index n = (k % 10 == 9) ? g.integer(12, 20) : g.integer(1, 8);
  const Eigen::Index m = g.integer(1, static_cast<int>(std::min<Eigen::Index>(3, n)));
  c.B = g.gaussian(n, m);
  c.R = g.psd(m, m) + 0.1 * MatrixXd::Identity(m, m);
  if (kind <= 2) {  // solvable: random (hence controllable) pair, Q of random rank
    c.A = g.with_radius(n, g.uniform(0.3, 1.6));
    c.Q = g.psd(n, g.integer(1, static_cast<int>(n)));
  } else if (kind == 3) {  // solvable: Q = 0 with unstable A (the issue's n = 20, rho 1.34)
    c.A = g.with_radius(n, g.uniform(1.05, 1.6));
    c.Q = MatrixXd::Zero(n, n);
  } else {
    c.A = g.with_radius(n, g.uniform(0.3, 1.6));
    c.Q = g.psd(n, n);
  }
  c.T = g.units(n, k % 3 != 0);
  c.Tu = g.units(m, k % 3 != 0);
  return c;
}

// Unsolvable by construction: V [A11 A12; 0 A22] V' with A22 unstable and B = V [B1; 0]
// (NotStabilizable), or V [A11 0; A21 A22] V' with A22 on the unit circle and
// Q = V [Q11 0; 0 0] V' (NotDetectable).
Case make_unsolvable(Gen& g, int k) {
  Case c;
  const bool circle = k % 2 == 1;
  const Eigen::Index n2 = (k % 4 < 2) ? 1 : 2;
  const Eigen::Index n1 = g.integer(1, 7), n = n1 + n2;
  const Eigen::Index m = g.integer(1, static_cast<int>(std::min<Eigen::Index>(3, n1)));
  MatrixXd A22(n2, n2);
  if (n2 == 1) {
    A22 << (circle ? (k % 8 < 4 ? 1.0 : -1.0) : g.uniform(1.05, 1.6));
  } else {
    const double th = g.uniform(0.2, 2.5), r = circle ? 1.0 : g.uniform(1.05, 1.4);
    A22 << r * std::cos(th), -r * std::sin(th), r * std::sin(th), r * std::cos(th);
  }
  MatrixXd At = MatrixXd::Zero(n, n), Bt = MatrixXd::Zero(n, m), Qt = MatrixXd::Zero(n, n);
  At.topLeftCorner(n1, n1) = g.with_radius(n1, g.uniform(0.3, 1.5));
  At.bottomRightCorner(n2, n2) = A22;
  if (circle) {
    At.bottomLeftCorner(n2, n1) = g.gaussian(n2, n1);
    Bt = g.gaussian(n, m);
    Qt.topLeftCorner(n1, n1) = g.psd(n1, n1);
    c.expected = Status::NotDetectable;
  } else {
    At.topRightCorner(n1, n2) = g.gaussian(n1, n2);
    Bt.topRows(n1) = g.gaussian(n1, m);
    Qt = g.psd(n, n);
    c.expected = Status::NotStabilizable;
  }
  const MatrixXd V = g.orthogonal(n);
  c.A = V * At * V.transpose();
  c.B = V * Bt;
  c.Q = V * Qt * V.transpose();
  c.Q = (0.5 * (c.Q + c.Q.transpose())).eval();
  c.R = MatrixXd::Identity(m, m);
  c.T = g.units(n, k % 3 != 0);
  c.Tu = g.units(m, k % 3 != 0);
  return c;
}

// Independent check, in long double and base coordinates: P0 = T^-1 P' T^-1, K0 = Tu K' T^-1.
struct Check {
  long double residual, rho, min_eig;
};

Check independent_check(const Case& c, const MatrixXd& Ps, const MatrixXd& Ks) {
  const MatrixL T = c.T.cast<long double>().asDiagonal();
  const MatrixL Tu = c.Tu.cast<long double>().asDiagonal();
  const MatrixL A = c.A.cast<long double>(), B = c.B.cast<long double>();
  const MatrixL Q = c.Q.cast<long double>(), R = c.R.cast<long double>();
  const MatrixL P = T.inverse() * Ps.cast<long double>() * T.inverse();
  const MatrixL K = Tu * Ks.cast<long double>() * T.inverse();
  const MatrixL S = R + B.transpose() * P * B;
  const MatrixL BtPA = B.transpose() * P * A;
  const MatrixL Res = Q + A.transpose() * P * A - BtPA.transpose() * S.llt().solve(BtPA) - P;
  Check out{};
  out.residual = Res.norm() / (P.norm() + Q.norm());
  Eigen::EigenSolver<MatrixL> es(MatrixL(A - B * K), false);
  out.rho = es.eigenvalues().cwiseAbs().maxCoeff();
  Eigen::SelfAdjointEigenSolver<MatrixL> ps(MatrixL(0.5L * (P + P.transpose())),
                                            Eigen::EigenvaluesOnly);
  out.min_eig = ps.eigenvalues().minCoeff() / std::max(1e-300L, P.norm());
  return out;
}
}  // namespace dare_trust

using namespace dare_trust;

TEST_CASE("solve_dare: 375 generated DAREs, badly scaled, no wrong refusal or acceptance",
          "[control][dare][trust]") {
  Gen g(1414u);
  int solvable = 0, unsolvable = 0, scaled = 0;
  long double worst_res = 0, worst_rho = 0;
  for (int k = 0; k < 300; ++k) {
    Case c = make_case(g, k);
    apply_units(c);
    scaled += c.T.maxCoeff() / c.T.minCoeff() > 1e3 ? 1 : 0;
    const auto sol = tiltctl::solve_dare(c.As, c.Bs, c.Qs, c.Rs);
    INFO("case " << k << " n=" << c.A.rows() << " m=" << c.B.cols() << ": " << sol.message());
    REQUIRE(sol.ok());
    const Check chk = independent_check(c, sol.value().P, sol.value().K);
    CHECK(chk.residual < 1e-10L);
    CHECK(chk.rho < 1.0L);
    CHECK(chk.min_eig > -1e-10L);
    worst_res = std::max(worst_res, chk.residual);
    worst_rho = std::max(worst_rho, chk.rho);
    ++solvable;
  }
  for (int k = 0; k < 80; ++k) {
    Case c = make_unsolvable(g, k);
    apply_units(c);
    const auto sol = tiltctl::solve_dare(c.As, c.Bs, c.Qs, c.Rs);
    INFO("unsolvable case " << k << " n=" << c.A.rows() << ": " << sol.message());
    CHECK(sol.status() == c.expected);
    ++unsolvable;
  }
  INFO("worst independent residual " << static_cast<double>(worst_res) << ", rho "
                                     << static_cast<double>(worst_rho));
  CHECK(solvable == 300);
  CHECK(unsolvable == 80);
  CHECK(scaled > 150);
}

TEST_CASE("solve_dare, design_lqr: unit-scaled copies give the same status and K' = Tu^-1 K T",
          "[control][dare][lqr][trust]") {
  Gen g(2024u);
  double worst = 0.0;
  for (int k = 0; k < 60; ++k) {
    Case c = make_case(g, k % 10 == 9 ? k - 1 : k);  // n <= 8 here
    const auto base = tiltctl::design_lqr(c.A, c.B, c.Q, c.R);
    REQUIRE(base.ok());
    for (int rep = 0; rep < 3; ++rep) {
      c.T = g.units(c.A.rows(), true);
      c.Tu = g.units(c.B.cols(), true);
      // One state at 1e6 or 1e-6, as in the issue.
      if (rep == 0) c.T.setOnes(), c.T(0) = (k % 2 == 0) ? 1e6 : 1e-6;
      apply_units(c);
      const auto s = tiltctl::design_lqr(c.As, c.Bs, c.Qs, c.Rs);
      INFO("case " << k << " rep " << rep << ": " << s.message());
      REQUIRE(s.ok());
      const MatrixXd K0 = c.Tu.asDiagonal() * s.value().K * c.T.cwiseInverse().asDiagonal();
      const MatrixXd P0 =
          c.T.cwiseInverse().asDiagonal() * s.value().P * c.T.cwiseInverse().asDiagonal();
      const double eK = (K0 - base.value().K).norm() / std::max(1e-300, base.value().K.norm());
      const double eP = (P0 - base.value().P).norm() / std::max(1e-300, base.value().P.norm());
      // Both solutions are certified to a relative Newton correction <= sqrt(eps) and the
      // scaled data differ from the base data by one rounding per entry; measured: < 1e-11.
      CHECK(eK < 1e-8);
      CHECK(eP < 1e-8);
      worst = std::max({worst, eK, eP});
      Eigen::VectorXcd p0 = base.value().closed_loop_poles, ps = s.value().closed_loop_poles;
      CHECK((p0 - ps).cwiseAbs().maxCoeff() < 1e-8);
    }
  }
  INFO("worst relative gain difference " << worst);
  CHECK(worst < 1e-8);
}

TEST_CASE("the certificate refuses a wrong P, also when A'PA dwarfs P", "[control][dare][trust]") {
  // a = 1e6: A'PA ~ 1e24 next to P ~ 1e12; the old normalisation passed P x 100.
  MatrixXd a(1, 1), b(1, 1), q(1, 1), r(1, 1), s0 = MatrixXd::Zero(1, 1);
  a << 1e6;
  b << 1.0;
  q << 1.0;
  r << 1.0;
  const auto sol = tiltctl::solve_dare(a, b, q, r);
  REQUIRE(sol.ok());
  // Closed form: P^2 - (a^2 - 1 + q) P - q = 0 (b = r = 1), the positive root.
  const long double A2 = 1e12L, p = ((A2 - 1 + 1) + std::sqrt((A2) * (A2) + 4.0L)) / 2;
  CHECK(std::abs(static_cast<long double>(sol.value().P(0, 0)) - p) <= 1e-14L * p);
  const auto good = tiltctl::certify_dare(a, b, q, r, s0, sol.value().P);
  CHECK(good.ok);
  for (double f : {100.0, 1.01, 0.5}) {
    const auto bad = tiltctl::certify_dare(a, b, q, r, s0, MatrixXd(f * sol.value().P));
    INFO("P x " << f << ": residual " << bad.residual << ", correction " << bad.correction);
    CHECK_FALSE(bad.ok);
    CHECK(bad.residual > 1e-3);
  }
  // Matrix cases: a perturbed P fails, in the residual or the correction.
  Gen g(99u);
  for (int k = 0; k < 20; ++k) {
    // Odd k: A ~ 1e3 with as many inputs as states, so that A'PA ~ 1e6 P (one input against
    // five modes at |lambda| ~ 1e3 is hopeless in double: K ~ 1e15, and the solver says so).
    const Eigen::Index n = g.integer(2, 6), m = k % 2 == 0 ? g.integer(1, 2) : n;
    Case c;
    c.A = g.with_radius(n, g.uniform(0.5, 1.5)) * (k % 2 == 0 ? 1.0 : 1e3);
    c.B = g.gaussian(n, m);
    c.Q = g.psd(n, n);
    c.R = MatrixXd::Identity(m, m);
    const auto s = tiltctl::solve_dare(c.A, c.B, c.Q, c.R);
    INFO("case " << k << ": " << s.message());
    REQUIRE(s.ok());
    const MatrixXd S0 = MatrixXd::Zero(n, m);
    CHECK(tiltctl::certify_dare(c.A, c.B, c.Q, c.R, S0, s.value().P).ok);
    const MatrixXd E = g.psd(n, 1);
    for (double rel : {1e-2, 1e-5}) {
      const MatrixXd Pw = s.value().P + rel * s.value().P.norm() / E.norm() * E;
      const auto bad = tiltctl::certify_dare(c.A, c.B, c.Q, c.R, S0, Pw);
      INFO("case " << k << " rel " << rel << ": " << bad.residual << " " << bad.correction);
      CHECK_FALSE(bad.ok);
    }
    CHECK_FALSE(tiltctl::certify_dare(c.A, c.B, c.Q, c.R, S0, MatrixXd(100.0 * s.value().P)).ok);
  }
}

TEST_CASE("solve_dare / design_lqr with a cross term match scipy and the reduction",
          "[control][dare][lqr][cross]") {
  const auto data = tiltctl_test::load_json("control/dlqr_cross_term.json");
  for (const auto& v : data["vectors"].array) {
    const MatrixXd A = v["A"].matrix(), B = v["B"].matrix(), Q = v["Q"].matrix();
    const MatrixXd R = v["R"].matrix(), S = v["S"].matrix();
    const MatrixXd Pref = v["P"].matrix(), Kref = v["K"].matrix();
    INFO(v["name"].string);
    const auto sol = tiltctl::solve_dare(A, B, Q, R, S);
    REQUIRE(sol.ok());
    CHECK((sol.value().P - Pref).norm() <= 1e-8 * Pref.norm());
    CHECK((sol.value().K - Kref).norm() <= 1e-8 * Kref.norm());
    const auto lqr = tiltctl::design_lqr(A, B, Q, R, S);
    REQUIRE(lqr.ok());
    CHECK((lqr.value().K - Kref).norm() <= 1e-8 * Kref.norm());
  }
  // The reduction u = v - R^-1 S' x, computed here: Abar, Qbar, K = Kbar + R^-1 S'.
  Gen g(5u);
  for (int k = 0; k < 40; ++k) {
    const Eigen::Index n = g.integer(1, 7), m = g.integer(1, 3);
    const MatrixXd A = g.with_radius(n, g.uniform(0.3, 1.5)), B = g.gaussian(n, m);
    const MatrixXd F = g.gaussian(n + m, n + m + (k % 2));  // k odd: [Q S; S' R] definite
    MatrixXd W = F * F.transpose();
    if (k % 2 == 0) W = g.psd(n + m, n + m - 1);  // singular (R still definite a.s.)
    const MatrixXd Q = W.topLeftCorner(n, n), S = W.topRightCorner(n, m);
    const MatrixXd R = W.bottomRightCorner(m, m);
    REQUIRE(Eigen::SelfAdjointEigenSolver<MatrixXd>(R).eigenvalues().minCoeff() > 1e-6);
    const MatrixXd RiSt = R.llt().solve(S.transpose());
    const MatrixXd Abar = A - B * RiSt;
    MatrixXd Qbar = Q - S * RiSt;
    Qbar = (0.5 * (Qbar + Qbar.transpose())).eval();
    // The exact Qbar is PSD (a Schur complement); drop the rounding below zero.
    Eigen::SelfAdjointEigenSolver<MatrixXd> qe(Qbar);
    Qbar = qe.eigenvectors() * qe.eigenvalues().cwiseMax(0.0).asDiagonal() *
           qe.eigenvectors().transpose();
    Qbar = (0.5 * (Qbar + Qbar.transpose())).eval();
    const auto ref = tiltctl::solve_dare(Abar, B, Qbar, R);
    const auto sol = tiltctl::design_lqr(A, B, Q, R, S);
    INFO("case " << k << ": " << ref.message() << " | " << sol.message());
    REQUIRE(ref.ok() == sol.ok());
    if (!ref.ok()) continue;
    const MatrixXd K = ref.value().K + RiSt;
    CHECK((sol.value().K - K).norm() <= 1e-8 * std::max(1.0, K.norm()));
    CHECK((sol.value().P - ref.value().P).norm() <= 1e-8 * std::max(1.0, ref.value().P.norm()));
  }
}

TEST_CASE("solve_dare with a cross term refuses [Q S; S' R] not positive semidefinite",
          "[control][dare][cross]") {
  MatrixXd A(2, 2), B(2, 1), Q = MatrixXd::Identity(2, 2), R(1, 1), S(2, 1);
  A << 1.1, 0.1, 0.0, 0.9;
  B << 0.0, 1.0;
  R << 1.0;
  S << 2.0, 0.0;  // Q - S R^-1 S' has eigenvalue 1 - 4 = -3
  const auto sol = tiltctl::solve_dare(A, B, Q, R, S);
  REQUIRE(sol.status() == Status::InvalidArgument);
  const std::string msg = sol.message();
  INFO(msg);
  CHECK(msg.find("[Q S; S' R] is not positive semidefinite") != std::string::npos);
  MatrixXd J(3, 3);
  J << Q, S, S.transpose(), R;
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(J);
  char buf[64];
  std::snprintf(buf, sizeof buf, "smallest eigenvalue %.6g", es.eigenvalues().minCoeff());
  CHECK(msg.find(buf) != std::string::npos);
  CHECK(tiltctl::design_lqr(A, B, Q, R, MatrixXd(3, 1)).status() == Status::InvalidArgument);
  // Fixed sizes and float.
  const auto f =
      tiltctl::solve_dare(Eigen::Matrix2f(A.cast<float>()), Eigen::Vector2f(B.cast<float>()),
                          Eigen::Matrix2f::Identity(), Eigen::Matrix<float, 1, 1>::Identity(),
                          Eigen::Vector2f(0.1f, -0.2f));
  REQUIRE(f.ok());
  static_assert(std::is_same<decltype(f.value().K), Eigen::Matrix<float, 1, 2>>::value, "");
  const auto d = tiltctl::solve_dare(A, B, Q, MatrixXd::Identity(1, 1), Eigen::Vector2d(0.1, -0.2));
  REQUIRE(d.ok());
  CHECK((f.value().K.cast<double>() - d.value().K).norm() <= 1e-5 * d.value().K.norm());
}
