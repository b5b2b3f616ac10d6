#pragma once

/// \file
/// Run-time LQR law  u = u_trim - K (x - x_ref): fixed size, noexcept, no allocation.

#include <cmath>

#include "tiltctl/core/detail/checks.hpp"
#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"

namespace tiltctl {

/// The fixed-size state-feedback law built once from a design (`LqrGains::K` or any K).
template <class Scalar, int Nx, int Nu>
struct LqrLaw {
  static_assert(Nx > 0 && Nu > 0, "run-time laws have compile-time sizes");
  Matrix<Scalar, Nu, Nx> K = Matrix<Scalar, Nu, Nx>::Zero();  ///< (Nu×Nx) gain
  Vector<Scalar, Nu> u_trim = Vector<Scalar, Nu>::Zero();     ///< (Nu) input at the trim point
};

/// Builds the run-time law from a gain of any size type, refusing wrong dimensions.
/// \param K (Nu×Nx), \param u_trim (Nu) input at the operating point (default zero).
/// \note Design time (set-up): checks sizes and finiteness once, so `lqr_step` need not.
template <int Nx, int Nu, class DerivedK>
Result<LqrLaw<typename DerivedK::Scalar, Nx, Nu>> make_lqr_law(
    const Eigen::MatrixBase<DerivedK>& K, const Vector<typename DerivedK::Scalar, Nu>& u_trim =
                                              Vector<typename DerivedK::Scalar, Nu>::Zero()) {
  using Out = LqrLaw<typename DerivedK::Scalar, Nx, Nu>;
  std::string e = detail::check_size("K", K, Nu, Nx, "Nu x Nx of the law");
  if (e.empty()) e = detail::check_finite("K", K);
  if (e.empty()) e = detail::check_finite("u_trim", u_trim);
  if (!e.empty()) return Result<Out>::failure(Status::InvalidArgument, "make_lqr_law: " + e);
  Out law;
  law.K = K;
  law.u_trim = u_trim;
  return law;
}

/// u = u_trim - K (x - x_ref).
///
/// \param x (Nx) measured or estimated state, \param x_ref (Nx) state reference,
/// \param[out] u (Nu) input.
/// \return `Ok`; `InvalidArgument` when x or x_ref has a non-finite entry, in which case u is
///         set to u_trim (the safe fallback: hold the operating point) and must be flagged.
/// \note Run time: noexcept, no allocation, Nu·Nx multiply-adds.
template <class Scalar, int Nx, int Nu>
Status lqr_step(const LqrLaw<Scalar, Nx, Nu>& law, const detail::NonDeduced<Vector<Scalar, Nx>>& x,
                const detail::NonDeduced<Vector<Scalar, Nx>>& x_ref,
                Vector<Scalar, Nu>& u) noexcept {
  if (!x.allFinite() || !x_ref.allFinite()) {
    u = law.u_trim;
    return Status::InvalidArgument;
  }
  u = law.u_trim;
  u.noalias() -= law.K * (x - x_ref);
  return Status::Ok;
}

}  // namespace tiltctl
