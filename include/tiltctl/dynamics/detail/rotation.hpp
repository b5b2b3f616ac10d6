#pragma once

/// \file
/// Small rotation helpers of the dynamics module (skew matrix, elementary rotations, axis-angle).
/// Not part of the public API.

#include <cmath>

#include <Eigen/Core>

#include "tiltctl/core/types.hpp"

namespace tiltctl::detail {

/// [v]x, so that skew(v) * w == v.cross(w).
template <class Scalar>
Matrix<Scalar, 3, 3> skew(const Vector<Scalar, 3>& v) noexcept {
  Matrix<Scalar, 3, 3> S;
  S << Scalar(0), -v.z(), v.y(), v.z(), Scalar(0), -v.x(), -v.y(), v.x(), Scalar(0);
  return S;
}

/// Rot(e, q) for a unit axis e (Rodrigues): I + sin q [e]x + (1 - cos q) [e]x^2.
template <class Scalar>
Matrix<Scalar, 3, 3> axis_rotation(const Vector<Scalar, 3>& e, Scalar q) noexcept {
  const Matrix<Scalar, 3, 3> K = skew(e);
  Matrix<Scalar, 3, 3> R = Matrix<Scalar, 3, 3>::Identity();
  R.noalias() += std::sin(q) * K;
  R.noalias() += (Scalar(1) - std::cos(q)) * (K * K);
  return R;
}

/// Rz(psi), the rotation about body z (docs/model.md §2.1).
template <class Scalar>
Matrix<Scalar, 3, 3> rotation_z(Scalar psi) noexcept {
  return axis_rotation(Vector<Scalar, 3>::UnitZ().eval(), psi);
}

/// The value of pi in Scalar.
template <class Scalar>
constexpr Scalar pi() noexcept {
  return Scalar(3.14159265358979323846264338327950288L);
}

/// Degrees to radians (edges only: builders documented in degrees take radians anyway).
template <class Scalar>
constexpr Scalar deg(Scalar degrees) noexcept {
  return degrees * pi<Scalar>() / Scalar(180);
}

}  // namespace tiltctl::detail
