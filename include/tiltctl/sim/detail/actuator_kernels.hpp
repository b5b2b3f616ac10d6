#pragma once

/// \file
/// Per-channel kernels of sim/actuators.hpp (clamp, rate limit, quantise) and the checks of its
/// set-up functions, shared by the elements and the chain.

#include <cmath>
#include <string>

#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"

// Per-channel kernels shared by the elements and the chain (in tiltctl::detail: a
// tiltctl::sim::detail would hide it from sim code).
namespace tiltctl::detail {
template <class Scalar>
Scalar actuator_clamp(Scalar u, Scalar lo, Scalar hi) noexcept {
  return u < lo ? lo : (u > hi ? hi : u);
}
template <class Scalar>
Scalar actuator_rate_limit(Scalar u, Scalar prev, Scalar delta, bool& limited) noexcept {
  // Compare the change, but return u itself when within the limit: prev + (u − prev) may
  // differ from u in the last bit.
  const Scalar d = u - prev;
  if (d > delta || d < -delta) {
    limited = true;
    return d > delta ? prev + delta : prev - delta;
  }
  return u;
}
template <class Scalar>
Scalar actuator_quantize(Scalar u, Scalar step) noexcept {
  return step > Scalar(0) ? step * std::round(u / step) : u;
}
template <class D, int N>  // set-up inputs are fixed-size N×1 vector expressions
constexpr void actuator_require_vector() noexcept {
  static_assert(D::ColsAtCompileTime == 1 && D::RowsAtCompileTime == N && N > 0,
                "actuator parameters are N x 1 vectors of one compile-time size N");
}
/// "" or the message for the first entry of v that `bad` refuses.
template <class Scalar, int N, class Bad>
std::string actuator_check(const char* name, const Vector<Scalar, N>& v, Bad bad,
                           const char* rule) {
  for (int i = 0; i < N; ++i) {
    if (bad(v(i))) {
      return format("%s(%d) = %g must be %s", name, i, static_cast<double>(v(i)), rule);
    }
  }
  return {};
}
}  // namespace tiltctl::detail
