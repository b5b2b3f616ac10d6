#pragma once
/// \file
/// One PWM output (an ESC or a servo). Values in ns, as the Linux PWM ABI takes them.
#include <cstdint>

#include "trbc/hal/io_status.hpp"

namespace trbc::hal {

class PwmChannel {
 public:
  virtual ~PwmChannel() = default;
  /// Sets the period and the pulse and enables the output, in the order the kernel accepts:
  /// (duty lowered first when the period shrinks) period → duty_cycle → enable.
  virtual IoStatus configure(std::uint64_t period_ns, std::uint64_t duty_ns) noexcept = 0;
  /// Sets the pulse (the hot path: one decimal string, no padding). duty ≤ period.
  virtual IoStatus set_duty_ns(std::uint64_t duty_ns) noexcept = 0;
  /// Disables the output (enable = 0).
  virtual IoStatus disable() noexcept = 0;
  /// The last pulse and period written successfully [ns].
  virtual std::uint64_t duty_ns() const noexcept = 0;
  virtual std::uint64_t period_ns() const noexcept = 0;
};

}  // namespace trbc::hal
