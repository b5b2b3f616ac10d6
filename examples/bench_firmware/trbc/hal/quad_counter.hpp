#pragma once
/// \file
/// One quadrature counter (an eQEP): the count, unwrapped to 64 bits.
#include <cstdint>

#include "trbc/hal/io_status.hpp"

namespace trbc::hal {

class QuadCounter {
 public:
  virtual ~QuadCounter() = default;
  /// The count since zero(), unwrapped across the hardware counter's wrap (u32 or ceiling).
  /// noexcept, no allocation.
  virtual IoStatus read(std::int64_t& count) noexcept = 0;
  /// Makes the present position count 0.
  virtual IoStatus zero() noexcept = 0;
};

}  // namespace trbc::hal
