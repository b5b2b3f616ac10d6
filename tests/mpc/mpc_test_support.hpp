#pragma once

// Shared by the mpc tests: the thesis problem of §8.5.2, small test plants, and an independent
// forward simulation of a move sequence (plain recursion, no condensed matrices).

#include <vector>

#include <Eigen/Core>

#include <tiltctl/mpc.hpp>

#include "tiltctl_test/json.hpp"

namespace mpc_test {

using Problem = tiltctl::mpc::MpcProblem<double>;

/// Thesis §8.5.2: model (8.14) with the inner attitude loop closed (tests/data/thesis_gains.json),
/// y = [θ1, θ1d], Q = diag(3, 0.4), R = diag(0.2, 0.2), Nx = 18, Nu = 6, 0 <= α <= 0.3491 rad.
inline Problem thesis_problem() {
  const auto c = tiltctl_test::thesis_case("mpc_models_sec8_1")["eq8_14"];
  Problem p;
  p.A = c["A"].matrix();
  p.B = c["B"].matrix();
  p.C = c["C"].matrix();
  p.Q = c["Q_mpc"].matrix();
  p.R = c["R_mpc"].matrix();
  p.Nx = static_cast<int>(c["Nx"].number);
  p.Nu = static_cast<int>(c["Nu"].number);
  p.u_min = c["u_min"].matrix();
  p.u_max = c["u_max"].matrix();
  return p;
}

/// Double integrator (position, velocity), Ts = 0.1 s, force input.
inline void double_integrator(Eigen::MatrixXd& A, Eigen::MatrixXd& B) {
  A.resize(2, 2);
  A << 1.0, 0.1, 0.0, 1.0;
  B.resize(2, 1);
  B << 0.005, 0.1;
}

/// A 3-state, 2-input, 2-output plant whose delta-u augmentation is stabilizable and
/// detectable (steady-state gain C (I - A)^-1 B nonsingular).
inline Problem small_plant() {
  Problem p;
  p.A.resize(3, 3);
  p.A << 1.0, 0.1, 0.0, -0.2, 0.9, 0.1, 0.0, 0.0, 0.8;
  p.B.resize(3, 2);
  p.B << 0.0, 0.1, 0.1, 0.0, 0.05, 0.1;
  p.C.resize(2, 3);
  p.C << 1.0, 0.0, 0.0, 0.0, 0.0, 1.0;
  p.Q = Eigen::Vector2d(2.0, 0.5).asDiagonal();
  p.R = Eigen::Vector2d(0.3, 0.1).asDiagonal();
  p.Nx = 12;
  p.Nu = 4;
  return p;
}

/// The trajectory a move sequence dU produces on the model, by forward recursion.
struct Trajectory {
  std::vector<Eigen::VectorXd> x;    // x(k+j), j = 0..Nx
  std::vector<Eigen::VectorXd> u;    // MPC input u(k+j), j = 0..Nx-1
  std::vector<Eigen::VectorXd> u_t;  // applied input u(k+j) - K_inner x(k+j)
  Eigen::VectorXd Y;                 // [y(k+1); ...; y(k+Nx)]
};

inline Trajectory simulate(const Problem& p, const Eigen::VectorXd& x0,
                           const Eigen::VectorXd& u_prev, const Eigen::VectorXd& dU) {
  const Eigen::Index m = p.B.cols(), ny = p.C.rows();
  Trajectory t;
  t.Y.resize(p.Nx * ny);
  Eigen::VectorXd x = x0, u = u_prev;
  t.x.push_back(x);
  for (int j = 0; j < p.Nx; ++j) {
    if (j < p.Nu) u += dU.segment(j * m, m);
    t.u.push_back(u);
    t.u_t.push_back(p.K_inner.size() > 0 ? Eigen::VectorXd(u - p.K_inner * x) : u);
    x = p.A * x + p.B * u;
    t.x.push_back(x);
    t.Y.segment(j * ny, ny) = p.C * x;
  }
  return t;
}

/// The MPC cost J (thesis eq 8.28 plus the optional terminal weight) of dU, by simulation.
inline double cost(const Problem& p, const Eigen::VectorXd& x0, const Eigen::VectorXd& u_prev,
                   const Eigen::VectorXd& dU, const Eigen::VectorXd& r_stacked) {
  const Trajectory t = simulate(p, x0, u_prev, dU);
  const Eigen::Index m = p.B.cols(), ny = p.C.rows();
  double J = 0.0;
  const bool terminal = p.Q_terminal.size() > 0;  // replaces the output term at i = Nx
  for (int i = 0; i < (terminal ? p.Nx - 1 : p.Nx); ++i) {
    const Eigen::VectorXd e = t.Y.segment(i * ny, ny) - r_stacked.segment(i * ny, ny);
    J += e.dot(p.Q * e);
  }
  for (int i = 0; i < p.Nu; ++i) J += dU.segment(i * m, m).dot(p.R * dU.segment(i * m, m));
  if (terminal) {
    Eigen::VectorXd xi(p.A.rows() + m);
    xi << t.x.back(), t.u.back();
    J += p.Q_terminal.rows() == p.A.rows() ? t.x.back().dot(p.Q_terminal * t.x.back())
                                           : xi.dot(p.Q_terminal * xi);
  }
  return J;
}

}  // namespace mpc_test
