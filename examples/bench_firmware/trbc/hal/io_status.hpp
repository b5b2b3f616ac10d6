#pragma once
/// \file
/// The outcome of one run-time I/O call. Run-time calls cannot allocate, so the error is the
/// errno of the failing system call (or the simulated one) and a static text naming the
/// operation; the caller decides what a fault means (count it, retry, stop safely).
#include <cerrno>

namespace trbc::hal {

/// 0 or an errno value, and what was being done (a string literal, never freed).
struct IoStatus {
  int error = 0;           ///< errno of the failing call; 0 = success
  const char* what = "";   ///< the operation, e.g. "write duty_cycle"

  constexpr bool ok() const noexcept { return error == 0; }
  static constexpr IoStatus success() noexcept { return {}; }
  static constexpr IoStatus failure(int err, const char* op) noexcept {
    return {err != 0 ? err : EIO, op};
  }
};

}  // namespace trbc::hal
