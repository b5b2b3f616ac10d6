// Designs every controller of the thesis (Marques 2022, ch. VII–VIII) with tiltctl and prints
// the gains, the closed-loop poles and the certificate of each Riccati solution, next to the
// gains the thesis prints. Models and weights: docs/control.md, "Reproducing the thesis".
//
//   thesis_controllers            human-readable report
//
// Exit status 0 when every design succeeds and each reproducible gain is within 1e-4 of its
// printed value, 1 otherwise.

#include <cmath>
#include <cstdio>

#include <tiltctl/tiltctl.hpp>

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
constexpr double Ts = 0.02;  // s, the bench's sample time (thesis §4)

MatrixXd diag(std::initializer_list<double> d) {
  VectorXd v(static_cast<Eigen::Index>(d.size()));
  Eigen::Index i = 0;
  for (double x : d) v(i++) = x;
  return v.asDiagonal();
}

void print_matrix(const char* name, const MatrixXd& M) {
  std::printf("  %s =\n", name);
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    std::printf("    [");
    for (Eigen::Index j = 0; j < M.cols(); ++j) std::printf(" %10.5f", M(i, j));
    std::printf(" ]\n");
  }
}

void print_poles(const Eigen::VectorXcd& p) {
  std::printf("  closed-loop poles (z):");
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    if (p(i).imag() == 0.0) {
      std::printf(" %.5f", p(i).real());
    } else if (p(i).imag() > 0.0) {
      std::printf(" %.5f±%.5fi", p(i).real(), p(i).imag());
    }
  }
  std::printf("\n");
}

// Certificate of the stabilizing Riccati solution, recomputed from the returned P.
void print_certificate(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                       const MatrixXd& K) {
  const auto dare = tiltctl::solve_dare(A, B, Q, R);
  if (!dare.ok()) return;
  const auto& s = dare.value();
  std::printf(
      "  certificate: residual %.2e, P symmetric (defect %.1e), min eig(P) %.3e, "
      "rho(A-BK) %.6f < 1, %d doubling + %d Newton steps, |K - K_dare| %.1e\n",
      s.residual, s.symmetry_defect, s.min_eigenvalue_P, s.spectral_radius,
      s.doubling_iterations, s.newton_steps, (K - s.K).cwiseAbs().maxCoeff());
}

bool compare(const char* what, const MatrixXd& K, const MatrixXd& printed, double tolerance) {
  const double diff = (K - printed).cwiseAbs().maxCoeff();
  const bool ok = diff <= tolerance;
  std::printf("  %s: max |K - K_thesis| = %.2e (%s %.3g)\n", what, diff,
              ok ? "within" : "NOT within", tolerance);
  return ok;
}

// θ1/θ2/θ4 plant of the LQT designs (§7.3.3), x = [θ1, θ2, θ4, θ1d, θ2d, θ4d], u = [f1, f2 (, α1, α2)].
// Identified θ4 row (Table 6.1 with its friction/disbalance swap fixed), θ4→θ1d coupling 2.5543.
void lqt_plant(bool tilting, MatrixXd& A, MatrixXd& B, MatrixXd& C) {
  A = MatrixXd::Zero(6, 6);
  A(0, 3) = A(1, 4) = A(2, 5) = 1.0;
  A(3, 2) = -2.5543;
  A(5, 2) = -37.0321;
  A(5, 5) = -2.6471;
  B = MatrixXd::Zero(6, tilting ? 4 : 2);
  B(4, 0) = B(4, 1) = 0.7626;
  B(5, 0) = 12.0321;
  B(5, 1) = -12.0321;
  if (tilting) {
    B(3, 2) = 2.5543;
    B(3, 3) = -2.5543;
  }
  C = MatrixXd::Zero(2, 6);
  C(0, 0) = C(1, 1) = 1.0;
}

}  // namespace

int main() {
  bool all_ok = true;
  std::printf("tiltctl %s — the thesis controllers, designed at Ts = %.2f s\n\n",
              tiltctl::version_string(), Ts);

  // 1. Attitude LQR, eq 7.15 (§7.2.2): x = [θ4, θ4d], u = [f1, f2].
  {
    MatrixXd A(2, 2), B(2, 2);
    A << 0, 1, -37.0321, -2.6471;
    B << 0, 0, 12.0321, -12.0321;
    const MatrixXd Q = diag({1.6, 0.3}), R = diag({0.2, 0.2});
    const auto d = tiltctl::c2d_zoh(A, B, Ts);
    const auto g = d.ok() ? tiltctl::design_lqr(d.value().A, d.value().B, Q, R)
                          : tiltctl::Result<tiltctl::LqrGains<double>>::failure(d.status(), d.message());
    std::printf("Attitude LQR (eq 7.15), x = [theta4, theta4_dot], u = [f1, f2]\n");
    if (!g.ok()) {
      std::printf("  FAILED: %s\n", g.message());
      return 1;
    }
    print_matrix("K", g.value().K);
    print_poles(g.value().closed_loop_poles);
    print_certificate(d.value().A, d.value().B, Q, R, g.value().K);
    MatrixXd printed(2, 2);
    printed << 0.5418, 0.6548, -0.5418, -0.6548;
    all_ok &= compare("eq 7.15", g.value().K, printed, 1e-4);
    std::printf("\n");
  }

  // 2–3. LQT servomechanism, fixed and tilting rotors (§7.3.3): z = [∫e1, ∫e2, x].
  for (bool tilting : {false, true}) {
    MatrixXd A, B, C;
    lqt_plant(tilting, A, B, C);
    const MatrixXd Q = diag({0.1, 0.8, 0.3, 0.08, 0.5, 0.1, 0.3, 0.2});
    const MatrixXd R = tilting ? diag({1, 1, 0.2, 0.2}) : diag({1, 1});
    const auto g = tiltctl::design_servo_lqt(A, B, C, Q, R, Ts);
    std::printf("LQT servo, %s rotors (§7.3.3), z = [int e1, int e2, th1, th2, th4, th1d, th2d, "
                "th4d]\n",
                tilting ? "tilting" : "fixed");
    if (!g.ok()) {
      std::printf("  FAILED: %s\n", g.message());
      return 1;
    }
    print_matrix("K = [K1 Kx]", g.value().K);
    print_poles(g.value().closed_loop_poles);
    print_certificate(g.value().augmented.A, g.value().augmented.B, Q, R, g.value().K);
    MatrixXd printed(tilting ? 4 : 2, 8);
    if (tilting) {
      printed << -0.0088728, 0.61929, -0.026276, 1.3142, 0.023282, -0.024783, 1.3635, 0.21965,
          0.0088728, 0.61929, 0.026276, 1.3142, -0.023282, 0.024783, 1.3635, -0.21965,  //
          0.47791, 0, 1.2187, 0, -0.3329, 0.83701, 0, -0.028572,                        //
          -0.47791, 0, -1.2187, 0, 0.3329, -0.83701, 0, 0.028572;
      // The printed tilt gains come from a model the thesis does not state (docs/control.md).
      compare("printed tilt-rotor gains (known gap 0.02, not reproducible)", g.value().K,
              printed, 0.025);
    } else {
      printed << -0.20801, 0.61929, -0.77036, 1.3142, 0.55768, -1.1145, 1.3635, 0.27847,  //
          0.20801, 0.61929, 0.77036, 1.3142, -0.55768, 1.1145, 1.3635, -0.27847;
      all_ok &= compare("§7.3.3", g.value().K, printed, 1e-4);
    }
    std::printf("\n");
  }

  // 4. Altitude LQT (§8.5.2): z = [∫(θ2 - r), θ2, θ2d], u = [f1, f2].
  {
    MatrixXd A(2, 2), B(2, 2), C(1, 2);
    A << 0, 1, 0, -0.22;
    B << 0, 0, 0.8918, 0.8918;
    C << 1, 0;
    const MatrixXd Q = diag({1, 1.2, 0.1}), R = diag({0.7, 0.7});
    const auto g = tiltctl::design_servo_lqt(A, B, C, Q, R, Ts);
    std::printf("Altitude LQT (§8.5.2), z = [int(theta2 - r), theta2, theta2_dot]\n");
    if (!g.ok()) {
      std::printf("  FAILED: %s\n", g.message());
      return 1;
    }
    print_matrix("K = [K1alt Kxalt]", g.value().K);
    print_poles(g.value().closed_loop_poles);
    print_certificate(g.value().augmented.A, g.value().augmented.B, Q, R, g.value().K);
    MatrixXd printed(2, 3);
    printed << 0.82525, 1.7888, 1.3201, 0.82525, 1.7888, 1.3201;
    all_ok &= compare("§8.5.2", g.value().K, printed, 1e-4);
    std::printf("\n");
  }

  // 5. Observer (§8.2, eqs 8.16–8.18): 10 states, y = the six measured states.
  {
    MatrixXd A = MatrixXd::Zero(10, 10), B = MatrixXd::Zero(10, 4), C = MatrixXd::Zero(6, 10);
    A(0, 1) = 1;
    A(1, 0) = -37.0321, A(1, 1) = -2.6471;
    A(2, 3) = 1;
    A(3, 0) = -11.009, A(3, 3) = -0.862, A(3, 6) = 3.7782, A(3, 7) = -4.9787;
    A(4, 5) = 1;
    A(5, 5) = -0.22;
    A(6, 8) = 1, A(7, 9) = 1;
    A(8, 6) = -28.695, A(8, 8) = -8.145;  // tilt servo dynamics, eq 8.13
    A(9, 7) = -28.228, A(9, 9) = -8.033;
    B(1, 0) = 12.0321, B(1, 1) = -12.0321;
    B(5, 0) = B(5, 1) = 0.8918;
    B(8, 2) = 28.695, B(9, 3) = 28.228;
    for (int i = 0; i < 6; ++i) C(i, i) = 1;
    const auto d = tiltctl::c2d_zoh(A, B, Ts);
    if (!d.ok()) {
      std::printf("  FAILED: %s\n", d.message());
      return 1;
    }
    const MatrixXd Qn = diag({0.01, 0.01, 20, 10, 20, 10, 1e3, 1e3, 1e3, 1e3});
    const MatrixXd Rn = diag({5, 10, 1, 1, 1, 1});
    const auto g = tiltctl::design_lqe(d.value().A, C, Qn, Rn);
    std::printf("Observer (§8.2, eq 8.18 predictor form), x = [th4, th4d, th1, th1d, th2, th2d, "
                "aef1, aef2, aef1d, aef2d]\n");
    if (!g.ok()) {
      std::printf("  FAILED: %s\n", g.message());
      return 1;
    }
    print_matrix("L", g.value().L);
    std::printf("  observer poles |z| max %.5f; Riccati residual %.2e\n",
                std::abs(g.value().observer_poles(0)), g.value().residual);
    std::printf("  (the thesis prints no L_obs; its Q_obs is garbled, the reading used is in "
                "docs/control.md)\n\n");
  }

  std::printf("%s\n", all_ok ? "All reproducible thesis gains reproduced."
                             : "Some thesis gains were NOT reproduced.");
  return all_ok ? 0 : 1;
}
