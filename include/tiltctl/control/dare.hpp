#pragma once

/// \file
/// Discrete algebraic Riccati equation, optionally with a cross term S (cost x'Qx + u'Ru +
/// 2x'Su, as MATLAB/Octave `dare`/`dlqr` with N):
///   P = A'PA − (A'PB + S)(R + B'PB)^-1 (B'PA + S') + Q,     K = (R + B'PB)^-1 (B'PA + S'),
/// solved on the balanced system by the structure-preserving doubling algorithm (SDA), refined
/// by Newton–Kleinman steps, and always certified before it is returned (docs/control.md).

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "tiltctl/control/detail/dare_certificate.hpp"
#include "tiltctl/control/detail/dare_solver.hpp"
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
  int max_newton_steps = 4;       ///< Newton–Kleinman polish steps (each one Stein solve); the
                                  ///< fallback for unstable modes Q does not see allows 4x + 8
  int max_stein_iterations = 64;  ///< Smith doubling steps per Stein solve
  /// Doubling stops when ||H(k+1) - H(k)|| <= tolerance ||H(k+1)||.
  Scalar tolerance = Scalar(8) * Eigen::NumTraits<Scalar>::epsilon();
  /// Certificate: largest accepted relative residual and relative Newton correction (see
  /// DareSolution). The solve runs in double also for float (see DesignScalar), so the bound
  /// is double's; the P returned to a float caller must meet sqrt(eps) of float.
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
      detail::unset<Matrix<Scalar, Nu, Nx>>();  ///< (Nu×Nx) gain (R + B'PB)^-1 (B'PA + S'); u = -K
                                                ///< x
  /// ||Res(P)||_F / (||J||_F + ||Acl'P Acl||_F + ||P||_F) of the returned P (for float: after
  /// rounding to float), Res in closed-loop form, J = [I; -K]'[Q S; S' R][I; -K]
  Scalar residual{0};
  /// ||X||_F / ||P||_F of the Newton correction X - Acl'X Acl = Res(P) of the returned P: a
  /// first-order estimate of the relative error of P
  Scalar correction{0};
  Scalar symmetry_defect{0};   ///< ||P - P'||_max / max(1, ||P||_max) before symmetrisation
  Scalar min_eigenvalue_P{0};  ///< smallest eigenvalue of P
  Scalar spectral_radius{0};   ///< of A - B K; < 1
  int doubling_iterations{0};  ///< SDA iterations used
  int newton_steps{0};         ///< Newton–Kleinman steps accepted
};

namespace detail {

inline std::string describe_mode(std::complex<double> l) {
  return l.imag() == 0.0 ? format("%.6g", l.real())
                         : format("%.6g%+.6gi (and its conjugate)", l.real(), l.imag());
}

/// Names of the DARE arguments as the caller knows them (design_lqe passes its own).
struct DareNames {
  const char* A = "A";
  const char* B = "B";
  const char* Q = "Q";
  const char* R = "R";
  const char* S = "S";
};

/// Checks the arguments of a DARE-based design; empty string when fine. S may be empty (no
/// cross term); otherwise n×m, finite, and [Q S; S' R] must be positive semidefinite.
template <class Scalar>
std::string check_dare_arguments(const MatrixX<Scalar>& A, const MatrixX<Scalar>& B,
                                 const MatrixX<Scalar>& Q, const MatrixX<Scalar>& R,
                                 const MatrixX<Scalar>& S = {}, const DareNames& names = {}) {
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
  if (S.size() == 0) return {};
  if (!(e = check_size(names.S, S, n, B.cols(), "one row per state, one column per input"))
           .empty() ||
      !(e = check_finite(names.S, S)).empty()) {
    return e;
  }
  MatrixX<Scalar> J(n + B.cols(), n + B.cols());
  J << Q, S, S.transpose(), R;
  // Decided on the Jacobi-scaled J (units of x and u cannot matter), reported for J itself.
  const MatrixX<Scalar> Js = jacobi_scaled(J);
  const double lmin = static_cast<double>(min_symmetric_eigenvalue(J));
  const double scale = std::max(1e-300, static_cast<double>(Js.cwiseAbs().maxCoeff()));
  const double tol = 100.0 * static_cast<double>(Eigen::NumTraits<Scalar>::epsilon());
  if (static_cast<double>(min_symmetric_eigenvalue(Js)) < -tol * scale) {
    return format(
        "[%s %s; %s' %s] is not positive semidefinite (smallest eigenvalue %.6g): the cross "
        "term %s is too large for the weights %s and %s",
        names.Q, names.S, names.S, names.R, lmin, names.S, names.Q, names.R);
  }
  return {};
}

/// Solved and certified, in working precision; `message` is empty on success.
template <class W>
struct CertifiedDare {
  DareOutcome<W> outcome;
  DareWork<W> work;
  DareCertificate<W> returned;  ///< certificate of P rounded to the caller's scalar
  std::string message;
};

/// Solves the checked DARE `d` and certifies the P that is returned (rounded to Scalar).
template <class Scalar, class W>
CertifiedDare<W> solve_and_certify(const DareData<W>& d, const DareSettings<Scalar>& s) {
  CertifiedDare<W> c;
  c.outcome = solve_dare_core(d, s, c.work);
  if (c.outcome.failure != DareFailure::None) return c;
  const W eps_s = W(Eigen::NumTraits<Scalar>::epsilon());
  const DareCertificate<W> working = certify(d, c.work.P, s.max_stein_iterations);
  c.message = certificate_failure(working, W(s.max_residual), eps_s);
  if (!c.message.empty()) return c;
  const MatrixX<W> P = symmetrized(c.work.P);
  const MatrixX<W> Pr = P.template cast<Scalar>().template cast<W>();
  c.returned = Pr == P ? working : certify(d, Pr, s.max_stein_iterations);
  c.returned.symmetry_defect = working.symmetry_defect;
  c.message = certificate_failure(c.returned, std::sqrt(eps_s), eps_s);
  if (!c.message.empty()) c.message = "rounded to the requested scalar: " + c.message;
  c.work.P = P;
  c.work.K = working.K;
  return c;
}

template <class Scalar, class W>
DareData<W> dare_data(const MatrixX<Scalar>& A, const MatrixX<Scalar>& B, const MatrixX<Scalar>& Q,
                      const MatrixX<Scalar>& R, const MatrixX<Scalar>& S) {
  DareData<W> d;
  d.A = A.template cast<W>();
  d.B = B.template cast<W>();
  d.Q = symmetrized(MatrixX<W>(Q.template cast<W>()));
  d.R = symmetrized(MatrixX<W>(R.template cast<W>()));
  d.S = S.size() == 0 ? MatrixX<W>::Zero(A.rows(), B.cols()) : MatrixX<W>(S.template cast<W>());
  return d;
}

/// solve_dare with the cross term given as a dynamic matrix (empty: none).
template <class Out, class Scalar>
Result<Out> solve_dare_impl(const MatrixX<Scalar>& A, const MatrixX<Scalar>& B,
                            const MatrixX<Scalar>& Q, const MatrixX<Scalar>& R,
                            const MatrixX<Scalar>& S, const DareSettings<Scalar>& settings) {
  using W = DesignScalar<Scalar>;
  std::string e = check_dare_arguments(A, B, Q, R, S);
  if (!e.empty()) return Result<Out>::failure(Status::InvalidArgument, "solve_dare: " + e);
  const auto c = solve_and_certify<Scalar>(dare_data<Scalar, W>(A, B, Q, R, S), settings);
  const std::complex<double> mode(static_cast<double>(c.outcome.mode.real()),
                                  static_cast<double>(c.outcome.mode.imag()));
  switch (c.outcome.failure) {
    case DareFailure::Stabilizability:
      return Result<Out>::failure(Status::NotStabilizable,
                                  "solve_dare: (A,B) not stabilizable: eigenvalue " +
                                      describe_mode(mode) +
                                      " of A (|lambda| >= 1) is uncontrollable from B");
    case DareFailure::Detectability:
      return Result<Out>::failure(
          Status::NotDetectable, "solve_dare: eigenvalue " + describe_mode(mode) + " of A" +
                                     (S.size() == 0 ? std::string() : std::string(" - B R^-1 S'")) +
                                     " lies on the unit circle and is unobservable from Q" +
                                     (S.size() == 0 ? std::string() : std::string(" - S R^-1 S'")) +
                                     ": no stabilizing solution exists; weight that mode in Q");
    case DareFailure::Numerical:
      return Result<Out>::failure(Status::NotConverged, "solve_dare: " + c.outcome.detail);
    case DareFailure::None:
      break;
  }
  if (!c.message.empty())
    return Result<Out>::failure(Status::NotConverged, "solve_dare: " + c.message);
  Out sol;
  sol.P = c.work.P.template cast<Scalar>();
  sol.K = c.work.K.template cast<Scalar>();
  sol.residual = static_cast<Scalar>(c.returned.residual);
  sol.correction = static_cast<Scalar>(c.returned.correction);
  sol.symmetry_defect = static_cast<Scalar>(c.returned.symmetry_defect);
  sol.min_eigenvalue_P = static_cast<Scalar>(c.returned.min_eig);
  sol.spectral_radius = static_cast<Scalar>(c.returned.rho);
  sol.doubling_iterations = c.work.doubling;
  sol.newton_steps = c.work.newton;
  return sol;
}

}  // namespace detail

/// Solves the discrete algebraic Riccati equation for its stabilizing solution.
///
///   P = A'PA - A'PB (R + B'PB)^-1 B'PA + Q,    K = (R + B'PB)^-1 B'PA
///
/// \param A (Nx×Nx), \param B (Nx×Nu), \param Q (Nx×Nx) symmetric ⪰ 0, \param R (Nu×Nu) ≻ 0.
/// \return P, K and the certificate (residual, Newton correction, P ⪰ 0, spectral radius of
///   A − BK). `InvalidArgument` for wrong sizes, non-finite entries, Q not ⪰ 0 or R not ≻ 0;
///   `NotStabilizable` when a mode with |λ| ≥ 1 cannot be moved by B;
///   `NotDetectable` when a mode on the unit circle is invisible to Q;
///   `NotConverged` when the result fails its certificate. Never returns an unverified P.
/// \note Design time. float inputs are solved and certified in double, then rounded to float.
///   A diagonal change of units (x = T x', u = Tu u') gives P' = T P T, K' = Tu^-1 K T.
template <class DerivedA, class DerivedB, class DerivedQ, class DerivedR>
Result<DareSolution<typename DerivedA::Scalar, DerivedA::RowsAtCompileTime,
                    DerivedB::ColsAtCompileTime>>
solve_dare(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedB>& B,
           const Eigen::MatrixBase<DerivedQ>& Q, const Eigen::MatrixBase<DerivedR>& R,
           const DareSettings<typename DerivedA::Scalar>& settings = {}) {
  using Scalar = typename DerivedA::Scalar;
  using Out = DareSolution<Scalar, DerivedA::RowsAtCompileTime, DerivedB::ColsAtCompileTime>;
  return detail::solve_dare_impl<Out, Scalar>(A, B, Q, R, MatrixX<Scalar>(), settings);
}

/// The DARE with a cross term S (Nx×Nu): stage cost x'Qx + u'Ru + 2x'Su, as MATLAB/Octave
/// `dlqr(A, B, Q, R, N)` with N = S:
///
///   P = A'PA - (A'PB + S)(R + B'PB)^-1 (B'PA + S') + Q,    K = (R + B'PB)^-1 (B'PA + S').
///
/// \return as the 4-argument form; `InvalidArgument` also when [Q S; S' R] is not positive
///   semidefinite (the message gives its smallest eigenvalue). Existence is tested on the
///   equivalent problem without cross term (A - B R^-1 S', Q - S R^-1 S').
template <class DerivedA, class DerivedB, class DerivedQ, class DerivedR, class DerivedS>
Result<DareSolution<typename DerivedA::Scalar, DerivedA::RowsAtCompileTime,
                    DerivedB::ColsAtCompileTime>>
solve_dare(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedB>& B,
           const Eigen::MatrixBase<DerivedQ>& Q, const Eigen::MatrixBase<DerivedR>& R,
           const Eigen::MatrixBase<DerivedS>& S,
           const DareSettings<typename DerivedA::Scalar>& settings = {}) {
  using Scalar = typename DerivedA::Scalar;
  using Out = DareSolution<Scalar, DerivedA::RowsAtCompileTime, DerivedB::ColsAtCompileTime>;
  if (S.size() == 0) {
    return Result<Out>::failure(Status::InvalidArgument,
                                "solve_dare: S is empty; for no cross term use the "
                                "4-argument form (or pass a zero Nx x Nu S)");
  }
  return detail::solve_dare_impl<Out, Scalar>(A, B, Q, R, MatrixX<Scalar>(S), settings);
}

/// The certificate of a candidate P for the DARE with cross term S (pass a zero S for none),
/// computed in double (or long double for long double input): every figure that `solve_dare`
/// bounds before it returns P. `ok` when all bounds hold at `settings.max_residual`.
template <class Scalar = double>
struct DareCheck {
  bool ok = false;
  double residual{0};          ///< as DareSolution::residual
  double correction{0};        ///< as DareSolution::correction
  double min_eigenvalue_P{0};  ///< smallest eigenvalue of (P + P')/2
  double spectral_radius{0};   ///< of A - B K(P)
  std::string failure;         ///< empty when ok, else the first bound that failed
};

/// Checks a candidate P against the DARE (A, B, Q, R, S) (dimensions as solve_dare's).
template <class DA, class DB, class DQ, class DR, class DS, class DP>
DareCheck<typename DA::Scalar> certify_dare(
    const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B, const Eigen::MatrixBase<DQ>& Q,
    const Eigen::MatrixBase<DR>& R, const Eigen::MatrixBase<DS>& S, const Eigen::MatrixBase<DP>& P,
    const DareSettings<typename DA::Scalar>& settings = {}) {
  using Scalar = typename DA::Scalar;
  using W = detail::DesignScalar<Scalar>;
  DareCheck<Scalar> out;
  out.failure = detail::check_dare_arguments<Scalar>(A, B, Q, R, S);
  if (out.failure.empty()) out.failure = detail::check_size("P", P, A.rows(), A.rows(), "Nx x Nx");
  if (!out.failure.empty()) return out;
  const auto d = detail::dare_data<Scalar, W>(A, B, Q, R, S);
  const auto c =
      detail::certify(d, MatrixX<W>(P.template cast<W>()), settings.max_stein_iterations);
  out.residual = static_cast<double>(c.residual);
  out.correction = static_cast<double>(c.correction);
  out.min_eigenvalue_P = static_cast<double>(c.min_eig);
  out.spectral_radius = static_cast<double>(c.rho);
  out.failure = detail::certificate_failure(c, W(settings.max_residual),
                                            W(Eigen::NumTraits<Scalar>::epsilon()));
  out.ok = out.failure.empty();
  return out;
}

}  // namespace tiltctl
