#pragma once
/// \file
/// Real-time set-up of the process before the loop (docs/board.md §4): SCHED_FIFO at a given
/// priority and mlockall(MCL_CURRENT | MCL_FUTURE) with a pre-faulted stack. Each is applied
/// when permitted; without the privilege (EPERM: not root, no CAP_SYS_NICE / RLIMIT_RTPRIO or
/// RLIMIT_MEMLOCK; also under qemu-arm in CI) the result carries a warning and the run
/// continues with normal scheduling. Design time (called once, before the loop).
#include <cerrno>
#include <cstddef>
#include <cstring>
#include <string>
#include <vector>

#include <sched.h>
#include <sys/mman.h>

namespace trbc::app {

/// What was requested and what took effect.
struct RealtimeSetup {
  bool fifo = false;    ///< SCHED_FIFO is in effect
  int priority = 0;     ///< its priority
  bool locked = false;  ///< mlockall succeeded
  std::vector<std::string> warnings;  ///< one line per request that did not take effect
};

/// Stack pre-faulted by setup_realtime() when it locks memory [bytes].
inline constexpr std::size_t kPrefaultStackBytes = 256 * 1024;

namespace detail {
// Touches kPrefaultStackBytes of stack so the pages are mapped (and locked) before the loop.
inline void prefault_stack() noexcept {
  volatile unsigned char block[kPrefaultStackBytes];
  for (std::size_t i = 0; i < kPrefaultStackBytes; i += 256) block[i] = 0;
  static_cast<void>(block[0]);  // a volatile read: the writes above are used
}
}  // namespace detail

/// Applies SCHED_FIFO at `priority` (1..99; 0 = leave the scheduler alone) and, when
/// `lock_memory`, mlockall + a pre-faulted stack (kPrefaultStackBytes).
inline RealtimeSetup setup_realtime(int priority, bool lock_memory) {
  RealtimeSetup r;
  if (priority > 0) {
    sched_param sp{};
    sp.sched_priority = priority;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0) {
      r.fifo = true;
      r.priority = priority;
    } else {
      const int err = errno;
      r.warnings.push_back("SCHED_FIFO priority " + std::to_string(priority) +
                           " not applied (" + std::strerror(err) +
                           "); running with normal scheduling (give the process CAP_SYS_NICE "
                           "or an RLIMIT_RTPRIO, or run as root)");
    }
  }
  if (lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      r.locked = true;
    } else {
      const int err = errno;
      r.warnings.push_back(std::string("mlockall not applied (") + std::strerror(err) +
                           "); page faults may delay the loop (raise RLIMIT_MEMLOCK or run as "
                           "root)");
    }
    detail::prefault_stack();
  }
  return r;
}

}  // namespace trbc::app
