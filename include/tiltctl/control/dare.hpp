#pragma once

/// \file
/// Discrete algebraic Riccati equation
///   P = A'PA - A'PB (R + B'PB)^-1 B'PA + Q,     K = (R + B'PB)^-1 B'PA,
/// solved by the structure-preserving doubling algorithm (SDA), refined by Newton–Kleinman
/// steps, and always certified before it is returned.

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "tiltctl/core/controllability.hpp"
#include "tiltctl/core/detail/checks.hpp"
#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"

namespace tiltctl {

/// Iteration caps and tolerances of `solve_dare`.
template <class Scalar = double>
struct DareSettings {
  int max_doubling_iterations = 100;  ///< SDA converges quadratically; 100 is never reached
                                      ///< unless a closed-loop pole sits on the unit circle
  int max_newton_steps = 4;           ///< Newton–Kleinman refinement steps (each one Stein solve)
  int max_stein_iterations = 64;      ///< Smith doubling steps per Stein solve
  /// Doubling stops when ||H(k+1) - H(k)|| <= tolerance ||H(k+1)||.
  Scalar tolerance = Scalar(8) * Eigen::NumTraits<Scalar>::epsilon();
  /// Certificate: largest accepted relative residual (see DareSolution::residual).
  /// The solve runs in double also for float (see DesignScalar), so the bound is double's.
  Scalar max_residual =
      Scalar(std::sqrt(Eigen::NumTraits<detail::DesignScalar<Scalar>>::epsilon()));
  RankTolerance<Scalar> rank{};  ///< PBH tolerances of the stabilizability/detectability tests
};

/// The stabilizing DARE solution with its certificate.
template <class Scalar = double, int Nx = Eigen::Dynamic, int Nu = Eigen::Dynamic>
struct DareSolution {
  Matrix<Scalar, Nx, Nx> P =
      detail::unset<Matrix<Scalar, Nx, Nx>>();  ///< (Nx×Nx) stabilizing solution, symmetric, P ⪰ 0
  Matrix<Scalar, Nu, Nx> K =
      detail::unset<Matrix<Scalar, Nu, Nx>>();  ///< (Nu×Nx) gain (R + B'PB)^-1 B'PA; u = -K x
  /// ||P - A'PA + A'PB(R+B'PB)^-1B'PA - Q||_F / max(||P||_F, ||Q||_F, ||A'PA||_F) of the
  /// returned P (for float: after rounding to float)
  Scalar residual{0};
  Scalar symmetry_defect{0};   ///< ||P - P'||_max / max(1, ||P||_max) before symmetrisation
  Scalar min_eigenvalue_P{0};  ///< smallest eigenvalue of P (>= -tolerance ||P||)
  Scalar spectral_radius{0};   ///< of A - B K; < 1
  int doubling_iterations{0};  ///< SDA iterations used
  int newton_steps{0};         ///< Newton–Kleinman steps accepted
};

namespace detail {

/// (M + M')/2, evaluated into a new matrix (assigning it to M in place would alias).
template <class W>
MatrixX<W> symmetrized(const MatrixX<W>& M) {
  return (W(0.5) * (M + M.transpose())).eval();
}

template <class W>
struct DareWork {
  MatrixX<W> P, K;
  W residual{0}, symmetry_defect{0}, min_eig{0}, rho{0};
  int doubling{0}, newton{0};
};

/// Gain and residual of the DARE at P (W = working precision).
template <class W>
W dare_gain_residual(const MatrixX<W>& A, const MatrixX<W>& B, const MatrixX<W>& Q,
                     const MatrixX<W>& R, const MatrixX<W>& P, MatrixX<W>& K, MatrixX<W>& Res) {
  const MatrixX<W> PA = P * A, PB = P * B;
  const MatrixX<W> S = R + B.transpose() * PB;
  const MatrixX<W> BtPA = B.transpose() * PA;
  K = S.ldlt().solve(BtPA);
  const MatrixX<W> AtPA = A.transpose() * PA;
  Res = Q + AtPA - BtPA.transpose() * K - P;
  Res = symmetrized(Res);
  const W scale = std::max({P.norm(), Q.norm(), AtPA.norm(), std::numeric_limits<W>::min()});
  return Res.norm() / scale;
}

/// Smith doubling for the Stein equation X - F' X F = M (rho(F) < 1): X = sum (F')^k M F^k.
template <class W>
bool solve_stein(const MatrixX<W>& F, const MatrixX<W>& M, MatrixX<W>& X, int max_iterations) {
  X = M;
  MatrixX<W> Fk = F;
  for (int it = 0; it < max_iterations; ++it) {
    const MatrixX<W> dX = Fk.transpose() * X * Fk;
    X += dX;
    X = symmetrized(X);
    if (dX.norm() <= Eigen::NumTraits<W>::epsilon() * X.norm()) return X.allFinite();
    Fk = (Fk * Fk).eval();
  }
  return false;
}

template <class W>
W spectral_radius(const MatrixX<W>& M) {
  if (M.size() == 0) return W(0);
  Eigen::EigenSolver<MatrixX<W>> es(M, false);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

/// Structure-preserving doubling (Chu, Fan, Lin 2005), from A0 = A, G0 = B R^-1 B', H0:
///   W = I + G H;  A+ = A W^-1 A;  G+ = G + A W^-1 G A';  H+ = H + A' H W^-1 A;   H -> P.
/// Converges quadratically; returns whether ||H+ - H|| <= tol ||H+|| within the cap.
template <class Scalar, class W>
bool doubling(const MatrixX<W>& A, const MatrixX<W>& G, const MatrixX<W>& H0,
              const DareSettings<Scalar>& s, MatrixX<W>& P, int& iterations) {
  const W tol = std::max(W(s.tolerance), W(8) * Eigen::NumTraits<W>::epsilon());
  const MatrixX<W> I = MatrixX<W>::Identity(A.rows(), A.rows());
  MatrixX<W> Ak = A, Gk = G, Hk = H0;
  bool converged = false;
  iterations = 0;
  while (iterations < s.max_doubling_iterations && !converged) {
    ++iterations;
    Eigen::PartialPivLU<MatrixX<W>> lu(I + Gk * Hk);
    const MatrixX<W> WinvA = lu.solve(Ak);
    const MatrixX<W> WinvG = lu.solve(Gk);
    const MatrixX<W> Hn = symmetrized(MatrixX<W>(Hk + Ak.transpose() * Hk * WinvA));
    Gk = symmetrized(MatrixX<W>(Gk + Ak * WinvG * Ak.transpose()));
    Ak = (Ak * WinvA).eval();
    if (!Hn.allFinite() || !Gk.allFinite() || !Ak.allFinite()) {
      Hk = Hn;
      break;
    }
    converged = (Hn - Hk).norm() <= tol * Hn.norm();
    Hk = Hn;
  }
  P = Hk;
  return converged;
}

/// Newton–Kleinman in correction form: X - Acl' X Acl = Res(P), P += X (Hewer 1971); each step
/// is kept only while it lowers the residual (Sima & Benner recommend it to polish any DARE
/// solver's result). Leaves P, K and the step count in `w`.
template <class Scalar, class W>
void newton_refine(const MatrixX<W>& A, const MatrixX<W>& B, const MatrixX<W>& Q,
                   const MatrixX<W>& R, const DareSettings<Scalar>& s, DareWork<W>& w) {
  MatrixX<W> Res;
  W res = dare_gain_residual(A, B, Q, R, w.P, w.K, Res);
  w.newton = 0;
  for (int k = 0; k < s.max_newton_steps && res > W(4) * Eigen::NumTraits<W>::epsilon(); ++k) {
    const MatrixX<W> Acl = A - B * w.K;
    if (!(spectral_radius(Acl) < W(1))) break;
    MatrixX<W> X;
    if (!solve_stein(Acl, Res, X, s.max_stein_iterations)) break;
    const MatrixX<W> Pn = w.P + X;
    MatrixX<W> Kn, Resn;
    const W resn = dare_gain_residual(A, B, Q, R, Pn, Kn, Resn);
    if (!(resn < res)) break;
    w.P = Pn;
    w.K.swap(Kn);
    Res.swap(Resn);  // the next step corrects the new residual
    res = resn;
    ++w.newton;
  }
}

/// Why a DARE could not be solved; which mode, when a PBH test failed.
enum class DareFailure : std::uint8_t { None, Stabilizability, Detectability, Numerical };

template <class Scalar>
struct DareOutcome {
  DareFailure failure = DareFailure::None;
  std::complex<Scalar> mode{};  ///< the offending eigenvalue of A
  std::string detail;           ///< what went wrong numerically
};

/// The solver proper, in working precision W. Arguments are already checked for sizes and
/// finiteness. Returns the outcome; `out` is valid only when failure == None.
template <class Scalar, class W = DesignScalar<Scalar>>
DareOutcome<Scalar> solve_dare_core(const MatrixX<Scalar>& A_, const MatrixX<Scalar>& B_,
                                    const MatrixX<Scalar>& Q_, const MatrixX<Scalar>& R_,
                                    const DareSettings<Scalar>& s, DareWork<W>& out) {
  DareOutcome<Scalar> outcome;
  // Existence of the stabilizing solution: (A, B) stabilizable and no mode of A on the unit
  // circle unobservable from Q (kernel of Q = kernel of Q^(1/2)).
  {
    const auto lost = unstabilizable_modes(A_, B_, TimeDomain::Discrete, s.rank);
    if (!lost.empty()) {
      outcome.failure = DareFailure::Stabilizability;
      outcome.mode = lost.front().eigenvalue;
      return outcome;
    }
    const Scalar margin = s.rank.boundary;
    const auto invisible = uncontrollable_modes<Scalar>(
        MatrixX<Scalar>(A_.transpose()), MatrixX<Scalar>(Q_),
        [margin](std::complex<Scalar> l) { return std::abs(std::abs(l) - Scalar(1)) <= margin; },
        s.rank);
    if (!invisible.empty()) {
      outcome.failure = DareFailure::Detectability;
      outcome.mode = invisible.front().eigenvalue;
      return outcome;
    }
  }
  const MatrixX<W> A = A_.template cast<W>(), B = B_.template cast<W>();
  const MatrixX<W> Q = symmetrized(MatrixX<W>(Q_.template cast<W>()));
  const MatrixX<W> R = symmetrized(MatrixX<W>(R_.template cast<W>()));
  const Eigen::LLT<MatrixX<W>> Rllt(R);
  const MatrixX<W> LinvBt = Rllt.matrixL().solve(B.transpose());
  const MatrixX<W> G = LinvBt.transpose() * LinvBt;  // B R^-1 B'

  bool converged = doubling(A, G, Q, s, out.P, out.doubling);
  if (out.P.allFinite()) newton_refine(A, B, Q, R, s, out);
  out.rho = out.P.allFinite() ? spectral_radius(MatrixX<W>(A - B * out.K)) : W(2);
  if (!(out.rho < W(1))) {
    // Modes of A outside the unit circle that Q does not see: the stabilizing solution exists,
    // but doubling from H0 = Q may converge to another one (Q = 0 stays at P = 0). Start from
    // the stabilizing solution of a nearby detectable problem (Q + eps I) and let Newton's
    // method, which keeps the closed loop stable, converge to the true one.
    const W eps = std::sqrt(Eigen::NumTraits<W>::epsilon()) * std::max(W(1), Q.norm());
    DareWork<W> retry;
    const MatrixX<W> Qeps = Q + eps * MatrixX<W>::Identity(A.rows(), A.rows());
    converged = doubling(A, G, Qeps, s, retry.P, retry.doubling);
    if (retry.P.allFinite()) {
      newton_refine(A, B, Q, R, s, retry);
      retry.doubling += out.doubling;
      out = retry;
      out.rho = spectral_radius(MatrixX<W>(A - B * out.K));
    }
  }
  if (!out.P.allFinite()) {
    outcome.failure = DareFailure::Numerical;
    outcome.detail = "the doubling iteration diverged (a closed-loop pole on the unit circle?)";
    return outcome;
  }
  MatrixX<W> Res;
  out.symmetry_defect = static_cast<W>(symmetry_defect(out.P));
  out.P = symmetrized(out.P);
  out.residual = dare_gain_residual(A, B, Q, R, out.P, out.K, Res);
  out.min_eig = min_symmetric_eigenvalue(out.P);
  out.rho = spectral_radius(MatrixX<W>(A - B * out.K));
  if (!converged && out.residual > W(s.max_residual)) {
    outcome.failure = DareFailure::Numerical;
    outcome.detail =
        format("the doubling iteration did not converge in %d iterations", out.doubling);
  }
  return outcome;
}

inline std::string describe_mode(std::complex<double> l) {
  return l.imag() == 0.0 ? format("%.6g", l.real())
                         : format("%.6g%+.6gi (and its conjugate)", l.real(), l.imag());
}

/// The certificate: empty when the solution in `w` may be returned, else why not.
template <class Scalar, class W>
std::string certificate_failure(const DareWork<W>& w, const DareSettings<Scalar>& s) {
  if (!w.P.allFinite() || !w.K.allFinite()) return "the solution is not finite";
  if (!(w.symmetry_defect <= std::sqrt(Eigen::NumTraits<W>::epsilon()))) {
    return format("the Riccati iterate lost symmetry (relative defect %.3g)",
                  static_cast<double>(w.symmetry_defect));
  }
  if (!(w.residual <= W(s.max_residual))) {
    return format(
        "relative residual %.3g exceeds %.3g; the problem is too ill-conditioned "
        "(check the scaling of the weights)",
        static_cast<double>(w.residual), static_cast<double>(s.max_residual));
  }
  const W psd_tol = W(100) * W(Eigen::NumTraits<Scalar>::epsilon()) * std::max(W(1), w.P.norm());
  if (!(w.min_eig >= -psd_tol)) {
    return format("the Riccati solution is not positive semidefinite (eigenvalue %.3g)",
                  static_cast<double>(w.min_eig));
  }
  if (!(w.rho < W(1))) {
    return format(
        "the closed loop has spectral radius %.9g >= 1: the solution found is not "
        "stabilizing",
        static_cast<double>(w.rho));
  }
  return {};
}

/// Relative residual of the working-precision solution P after rounding it to Scalar: what the
/// caller actually gets. Equal to the working residual when Scalar is the working precision.
template <class Scalar, class W>
W rounded_residual(const MatrixX<Scalar>& A, const MatrixX<Scalar>& B, const MatrixX<Scalar>& Q,
                   const MatrixX<Scalar>& R, const MatrixX<W>& P) {
  MatrixX<W> K, Res;
  return dare_gain_residual(MatrixX<W>(A.template cast<W>()), MatrixX<W>(B.template cast<W>()),
                            symmetrized(MatrixX<W>(Q.template cast<W>())),
                            symmetrized(MatrixX<W>(R.template cast<W>())),
                            MatrixX<W>(P.template cast<Scalar>().template cast<W>()), K, Res);
}

/// The returned (rounded) solution must still solve the equation to the Scalar's precision.
template <class Scalar, class W>
std::string rounding_failure(W residual) {
  const W bound = std::sqrt(W(Eigen::NumTraits<Scalar>::epsilon()));
  if (residual <= bound) return {};
  return format("rounded to the requested scalar, the solution has relative residual %.3g > %.3g",
                static_cast<double>(residual), static_cast<double>(bound));
}

/// Names of the four DARE arguments as the caller knows them (design_lqe passes its own).
struct DareNames {
  const char* A = "A";
  const char* B = "B";
  const char* Q = "Q";
  const char* R = "R";
};

/// Checks the arguments of a DARE-based design; empty string when fine.
template <class Scalar>
std::string check_dare_arguments(const MatrixX<Scalar>& A, const MatrixX<Scalar>& B,
                                 const MatrixX<Scalar>& Q, const MatrixX<Scalar>& R,
                                 const DareNames& names = {}) {
  std::string e;
  if (A.rows() != A.cols()) {
    return format("%s is %ldx%ld but must be square", names.A, static_cast<long>(A.rows()),
                  static_cast<long>(A.cols()));
  }
  const Eigen::Index n = A.rows();
  if (n == 0) return format("%s is empty: the model needs at least one state", names.A);
  if (!(e = check_size(names.B, B, n, B.cols(), "one row per state")).empty()) return e;
  if (B.cols() == 0) {
    return format("%s has no columns: the model needs at least one input", names.B);
  }
  if (!(e = check_finite(names.A, A)).empty() || !(e = check_finite(names.B, B)).empty()) return e;
  if (!(e = check_weight(names.Q, Q, n, false)).empty()) return e;
  if (!(e = check_weight(names.R, R, B.cols(), true)).empty()) return e;
  return {};
}

}  // namespace detail

/// Solves the discrete algebraic Riccati equation for its stabilizing solution.
///
///   P = A'PA - A'PB (R + B'PB)^-1 B'PA + Q,    K = (R + B'PB)^-1 B'PA
///
/// \param A (Nx×Nx), \param B (Nx×Nu), \param Q (Nx×Nx) symmetric ⪰ 0, \param R (Nu×Nu) ≻ 0.
/// \return P, K and the certificate (residual, symmetry, P ⪰ 0, spectral radius of A − BK).
///   `InvalidArgument` for wrong sizes, non-finite entries, Q not ⪰ 0 or R not ≻ 0;
///   `NotStabilizable` when a mode with |λ| ≥ 1 cannot be moved by B;
///   `NotDetectable` when a mode on the unit circle is invisible to Q;
///   `NotConverged` when the result fails its certificate. Never returns an unverified P.
/// \note Design time. float inputs are solved and certified in double, then rounded to float.
template <class DerivedA, class DerivedB, class DerivedQ, class DerivedR>
Result<DareSolution<typename DerivedA::Scalar, DerivedA::RowsAtCompileTime,
                    DerivedB::ColsAtCompileTime>>
solve_dare(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedB>& B,
           const Eigen::MatrixBase<DerivedQ>& Q, const Eigen::MatrixBase<DerivedR>& R,
           const DareSettings<typename DerivedA::Scalar>& settings = {}) {
  using Scalar = typename DerivedA::Scalar;
  using Out = DareSolution<Scalar, DerivedA::RowsAtCompileTime, DerivedB::ColsAtCompileTime>;
  using W = detail::DesignScalar<Scalar>;
  const MatrixX<Scalar> Ad = A, Bd = B, Qd = Q, Rd = R;
  std::string e = detail::check_dare_arguments(Ad, Bd, Qd, Rd);
  if (!e.empty()) return Result<Out>::failure(Status::InvalidArgument, "solve_dare: " + e);
  detail::DareWork<W> w;
  const auto outcome = detail::solve_dare_core<Scalar>(Ad, Bd, Qd, Rd, settings, w);
  const std::complex<double> mode(static_cast<double>(outcome.mode.real()),
                                  static_cast<double>(outcome.mode.imag()));
  switch (outcome.failure) {
    case detail::DareFailure::Stabilizability:
      return Result<Out>::failure(Status::NotStabilizable,
                                  "solve_dare: (A,B) not stabilizable: eigenvalue " +
                                      detail::describe_mode(mode) +
                                      " of A (|lambda| >= 1) is uncontrollable from B");
    case detail::DareFailure::Detectability:
      return Result<Out>::failure(
          Status::NotDetectable,
          "solve_dare: eigenvalue " + detail::describe_mode(mode) +
              " of A lies on the unit circle and is unobservable from Q: no stabilizing "
              "solution exists; weight that mode in Q");
    case detail::DareFailure::Numerical:
      return Result<Out>::failure(Status::NotConverged, "solve_dare: " + outcome.detail);
    case detail::DareFailure::None:
      break;
  }
  const W returned_residual = detail::rounded_residual<Scalar>(Ad, Bd, Qd, Rd, w.P);
  std::string uncertified = detail::certificate_failure<Scalar>(w, settings);
  if (uncertified.empty()) uncertified = detail::rounding_failure<Scalar>(returned_residual);
  if (!uncertified.empty()) {
    return Result<Out>::failure(Status::NotConverged, "solve_dare: " + uncertified);
  }
  Out sol;
  sol.P = w.P.template cast<Scalar>();
  sol.K = w.K.template cast<Scalar>();
  sol.residual = static_cast<Scalar>(returned_residual);
  sol.symmetry_defect = static_cast<Scalar>(w.symmetry_defect);
  sol.min_eigenvalue_P = static_cast<Scalar>(w.min_eig);
  sol.spectral_radius = static_cast<Scalar>(w.rho);
  sol.doubling_iterations = w.doubling;
  sol.newton_steps = w.newton;
  return sol;
}

}  // namespace tiltctl
