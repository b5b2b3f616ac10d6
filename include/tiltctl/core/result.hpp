#pragma once

/// \file
/// `Result<T>`: the value of a design-time function, its status and a message that tells the
/// user what to fix. The library never throws; this is how it reports failure.

#include <cstdarg>
#include <cstdio>
#include <string>
#include <utility>

#include "tiltctl/core/status.hpp"

namespace tiltctl {

/// Value + status + message, in the spirit of `std::expected` (C++17 has none).
///
/// A failed result holds a default-constructed `T`; `value()` must only be read when `ok()`.
/// Results are produced at design time, so the message may allocate.
template <class T>
class Result {
 public:
  /// A successful result holding `value`.
  Result(T value) : value_(std::move(value)) {}  // NOLINT(google-explicit-constructor)

  /// A failed result; `status` must not be `Status::Ok`.
  static Result failure(Status status, std::string message) {
    return Result(status, std::move(message));
  }

  /// True when the status is `Status::Ok`.
  bool ok() const noexcept { return status_ == Status::Ok; }
  /// What happened.
  Status status() const noexcept { return status_; }
  /// Never null: what was wrong and where ("" when ok).
  const char* message() const noexcept { return message_.c_str(); }
  /// \pre ok()
  const T& value() const { return value_; }
  /// \pre ok()
  T& value() { return value_; }

 private:
  // The failure constructor: T{} is built in place, never moved from (a fixed-size Eigen
  // member of T is uninitialised, and moving it trips -Wmaybe-uninitialized).
  Result(Status status, std::string message)
      : value_{}, status_(status), message_(std::move(message)) {}

  T value_;
  Status status_ = Status::Ok;
  std::string message_;
};

namespace detail {

/// printf-style formatting into a std::string (design time only).
#if defined(__GNUC__)
__attribute__((format(printf, 1, 2)))
#endif
inline std::string
format(const char* fmt, ...) {
  va_list args;
  va_start(args, fmt);
  va_list copy;
  va_copy(copy, args);
  const int n = std::vsnprintf(nullptr, 0, fmt, copy);
  va_end(copy);
  std::string out;
  if (n > 0) {
    out.resize(static_cast<std::size_t>(n) + 1);
    std::vsnprintf(&out[0], out.size(), fmt, args);
    out.resize(static_cast<std::size_t>(n));
  }
  va_end(args);
  return out;
}

/// A failed Result<T> with a formatted message, converting from another Result's failure.
template <class T, class U>
Result<T> forward_failure(const Result<U>& failed, const std::string& context = {}) {
  return Result<T>::failure(failed.status(), context.empty() ? std::string(failed.message())
                                                             : context + ": " + failed.message());
}

/// A failed Result<T> from another one whose message starts with "<from>: ", relabelled
/// "<to>: " so that the user reads the name of the function they called.
template <class T, class U>
Result<T> relabel_failure(const Result<U>& failed, const char* from, const char* to) {
  std::string msg = failed.message();
  const std::string prefix = std::string(from) + ": ";
  if (msg.compare(0, prefix.size(), prefix) == 0) msg.erase(0, prefix.size());
  return Result<T>::failure(failed.status(), std::string(to) + ": " + msg);
}

}  // namespace detail
}  // namespace tiltctl
