#pragma once

/// \file
/// Eigen aliases used across tiltctl. Sizes are template ints; `Eigen::Dynamic` (= -1) means
/// "sized at run time". Run-time code only ever uses fixed sizes.

#include <complex>

#include <Eigen/Core>

namespace tiltctl {

/// Column vector of N scalars.
template <class Scalar, int N>
using Vector = Eigen::Matrix<Scalar, N, 1>;

/// R×C matrix.
template <class Scalar, int R, int C>
using Matrix = Eigen::Matrix<Scalar, R, C>;

/// Dynamic-size aliases, the form design-time code computes in.
template <class Scalar>
using MatrixX = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
template <class Scalar>
using VectorX = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
template <class Scalar>
using ComplexVectorX = Eigen::Matrix<std::complex<Scalar>, Eigen::Dynamic, 1>;

namespace detail {
/// Sum of two compile-time sizes; Dynamic if either is Dynamic.
constexpr int add_sizes(int a, int b) {
  return (a == Eigen::Dynamic || b == Eigen::Dynamic) ? Eigen::Dynamic : a + b;
}
/// Blocks template argument deduction (C++20 std::type_identity_t): run-time steps deduce
/// sizes from their law or model, so vectors may be passed as Eigen expressions.
template <class T>
struct type_identity {
  using type = T;
};
template <class T>
using NonDeduced = typename type_identity<T>::type;
/// The value of a design product's matrix before it is computed: NaN-filled when fixed-size
/// (so that a failed Result never carries plausible garbage), empty when dynamic.
template <class M>
M unset() {
  if constexpr (M::SizeAtCompileTime == Eigen::Dynamic) {
    return M();
  } else {
    using Real = typename Eigen::NumTraits<typename M::Scalar>::Real;
    return M::Constant(typename M::Scalar(Eigen::NumTraits<Real>::quiet_NaN()));
  }
}
/// The common compile-time size of two, preferring a fixed one (for checked-at-setup inputs).
constexpr int common_size(int a, int b) { return a == Eigen::Dynamic ? b : a; }
}  // namespace detail

}  // namespace tiltctl
