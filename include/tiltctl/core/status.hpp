#pragma once

/// \file
/// The one status enum shared by design-time results and run-time steps.

#include <cstdint>

namespace tiltctl {

/// Outcome of a design-time function or a run-time step.
///
/// Design-time functions carry it inside a `Result<T>` together with a message; run-time
/// steps return it directly (they are `noexcept` and never print).
enum class Status : std::uint8_t {
  Ok,               ///< success; the value is valid and verified
  InvalidArgument,  ///< wrong sizes, non-finite entries, weights of the wrong sign, ...
  NotStabilizable,  ///< a mode that must move (|lambda| >= 1) cannot be reached by the input
  NotDetectable,    ///< a mode on the unit circle is invisible to the weight or the output
  Singular,         ///< a matrix that must be inverted is (numerically) singular
  NotConverged,     ///< an iteration hit its cap or its result failed verification
  Infeasible,       ///< constraints cannot all hold (QP, MPC)
  MaxIterations,    ///< the iteration cap was hit; the best point so far is kept
  Cycling,          ///< the active-set method cycled, even after refactorisation
  NonConvex,        ///< a Hessian or weight that must be positive definite is not
};

/// The enumerator's name ("Ok", "InvalidArgument", ...); never null.
constexpr const char* to_string(Status status) noexcept {
  switch (status) {
    case Status::Ok:
      return "Ok";
    case Status::InvalidArgument:
      return "InvalidArgument";
    case Status::NotStabilizable:
      return "NotStabilizable";
    case Status::NotDetectable:
      return "NotDetectable";
    case Status::Singular:
      return "Singular";
    case Status::NotConverged:
      return "NotConverged";
    case Status::Infeasible:
      return "Infeasible";
    case Status::MaxIterations:
      return "MaxIterations";
    case Status::Cycling:
      return "Cycling";
    case Status::NonConvex:
      return "NonConvex";
  }
  return "Unknown";
}

}  // namespace tiltctl
