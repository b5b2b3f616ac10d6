#pragma once

/// \file
/// What a bench controller reads and reports each sample.

#include <limits>

#include "tiltctl/bench/plant.hpp"
#include "tiltctl/core/status.hpp"

namespace tiltctl::bench {

/// One sample of the bench's sensors, in eq 5.38's order.
template <class Scalar = double>
struct BenchMeasurement {
  /// (6) [θ1 θ2 θ4 θ̇1 θ̇2 θ̇4]: encoders on θ1 and θ2, the IMU's angle filter on θ4 [rad, rad/s]
  Vector<Scalar, 6> y = Vector<Scalar, 6>::Zero();
  /// (4) [αef1 α̇ef1 αef2 α̇ef2], the servo states. The bench cannot measure them (§8.2); only a
  /// simulation can fill them in, for the "full state" variant of the decoupled controller.
  /// NaN when unknown.
  Vector<Scalar, 4> tilt_state =
      Vector<Scalar, 4>::Constant(std::numeric_limits<Scalar>::quiet_NaN());
};

/// The references a bench controller tracks.
template <class Scalar = double>
struct BenchReference {
  Scalar theta1{0};  ///< lateral position [rad]
  Scalar theta2{0};  ///< vertical position [rad]
};

/// What one controller step produced.
template <class Scalar = double>
struct ControlReport {
  BenchCommand<Scalar> u = BenchCommand<Scalar>::Zero();  ///< absolute [f1 f2 α1 α2] [N, rad]
  /// Ok, or why a safe value replaced part of u: InvalidArgument for a non-finite measurement
  /// (the laws hold their trim), or the QP's failure (the MPC holds its clipped previous tilt).
  Status status = Status::Ok;
  bool fallback = false;  ///< the MPC applied its fallback this sample
  int qp_iterations = 0;  ///< active-set iterations of the MPC's QP (0 without an MPC)
};

}  // namespace tiltctl::bench
