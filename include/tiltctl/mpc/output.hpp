#pragma once

/// \file
/// `MpcOutput<Scalar, Nus>`: what one run-time MPC step decided and how (applied input, QP
/// status, iterations, fallback flag). Filled by `Mpc::step` (mpc/controller.hpp).

#include "tiltctl/core/status.hpp"
#include "tiltctl/core/types.hpp"

namespace tiltctl::mpc {

/// The result of one `Mpc::step`. A fallback is never silent: `fallback` is set and `status`
/// says why (the QP's failure, or InvalidArgument for a non-finite or mis-sized input).
/// \tparam Nus number of inputs m (or Eigen::Dynamic: sized once by Mpc::setup)
template <class Scalar, int Nus>
struct MpcOutput {
  /// (m) MPC input to apply at time k: u(k) = u(k-1) + du*(k|k) (thesis eq 8.33), or the
  /// fallback. With an inner loop the actuator receives u_t = u - K_inner x(k).
  Vector<Scalar, Nus> u = tiltctl::detail::unset<Vector<Scalar, Nus>>();
  /// (m) u - u(k-1).
  Vector<Scalar, Nus> du = tiltctl::detail::unset<Vector<Scalar, Nus>>();
  /// Ok when u is the QP's first move; otherwise why the fallback was applied.
  Status status = Status::InvalidArgument;
  /// Status of the QP solve (InvalidArgument also when the QP was not called).
  Status qp_status = Status::InvalidArgument;
  /// Active-set iterations of the QP solve (0 when it was not called).
  int iterations = 0;
  /// True when u is the fallback: u(k-1) clipped into the admissible input box (and, with
  /// applied-increment bounds, first into the box around the previous applied input).
  bool fallback = true;
  /// QP objective 1/2 z'Hz + f'z at the solution (the cost J minus a term independent of dU).
  Scalar objective = Scalar(0);
  /// Largest soft-constraint slack (0 without soft constraints, or when they all hold).
  Scalar max_slack = Scalar(0);
};

}  // namespace tiltctl::mpc
