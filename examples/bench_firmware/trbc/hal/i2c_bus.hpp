#pragma once
/// \file
/// The I2C seam: one combined transaction (write, repeated start, read), as i2c-dev's I2C_RDWR
/// does it. The Linux backend is i2c-dev; tests and the simulated bench put a register model
/// of the chip (or a fault injector) behind it.
#include <cstddef>
#include <cstdint>

#include "trbc/hal/io_status.hpp"

namespace trbc::hal {

class I2cBus {
 public:
  virtual ~I2cBus() = default;
  /// Writes `n_tx` bytes to the 7-bit `address`, then (when `n_rx` > 0, after a repeated
  /// start) reads `n_rx` bytes into `rx`. noexcept, no allocation, bounded in time (the
  /// backend's timeout). Errors: ENXIO/EREMOTEIO (NACK), EBUSY, ETIMEDOUT, EIO, as errno.
  virtual IoStatus transfer(std::uint8_t address, const std::uint8_t* tx, std::size_t n_tx,
                            std::uint8_t* rx, std::size_t n_rx) noexcept = 0;
};

}  // namespace trbc::hal
