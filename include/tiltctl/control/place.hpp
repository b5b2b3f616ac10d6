#pragma once

/// \file
/// Pole placement by state feedback, multi-input, by robust eigenstructure assignment
/// (Kautsky-Nichols-Van Dooren 1985; Tits-Yang 1996 rank-2 updates of pairs of real poles and
/// of conjugate pairs, KNV method 0 for a lone real pole, all maximising |det X|); Ackermann's
/// formula for single input as a cross-check; Luenberger observer gains by duality. See
/// docs/control.md ("place") and detail/place_eigenstructure.hpp.
///
/// All functions are design time: they may allocate, never throw, and return a verified value
/// or a status with a message saying what to fix.

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>

#include "tiltctl/control/detail/place_eigenstructure.hpp"
#include "tiltctl/control/detail/place_poles.hpp"
#include "tiltctl/core/controllability.hpp"
#include "tiltctl/core/detail/checks.hpp"
#include "tiltctl/core/result.hpp"
#include "tiltctl/core/status.hpp"
#include "tiltctl/core/types.hpp"

namespace tiltctl {

/// What the placement achieved; filled when `PlaceSettings::diagnostics` points somewhere.
template <class Scalar = double>
struct PlaceDiagnostics {
  /// 2-norm condition number of the closed-loop eigenvector matrix X (unit-norm columns,
  /// complex form). Bounds the sensitivity of every placed pole (Bauer-Fike); 1 is ideal.
  /// NaN from `place_ackermann`, which does not form X.
  Scalar condition_number = std::numeric_limits<Scalar>::quiet_NaN();
  /// Largest relative mismatch |mu - lambda| / max(1, |lambda|) between eig(A - B K) and the
  /// requested poles under the optimal matching.
  Scalar max_pole_error = std::numeric_limits<Scalar>::quiet_NaN();
  int iterations = 0;     ///< sweeps of the eigenvector update (0 for m = 1)
  bool converged = true;  ///< false when the sweeps hit `max_iterations` (the K is still verified)
};

/// Settings of `place`, `observer_gain_by_place` and `place_ackermann`.
template <class Scalar = double>
struct PlaceSettings {
  /// Cap on the sweeps over all eigenvectors. Reaching it is not an error: X is only less
  /// well conditioned than it could be, and K is still verified.
  int max_iterations = 100;
  /// A sweep that raises |det X| by less than this fraction ends the iteration.
  Scalar tolerance = std::max(Scalar(1e-10), Scalar(100) * Eigen::NumTraits<Scalar>::epsilon());
  /// Largest accepted |eig(A - B K) - requested| / max(1, |requested|) (matched optimally).
  Scalar verify_tolerance = Scalar(10) * std::sqrt(Eigen::NumTraits<Scalar>::epsilon());
  /// When non-null, receives what was achieved (also on a Singular or NotConverged failure,
  /// with the mismatch found; infinity when no gain was formed).
  PlaceDiagnostics<Scalar>* diagnostics = nullptr;
};

/// \brief Pole placement, multi-input: K with eig(A - B K) = poles.
///
/// \designtime Robust eigenstructure assignment (KNV method 0 / Tits-Yang): eigenvectors are
/// chosen to make the closed-loop eigenvector matrix well conditioned, so the placed poles are
/// insensitive to perturbations of A, B and K. The result is always verified.
///
/// \tparam DerivedA (Nx x Nx), \tparam DerivedB (Nx x Nu), \tparam DerivedP vector of Nx poles
///         of type std::complex<Scalar> (or Scalar); fixed or Eigen::Dynamic sizes.
/// \param[in] A (Nx x Nx) state matrix (continuous or discrete: poles are where you want them).
/// \param[in] B (Nx x Nu) input matrix of full column rank Nu.
/// \param[in] poles (Nx) requested closed-loop poles; complex poles in conjugate pairs; a pole
///            may be repeated at most rank(B) = Nu times.
/// \param[in] settings iteration cap, tolerances, optional diagnostics out-pointer.
/// \return (Nu x Nx) gain K, u = -K x. Failures:
///   - `Status::InvalidArgument`: sizes, non-finite entries, poles not in conjugate pairs, a pole
///     repeated more than Nu times, B rank deficient;
///   - `Status::NotStabilizable`: (A, B) not controllable (PBH), the message names the mode;
///   - `Status::Singular`: no nonsingular eigenvector matrix was found;
///   - `Status::NotConverged`: eig(A - B K) misses a requested pole by more than
///     `settings.verify_tolerance` (the message gives the mismatch).
/// \note Observer gains by duality: L = place(A', C', poles)', see `observer_gain_by_place`.
template <class DerivedA, class DerivedB, class DerivedP>
Result<Eigen::Matrix<typename DerivedA::Scalar, DerivedB::ColsAtCompileTime,
                     DerivedA::RowsAtCompileTime>>
place(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedB>& B,
      const Eigen::MatrixBase<DerivedP>& poles,
      const PlaceSettings<typename DerivedA::Scalar>& settings = {});

/// \brief Luenberger observer gain by duality: L = place(A', C', poles)'.
///
/// \designtime eig(A - L C) = poles (thesis §8.2; predictor form xhat+ = A xhat + B u +
/// L (y - C xhat)).
/// \param[in] A (Nx x Nx), \param[in] C (Ny x Nx) of full row rank, \param[in] poles (Nx).
/// \return (Nx x Ny) gain L. Failures as `place`, except that an unobservable mode gives
///   `Status::NotDetectable`.
template <class DerivedA, class DerivedC, class DerivedP>
Result<Eigen::Matrix<typename DerivedA::Scalar, DerivedA::RowsAtCompileTime,
                     DerivedC::RowsAtCompileTime>>
observer_gain_by_place(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedC>& C,
                       const Eigen::MatrixBase<DerivedP>& poles,
                       const PlaceSettings<typename DerivedA::Scalar>& settings = {});

/// \brief Ackermann's formula, single input only: k = e_n' [b, A b, ..., A^(n-1) b]^-1 phi(A),
/// phi the requested characteristic polynomial.
///
/// \designtime A cross-check for `place` (numerically poor beyond small n: it works through the
/// controllability matrix). Repeated poles are allowed. Verified like `place`, with the
/// tolerance raised to its 1/k-th power for a pole of multiplicity k (a Jordan block's
/// eigenvalues move like the k-th root of a perturbation).
/// \param[in] A (Nx x Nx), \param[in] b (Nx x 1), \param[in] poles (Nx).
/// \return (1 x Nx) gain k, u = -k x. Failures as `place`; `Status::NotStabilizable` also when
///   the controllability matrix is numerically singular.
template <class DerivedA, class DerivedB, class DerivedP>
Result<Eigen::Matrix<typename DerivedA::Scalar, 1, DerivedA::RowsAtCompileTime>> place_ackermann(
    const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedB>& b,
    const Eigen::MatrixBase<DerivedP>& poles,
    const PlaceSettings<typename DerivedA::Scalar>& settings = {});

// ------------------------------------------------------------------------------------------
// Implementation
// ------------------------------------------------------------------------------------------

namespace detail {

/// The poles as a dynamic complex column vector (accepts real or complex, row or column).
template <class Scalar, class DerivedP>
ComplexVectorX<Scalar> place_poles_as_complex(const Eigen::MatrixBase<DerivedP>& poles) {
  using P = typename DerivedP::Scalar;
  static_assert(std::is_same<P, std::complex<Scalar>>::value || std::is_same<P, Scalar>::value,
                "place: poles must be a vector of std::complex<Scalar> (or of Scalar)");
  // Column-major through any shape (a non-vector is refused later with its size).
  ComplexVectorX<Scalar> out(poles.size());
  Eigen::Index k = 0;
  for (Eigen::Index j = 0; j < poles.cols(); ++j) {
    for (Eigen::Index i = 0; i < poles.rows(); ++i) {
      out(k++) = std::complex<Scalar>(poles.derived().coeff(i, j));
    }
  }
  return out;
}

/// How messages name things: state feedback (A, B) or its dual, the observer (A, C).
struct PlaceRoles {
  bool dual = false;  ///< true: B is C' and "controllable" reads "observable"
  const char* function = "place";
};

template <class Scalar>
std::string place_describe_pole(const std::complex<Scalar>& z) {
  if (z.imag() == Scalar(0)) return format("%.6g", static_cast<double>(z.real()));
  return format("%.6g%+.6gi", static_cast<double>(z.real()), static_cast<double>(z.imag()));
}

/// Argument checks common to place and place_ackermann; empty when fine.
/// A (n x n), B (n x m) already in the primal orientation.
template <class Scalar>
Result<bool> place_check_arguments(const MatrixX<Scalar>& A, const MatrixX<Scalar>& B,
                                   const ComplexVectorX<Scalar>& poles, Eigen::Index poles_rows,
                                   Eigen::Index poles_cols, const PlaceRoles& roles,
                                   std::vector<PlacePoleBlock<Scalar>>& blocks, Scalar eps,
                                   bool allow_repeated) {
  const char* fn = roles.function;
  const char* bname = roles.dual ? "C" : "B";
  const Eigen::Index n = A.rows();
  auto fail = [](Status s, const std::string& msg) { return Result<bool>::failure(s, msg); };
  if (A.rows() != A.cols()) {
    return fail(Status::InvalidArgument,
                format("%s: A is %ldx%ld but must be square (the state matrix)", fn,
                       static_cast<long>(A.rows()), static_cast<long>(A.cols())));
  }
  if (B.rows() != n) {
    // In the dual, B = C' so B.rows() is C's column count.
    return fail(Status::InvalidArgument,
                roles.dual ? format("%s: C has %ld columns but A is %ldx%ld; C must be Ny x %ld",
                                    fn, static_cast<long>(B.rows()), static_cast<long>(n),
                                    static_cast<long>(n), static_cast<long>(n))
                           : format("%s: B has %ld rows but A is %ldx%ld; B must be %ld x Nu", fn,
                                    static_cast<long>(B.rows()), static_cast<long>(n),
                                    static_cast<long>(n), static_cast<long>(n)));
  }
  if (poles_rows != 1 && poles_cols != 1 && poles.size() != 0) {
    return fail(Status::InvalidArgument,
                format("%s: poles is %ldx%ld but must be a vector", fn,
                       static_cast<long>(poles_rows), static_cast<long>(poles_cols)));
  }
  if (poles.size() != n) {
    return fail(Status::InvalidArgument,
                format("%s: poles has %ld entries but A is %ldx%ld; give exactly one pole per "
                       "state (%ld)",
                       fn, static_cast<long>(poles.size()), static_cast<long>(n),
                       static_cast<long>(n), static_cast<long>(n)));
  }
  std::string e = check_finite("A", A);
  if (e.empty()) {
    // Name the caller's indices: in the dual B = C', so (i, j) of B is (j, i) of C.
    e = roles.dual ? check_finite("C", MatrixX<Scalar>(B.transpose())) : check_finite("B", B);
  }
  if (!e.empty()) return fail(Status::InvalidArgument, format("%s: %s", fn, e.c_str()));
  e = place_group_poles("poles", poles, blocks, eps);
  if (!e.empty()) return fail(Status::InvalidArgument, format("%s: %s", fn, e.c_str()));
  if (n == 0) return Result<bool>(true);

  const Eigen::Index m = B.cols();
  if (m == 0) {
    return fail(Status::InvalidArgument,
                roles.dual ? format("%s: C has no rows; an observer needs at least one output", fn)
                           : format("%s: B has no columns; feedback needs at least one input", fn));
  }
  Scalar ratio = Scalar(0);
  const Eigen::Index r = place_numerical_rank(B, eps, &ratio);
  if (r < m) {
    return fail(Status::InvalidArgument,
                roles.dual
                    ? format("%s: C (%ldx%ld) has rank %ld < %ld outputs (sigma_min/sigma_max = "
                             "%.3g); remove the dependent rows of C",
                             fn, static_cast<long>(m), static_cast<long>(n), static_cast<long>(r),
                             static_cast<long>(m), static_cast<double>(ratio))
                    : format("%s: B (%ldx%ld) has rank %ld < %ld inputs (sigma_min/sigma_max = "
                             "%.3g); remove the dependent columns of B",
                             fn, static_cast<long>(n), static_cast<long>(m), static_cast<long>(r),
                             static_cast<long>(m), static_cast<double>(ratio)));
  }
  std::size_t which = 0;
  const int mult = place_max_multiplicity(blocks, &which);
  if (mult > m && !allow_repeated) {
    return fail(
        Status::InvalidArgument,
        format("%s: pole %s (poles(%ld)) is repeated %d times but rank(%s) = %ld; a pole may "
               "appear at most rank(%s) times (separate the repeated poles slightly%s)",
               fn, place_describe_pole(blocks[which].lambda).c_str(),
               static_cast<long>(blocks[which].first_index), mult, bname, static_cast<long>(m),
               bname, m == 1 ? ", or use place_ackermann for single-input systems" : ""));
  }
  // Every mode must move, so the PBH test (core/controllability.hpp) runs over all of them.
  RankTolerance<Scalar> pbh_tolerance;
  pbh_tolerance.pbh = Scalar(100) * std::pow(eps, Scalar(2) / Scalar(3));
  const auto lost = uncontrollable_modes<Scalar>(
      A, B, [](std::complex<Scalar>) { return true; }, pbh_tolerance);
  if (!lost.empty()) {
    const std::complex<Scalar> mode = lost.front().eigenvalue;
    const Scalar sigma = lost.front().sigma_min;
    return fail(roles.dual ? Status::NotDetectable : Status::NotStabilizable,
                roles.dual
                    ? format("%s: (A,C) is not observable: eigenvalue %s of A is unobservable "
                             "(PBH: rank [A' - lambda I, C'] < n, relative sigma_min %.3g); "
                             "every mode must be visible in y to place the observer poles",
                             fn, place_describe_pole(mode).c_str(), static_cast<double>(sigma))
                    : format("%s: (A,B) is not controllable: eigenvalue %s of A is "
                             "uncontrollable (PBH: rank [A - lambda I, B] < n, relative "
                             "sigma_min %.3g); every mode must be reachable by u to be moved",
                             fn, place_describe_pole(mode).c_str(), static_cast<double>(sigma)));
  }
  return Result<bool>(true);
}

/// Verification: the worst matched relative pole error of A - B K (also stored in *err_out)
/// against `tolerance`, raised to the power 1/k for the largest multiplicity k when
/// `root_for_multiplicity` (Ackermann, whose repeated poles form Jordan blocks).
template <class Scalar>
Result<Scalar> place_verify(const MatrixX<Scalar>& A, const MatrixX<Scalar>& B,
                            const MatrixX<Scalar>& K,
                            const std::vector<PlacePoleBlock<Scalar>>& blocks, Scalar tolerance,
                            bool root_for_multiplicity, const PlaceRoles& roles, Scalar* err_out) {
  const Eigen::Index n = A.rows();
  if (n == 0) return Result<Scalar>(Scalar(0));
  if (!K.allFinite()) {
    return Result<Scalar>::failure(
        Status::NotConverged,
        format("%s: the computed gain is not finite (the problem is too ill conditioned)",
               roles.function));
  }
  const MatrixX<Scalar> Acl = A - B * K;
  bool ok = false;
  const ComplexVectorX<Scalar> mu = place_eigenvalues(Acl, &ok);
  if (!ok) {
    return Result<Scalar>::failure(
        Status::NotConverged,
        format("%s: could not compute the eigenvalues of the closed loop to verify it",
               roles.function));
  }
  const ComplexVectorX<Scalar> wanted = place_spectrum(blocks, n);
  Eigen::Index worst = 0;
  const Scalar err = place_matched_pole_error(mu, wanted, &worst);
  if (err_out != nullptr) *err_out = err;
  Scalar allowed = tolerance;
  if (root_for_multiplicity) {
    // A pole of multiplicity k in a single-input loop is a k x k Jordan block, whose
    // eigenvalues move like the k-th root of a perturbation; the largest cluster sets the bar.
    const int k = place_max_multiplicity(blocks, nullptr);
    allowed = std::pow(tolerance, Scalar(1) / static_cast<Scalar>(std::max(k, 1)));
  }
  if (!(err <= allowed)) {
    return Result<Scalar>::failure(
        Status::NotConverged,
        format("%s: verification failed: eig(A - %s) misses the requested pole %s by %.3g "
               "relative to max(1,|pole|) (tolerance %.3g); the problem is too ill conditioned "
               "for these poles (move them, or scale the states)",
               roles.function, roles.dual ? "L C" : "B K",
               place_describe_pole(wanted(worst)).c_str(), static_cast<double>(err),
               static_cast<double>(allowed)));
  }
  return Result<Scalar>(err);
}

/// The precision design arithmetic runs in: at least double. A float model is exact in double,
/// so computing its gain in double and rounding K once to float loses only that rounding;
/// rank and clustering decisions still use the caller's epsilon (the data is float-accurate).
template <class Scalar>
using PlaceWork = std::conditional_t<(sizeof(Scalar) < sizeof(double)), double, Scalar>;

template <class Work, class Scalar>
PlaceSettings<Work> place_work_settings(const PlaceSettings<Scalar>& s) {
  PlaceSettings<Work> w;
  w.max_iterations = s.max_iterations;
  w.tolerance = static_cast<Work>(s.tolerance);
  w.verify_tolerance = static_cast<Work>(s.verify_tolerance);
  w.diagnostics = nullptr;
  return w;
}

template <class Scalar, class Work>
void place_copy_diagnostics(const PlaceDiagnostics<Work>& from, PlaceDiagnostics<Scalar>* to) {
  if (to == nullptr) return;
  to->condition_number = static_cast<Scalar>(from.condition_number);
  to->max_pole_error = static_cast<Scalar>(from.max_pole_error);
  to->iterations = from.iterations;
  to->converged = from.converged;
}

/// place in dynamic matrices of the working precision; A (n x n), B (n x m) in the primal
/// orientation. The gain returned is exactly representable in `Scalar`, and it is that rounded
/// gain which is verified.
template <class Scalar, class Work>
Result<MatrixX<Work>> place_dynamic(const MatrixX<Work>& A, const MatrixX<Work>& B,
                                    const ComplexVectorX<Work>& poles, Eigen::Index poles_rows,
                                    Eigen::Index poles_cols, const PlaceSettings<Work>& settings,
                                    PlaceDiagnostics<Work>& diag, const PlaceRoles& roles) {
  using Out = Result<MatrixX<Work>>;
  const Work eps = static_cast<Work>(Eigen::NumTraits<Scalar>::epsilon());
  std::vector<PlacePoleBlock<Work>> blocks;
  const Result<bool> checked =
      place_check_arguments(A, B, poles, poles_rows, poles_cols, roles, blocks, eps, false);
  if (!checked.ok()) return forward_failure<MatrixX<Work>>(checked);
  const Eigen::Index n = A.rows();
  const Eigen::Index m = B.cols();
  if (settings.max_iterations < 0 || !(settings.tolerance >= Work(0)) ||
      !(settings.verify_tolerance > Work(0))) {
    return Out::failure(
        Status::InvalidArgument,
        format("%s: settings need max_iterations >= 0, tolerance >= 0 and "
               "verify_tolerance > 0 (got %d, %g, %g)",
               roles.function, settings.max_iterations, static_cast<double>(settings.tolerance),
               static_cast<double>(settings.verify_tolerance)));
  }
  if (n == 0) {
    diag = PlaceDiagnostics<Work>{Work(1), Work(0), 0, true};
    return Out(MatrixX<Work>(m, 0));
  }

  // B = [U0 U1] [Z; 0] [KNV85].
  Eigen::HouseholderQR<MatrixX<Work>> qr(B);
  const MatrixX<Work> Q = qr.householderQ();
  const MatrixX<Work> U0 = Q.leftCols(m);
  const MatrixX<Work> U1 = Q.rightCols(n - m);
  const MatrixX<Work> Z = qr.matrixQR().topRows(m).template triangularView<Eigen::Upper>();

  const PlaceEigenstructure<Work> es =
      place_assign_eigenstructure(A, U1, m, blocks, settings.max_iterations, settings.tolerance);
  diag.condition_number = es.condition_number;
  diag.iterations = es.iterations;
  diag.converged = es.converged;
  diag.max_pole_error = std::numeric_limits<Work>::infinity();

  // A - B K = X Lambda X^-1  =>  K = Z^-1 U0' (A - X Lambda X^-1)  [KNV85].
  Eigen::PartialPivLU<MatrixX<Work>> lu(es.X.transpose());
  const Work rcond = lu.rcond();
  if (!(rcond > Eigen::NumTraits<Work>::epsilon())) {
    return Out::failure(
        Status::Singular,
        format("%s: no nonsingular closed-loop eigenvector matrix was found (reciprocal "
               "condition %.3g); the requested poles cannot be placed robustly (separate "
               "repeated or clustered poles)",
               roles.function, static_cast<double>(rcond)));
  }
  const MatrixX<Work> XLambda = es.X * es.Lambda;
  const MatrixX<Work> Mcl = lu.solve(XLambda.transpose()).transpose();
  const MatrixX<Work> rhs = U0.transpose() * (A - Mcl);
  const MatrixX<Work> K = Z.template triangularView<Eigen::Upper>()
                              .solve(rhs)
                              .template cast<Scalar>()
                              .template cast<Work>();

  const Result<Work> v =
      place_verify(A, B, K, blocks, settings.verify_tolerance, false, roles, &diag.max_pole_error);
  if (!v.ok()) return forward_failure<MatrixX<Work>>(v);
  return Out(K);
}

/// Ackermann in dynamic matrices of the working precision (see place_dynamic).
template <class Scalar, class Work>
Result<MatrixX<Work>> ackermann_dynamic(const MatrixX<Work>& A, const MatrixX<Work>& b,
                                        const ComplexVectorX<Work>& poles, Eigen::Index poles_rows,
                                        Eigen::Index poles_cols,
                                        const PlaceSettings<Work>& settings,
                                        PlaceDiagnostics<Work>& diag) {
  using Out = Result<MatrixX<Work>>;
  PlaceRoles roles;
  roles.function = "place_ackermann";
  const Work eps = static_cast<Work>(Eigen::NumTraits<Scalar>::epsilon());
  if (b.cols() != 1) {
    return Out::failure(Status::InvalidArgument,
                        format("place_ackermann: b is %ldx%ld but must be a single column "
                               "(single input); use place for several inputs",
                               static_cast<long>(b.rows()), static_cast<long>(b.cols())));
  }
  if (!(settings.verify_tolerance > Work(0))) {
    return Out::failure(Status::InvalidArgument,
                        format("place_ackermann: settings.verify_tolerance must be > 0 (got %g)",
                               static_cast<double>(settings.verify_tolerance)));
  }
  std::vector<PlacePoleBlock<Work>> blocks;
  // Repeated poles are fine for Ackermann (the closed loop is then a Jordan block).
  const Result<bool> checked =
      place_check_arguments(A, b, poles, poles_rows, poles_cols, roles, blocks, eps, true);
  if (!checked.ok()) return forward_failure<MatrixX<Work>>(checked);
  const Eigen::Index n = A.rows();
  diag = PlaceDiagnostics<Work>{};
  diag.iterations = 0;
  diag.converged = true;
  if (n == 0) {
    diag.max_pole_error = Work(0);
    return Out(MatrixX<Work>(1, 0));
  }
  // Controllability matrix Wc = [b, A b, ..., A^(n-1) b].
  MatrixX<Work> Wc(n, n);
  Wc.col(0) = b.col(0);
  for (Eigen::Index j = 1; j < n; ++j) Wc.col(j) = A * Wc.col(j - 1);
  // phi(A) = prod (A - lambda I), pairs as the real quadratic A^2 - 2 Re(l) A + |l|^2 I.
  const MatrixX<Work> I = MatrixX<Work>::Identity(n, n);
  MatrixX<Work> phi = I;
  for (const auto& blk : blocks) {
    if (blk.size == 1) {
      phi = (phi * (A - blk.lambda.real() * I)).eval();
    } else {
      const MatrixX<Work> quad =
          A * A - Work(2) * blk.lambda.real() * A + std::norm(blk.lambda) * I;
      phi = (phi * quad).eval();
    }
  }
  Eigen::FullPivLU<MatrixX<Work>> lu(Wc.transpose());
  if (!lu.isInvertible()) {
    return Out::failure(Status::NotStabilizable,
                        format("place_ackermann: the controllability matrix [b, A b, ...] is "
                               "numerically singular (rank %ld < %ld); (A,b) is not "
                               "controllable",
                               static_cast<long>(lu.rank()), static_cast<long>(n)));
  }
  VectorX<Work> en = VectorX<Work>::Zero(n);
  en(n - 1) = Work(1);
  const VectorX<Work> w = lu.solve(en);  // Wc' w = e_n
  const MatrixX<Work> k = (w.transpose() * phi).template cast<Scalar>().template cast<Work>();
  const Result<Work> v =
      place_verify(A, b, k, blocks, settings.verify_tolerance, true, roles, &diag.max_pole_error);
  if (!v.ok()) return forward_failure<MatrixX<Work>>(v);
  return Out(k);
}

}  // namespace detail

template <class DerivedA, class DerivedB, class DerivedP>
Result<Eigen::Matrix<typename DerivedA::Scalar, DerivedB::ColsAtCompileTime,
                     DerivedA::RowsAtCompileTime>>
place(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedB>& B,
      const Eigen::MatrixBase<DerivedP>& poles,
      const PlaceSettings<typename DerivedA::Scalar>& settings) {
  using Scalar = typename DerivedA::Scalar;
  using Work = detail::PlaceWork<Scalar>;
  using Gain = Eigen::Matrix<Scalar, DerivedB::ColsAtCompileTime, DerivedA::RowsAtCompileTime>;
  static_assert(std::is_same<Scalar, typename DerivedB::Scalar>::value,
                "place: A and B must have the same scalar type");
  static_assert(!Eigen::NumTraits<Scalar>::IsComplex, "place: A and B must be real");
  const MatrixX<Work> Aw = A.template cast<Work>();
  const MatrixX<Work> Bw = B.template cast<Work>();
  const ComplexVectorX<Work> p =
      detail::place_poles_as_complex<Scalar>(poles).template cast<std::complex<Work>>();
  PlaceDiagnostics<Work> diag;
  const auto r = detail::place_dynamic<Scalar>(Aw, Bw, p, poles.rows(), poles.cols(),
                                               detail::place_work_settings<Work>(settings), diag,
                                               detail::PlaceRoles{});
  detail::place_copy_diagnostics(diag, settings.diagnostics);
  if (!r.ok()) return detail::forward_failure<Gain>(r);
  return Result<Gain>(Gain(r.value().template cast<Scalar>()));
}

template <class DerivedA, class DerivedC, class DerivedP>
Result<Eigen::Matrix<typename DerivedA::Scalar, DerivedA::RowsAtCompileTime,
                     DerivedC::RowsAtCompileTime>>
observer_gain_by_place(const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedC>& C,
                       const Eigen::MatrixBase<DerivedP>& poles,
                       const PlaceSettings<typename DerivedA::Scalar>& settings) {
  using Scalar = typename DerivedA::Scalar;
  using Work = detail::PlaceWork<Scalar>;
  using Gain = Eigen::Matrix<Scalar, DerivedA::RowsAtCompileTime, DerivedC::RowsAtCompileTime>;
  static_assert(std::is_same<Scalar, typename DerivedC::Scalar>::value,
                "observer_gain_by_place: A and C must have the same scalar type");
  static_assert(!Eigen::NumTraits<Scalar>::IsComplex, "observer_gain_by_place: A, C must be real");
  // Duality: eig(A - L C) = eig(A' - C' L'), so L' = place(A', C', poles).
  const MatrixX<Work> At = A.transpose().template cast<Work>();
  const MatrixX<Work> Ct = C.transpose().template cast<Work>();
  const ComplexVectorX<Work> p =
      detail::place_poles_as_complex<Scalar>(poles).template cast<std::complex<Work>>();
  detail::PlaceRoles roles;
  roles.dual = true;
  roles.function = "observer_gain_by_place";
  PlaceDiagnostics<Work> diag;
  const auto r =
      detail::place_dynamic<Scalar>(At, Ct, p, poles.rows(), poles.cols(),
                                    detail::place_work_settings<Work>(settings), diag, roles);
  detail::place_copy_diagnostics(diag, settings.diagnostics);
  if (!r.ok()) return detail::forward_failure<Gain>(r);
  return Result<Gain>(Gain(r.value().transpose().template cast<Scalar>()));
}

template <class DerivedA, class DerivedB, class DerivedP>
Result<Eigen::Matrix<typename DerivedA::Scalar, 1, DerivedA::RowsAtCompileTime>> place_ackermann(
    const Eigen::MatrixBase<DerivedA>& A, const Eigen::MatrixBase<DerivedB>& b,
    const Eigen::MatrixBase<DerivedP>& poles,
    const PlaceSettings<typename DerivedA::Scalar>& settings) {
  using Scalar = typename DerivedA::Scalar;
  using Work = detail::PlaceWork<Scalar>;
  using Gain = Eigen::Matrix<Scalar, 1, DerivedA::RowsAtCompileTime>;
  static_assert(std::is_same<Scalar, typename DerivedB::Scalar>::value,
                "place_ackermann: A and b must have the same scalar type");
  static_assert(!Eigen::NumTraits<Scalar>::IsComplex, "place_ackermann: A, b must be real");
  const MatrixX<Work> Aw = A.template cast<Work>();
  const MatrixX<Work> bw = b.template cast<Work>();
  const ComplexVectorX<Work> p =
      detail::place_poles_as_complex<Scalar>(poles).template cast<std::complex<Work>>();
  PlaceDiagnostics<Work> diag;
  const auto r = detail::ackermann_dynamic<Scalar>(
      Aw, bw, p, poles.rows(), poles.cols(), detail::place_work_settings<Work>(settings), diag);
  detail::place_copy_diagnostics(diag, settings.diagnostics);
  if (!r.ok()) return detail::forward_failure<Gain>(r);
  return Result<Gain>(Gain(r.value().template cast<Scalar>()));
}

}  // namespace tiltctl
