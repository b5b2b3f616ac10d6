#pragma once
/// \file
/// SIGINT/SIGTERM → a stop flag the run loop polls. Installed with sigaction and without
/// SA_RESTART, so a signal arriving during clock_nanosleep wakes it with EINTR and the loop
/// goes to SAFE within the period it was in. The handler only stores to sig_atomic_t
/// variables (async-signal-safe); everything else happens in the loop.
#include <cerrno>
#include <csignal>
#include <cstring>
#include <string>

#include <signal.h>

#include <tiltctl/core/result.hpp>

namespace trbc::app {

/// The stop flag: 0, or the number of the first stop signal (SIGINT, SIGTERM).
inline volatile std::sig_atomic_t g_stop_signal = 0;
/// How many stop signals arrived.
inline volatile std::sig_atomic_t g_stop_signal_count = 0;

namespace detail {
extern "C" inline void trbc_on_stop_signal(int sig) {
  if (g_stop_signal == 0) g_stop_signal = sig;
  g_stop_signal_count = g_stop_signal_count + 1;
}
}  // namespace detail

/// The flag for PosixClock / VirtualClock and the loop (non-zero: stop).
inline const volatile std::sig_atomic_t* stop_flag() noexcept { return &g_stop_signal; }

/// Clears the flag (tests; a new run in the same process).
inline void clear_stop_flag() noexcept {
  g_stop_signal = 0;
  g_stop_signal_count = 0;
}

/// Raises the flag as the handler would (tests, and the simulated bench's scripted stops).
inline void request_stop(int sig = SIGINT) noexcept { detail::trbc_on_stop_signal(sig); }

/// \designtime Installs the handler for SIGINT and SIGTERM (no SA_RESTART, all signals
/// blocked while it runs). \return true, or the sigaction error naming the signal.
inline tiltctl::Result<bool> install_stop_signals() {
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = detail::trbc_on_stop_signal;
  sigfillset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: clock_nanosleep returns EINTR
  for (const int sig : {SIGINT, SIGTERM}) {
    if (sigaction(sig, &sa, nullptr) != 0) {
      const int err = errno;
      return tiltctl::Result<bool>::failure(
          tiltctl::Status::InvalidArgument,
          std::string("cannot install the handler for ") + (sig == SIGINT ? "SIGINT" : "SIGTERM") +
              ": " + std::strerror(err));
    }
  }
  return true;
}

/// The name of a stop signal for reports ("SIGINT", "SIGTERM", "signal N").
inline std::string stop_signal_name(int sig) {
  if (sig == SIGINT) return "SIGINT";
  if (sig == SIGTERM) return "SIGTERM";
  return "signal " + std::to_string(sig);
}

}  // namespace trbc::app
