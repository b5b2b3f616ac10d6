#pragma once

/// \file
/// Linear time-invariant state-space models: the value types that design functions take and
/// return.

#include "tiltctl/core/types.hpp"

namespace tiltctl {

/// Continuous-time model  xdot = A x + B u,  y = C x + D u.
/// \tparam Nx states, \tparam Nu inputs, \tparam Ny outputs (any may be Eigen::Dynamic).
template <class Scalar = double, int Nx = Eigen::Dynamic, int Nu = Eigen::Dynamic,
          int Ny = Eigen::Dynamic>
struct ContinuousModel {
  Matrix<Scalar, Nx, Nx> A =
      detail::unset<Matrix<Scalar, Nx, Nx>>();  ///< (Nx×Nx) state matrix [1/s]
  Matrix<Scalar, Nx, Nu> B = detail::unset<Matrix<Scalar, Nx, Nu>>();  ///< (Nx×Nu) input matrix
  Matrix<Scalar, Ny, Nx> C =
      detail::unset<Matrix<Scalar, Ny, Nx>>();  ///< (Ny×Nx) output matrix (may have zero rows)
  Matrix<Scalar, Ny, Nu> D =
      detail::unset<Matrix<Scalar, Ny, Nu>>();  ///< (Ny×Nu) feed-through (may have zero rows)
};

/// Discrete-time model  x(k+1) = A x(k) + B u(k), sampled every Ts seconds (zero-order hold
/// unless said otherwise).
template <class Scalar = double, int Nx = Eigen::Dynamic, int Nu = Eigen::Dynamic>
struct DiscreteModel {
  Matrix<Scalar, Nx, Nx> A =
      detail::unset<Matrix<Scalar, Nx, Nx>>();  ///< (Nx×Nx) state transition over one sample
  Matrix<Scalar, Nx, Nu> B =
      detail::unset<Matrix<Scalar, Nx, Nu>>();  ///< (Nx×Nu) input matrix over one sample
  Scalar Ts{0};                                 ///< sample time [s]
};

}  // namespace tiltctl
