#pragma once
/// \file
/// `SimMpu6050`: a register-level model of the MPU-6050 behind the I2C seam. Power-on state as
/// the register map gives it: PWR_MGMT_1 (0x6B) = 0x40 (asleep), WHO_AM_I (0x75) = 0x68, the
/// rest 0; while asleep every data register (0x3B–0x48) reads 0. The register pointer is set
/// by the first byte written and auto-increments over writes and reads. The data registers
/// are sampled once at the start of each read, so a burst is one consistent sample; they are
/// big-endian int16 made from `set_truth` with the full-scale ranges in GYRO_CONFIG /
/// ACCEL_CONFIG at that moment (rounded, saturating at ±32767/−32768), temperature by
/// raw = (T − 36.53)·340. A wrong address is a NACK (ENXIO). Faults are injected by `inject`
/// and `fall_asleep` (a brown-out sets SLEEP again). Run time: noexcept, no allocation.
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "trbc/devices/mpu6050.hpp"
#include "trbc/hal/i2c_bus.hpp"

namespace trbc::sim {

/// One transfer as the chip saw it.
struct I2cTransferRecord {
  std::uint8_t address = 0;
  std::uint8_t first_byte = 0;  ///< tx[0]: the register pointer (0 when n_tx = 0)
  std::size_t n_tx = 0, n_rx = 0;
  int error = 0;  ///< 0 or the errno returned
};

class SimMpu6050 final : public hal::I2cBus {
 public:
  static constexpr std::size_t log_capacity = 256;

  /// A chip at `address` answering WHO_AM_I with `who_am_i`, powered on (asleep).
  explicit SimMpu6050(std::uint8_t address = 0x68, std::uint8_t who_am_i = 0x68) noexcept
      : address_(address), who_am_i_(who_am_i) {
    power_cycle();
  }

  /// What the sensor measures now (SI units: m/s², rad/s, °C).
  void set_truth(const devices::ImuSample& truth) noexcept { truth_ = truth; }

  /// The next `count` transfers fail with `errno_value` (ENXIO/EREMOTEIO NACK, EBUSY,
  /// ETIMEDOUT, EIO) and have no effect on the chip.
  void inject(int errno_value, int count) noexcept {
    fault_errno_ = errno_value;
    fault_count_ = count > 0 ? count : 0;
  }
  /// A brown-out: SLEEP is set again (the other registers are kept).
  void fall_asleep() noexcept { regs_[0x6B] |= 0x40; }
  /// Power-on reset: every register to its reset value (asleep).
  void power_cycle() noexcept {
    for (std::uint8_t& r : regs_) r = 0;
    regs_[0x6B] = 0x40;
    regs_[0x75] = who_am_i_;
    pointer_ = 0;
  }
  /// Changes what WHO_AM_I answers (clones answer 0x70, 0x72, …).
  void set_who_am_i(std::uint8_t v) noexcept {
    who_am_i_ = v;
    regs_[0x75] = v;
  }

  hal::IoStatus transfer(std::uint8_t address, const std::uint8_t* tx, std::size_t n_tx,
                         std::uint8_t* rx, std::size_t n_rx) noexcept override {
    int err = 0;
    if (fault_count_ > 0) {
      --fault_count_;
      err = fault_errno_;
    } else if (address != address_) {
      err = ENXIO;
    } else if (n_tx == 0 && n_rx == 0) {
      err = EINVAL;
    }
    log(address, n_tx > 0 ? tx[0] : 0, n_tx, n_rx, err);
    ++transfers_;
    if (err != 0) return hal::IoStatus::failure(err, "sim i2c transfer");
    if (n_tx > 0) {
      pointer_ = tx[0] & 0x7F;
      for (std::size_t i = 1; i < n_tx; ++i) write_register(tx[i]);
    }
    if (n_rx > 0) {
      std::uint8_t data[14];
      sample(data);
      for (std::size_t i = 0; i < n_rx; ++i) {
        const std::uint8_t p = pointer_;
        rx[i] = (p >= 0x3B && p <= 0x48) ? data[p - 0x3B] : regs_[p];
        pointer_ = static_cast<std::uint8_t>((p + 1) & 0x7F);
      }
    }
    return hal::IoStatus::success();
  }

  /// The stored value of a register (data registers: 0; see `sample`).
  std::uint8_t reg(std::uint8_t r) const noexcept { return regs_[r & 0x7F]; }
  bool asleep() const noexcept { return (regs_[0x6B] & 0x40) != 0; }
  /// Transfers attempted (failed ones included).
  std::uint64_t transfers() const noexcept { return transfers_; }
  /// The first `log_capacity` transfers (later ones are counted, not recorded).
  const I2cTransferRecord* log() const noexcept { return log_; }
  std::size_t log_size() const noexcept { return log_size_; }
  void clear_log() noexcept { log_size_ = 0; }

  /// The 14 data bytes the chip would serve now (zeros while asleep).
  void sample(std::uint8_t out[14]) const noexcept {
    if (asleep()) {
      for (int i = 0; i < 14; ++i) out[i] = 0;
      return;
    }
    static const double gyro_lsb[4] = {131.0, 65.5, 32.8, 16.4};  // LSB per °/s
    const double a_lsb = 16384.0 / static_cast<double>(1 << ((regs_[0x1C] >> 3) & 3));
    const double g_lsb = gyro_lsb[(regs_[0x1B] >> 3) & 3];
    constexpr double rad2deg = 180.0 / 3.14159265358979323846;
    std::int16_t words[7];
    for (int i = 0; i < 3; ++i) {
      words[i] = saturate(truth_.accel[i] / 9.80665 * a_lsb);
      words[4 + i] = saturate(truth_.gyro[i] * rad2deg * g_lsb);
    }
    words[3] = saturate((truth_.temperature - 36.53) * 340.0);
    for (int i = 0; i < 7; ++i) {
      const std::uint16_t u = static_cast<std::uint16_t>(words[i]);
      out[2 * i] = static_cast<std::uint8_t>(u >> 8);
      out[2 * i + 1] = static_cast<std::uint8_t>(u & 0xFF);
    }
  }

 private:
  static std::int16_t saturate(double v) noexcept {
    if (!(v == v)) return 0;
    const double r = std::nearbyint(v);
    if (r >= 32767.0) return 32767;
    if (r <= -32768.0) return -32768;
    return static_cast<std::int16_t>(r);
  }

  void write_register(std::uint8_t v) noexcept {
    const std::uint8_t p = pointer_;
    pointer_ = static_cast<std::uint8_t>((p + 1) & 0x7F);
    if ((p >= 0x3B && p <= 0x48) || p == 0x75) return;  // read-only
    if (p == 0x6B && (v & 0x80) != 0) {                 // DEVICE_RESET
      power_cycle();
      return;
    }
    regs_[p] = v;
  }

  void log(std::uint8_t a, std::uint8_t first, std::size_t n_tx, std::size_t n_rx,
           int err) noexcept {
    if (log_size_ >= log_capacity) return;
    log_[log_size_++] = I2cTransferRecord{a, first, n_tx, n_rx, err};
  }

  std::uint8_t address_;
  std::uint8_t who_am_i_;
  std::uint8_t regs_[128] = {};
  std::uint8_t pointer_ = 0;
  devices::ImuSample truth_;
  int fault_errno_ = 0;
  int fault_count_ = 0;
  std::uint64_t transfers_ = 0;
  I2cTransferRecord log_[log_capacity];
  std::size_t log_size_ = 0;
};

}  // namespace trbc::sim
