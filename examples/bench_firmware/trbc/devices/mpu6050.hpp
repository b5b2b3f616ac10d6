#pragma once
/// \file
/// `Mpu6050`: the InvenSense MPU-6050 IMU on an I2C bus (register map rev. 4.2). A dedicated
/// driver: the chip powers up asleep (PWR_MGMT_1 = 0x40, every data register reads 0), which
/// drivers written for the MPU-9250 never clear. Each sample is one 14-byte burst from
/// ACCEL_XOUT_H (0x3B), so accelerometer, temperature and gyro come from the same sample.
/// Every failed transfer is counted; the caller decides when faults mean a safe stop.
#include <array>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

#include <tiltctl/core/result.hpp>

#include "trbc/hal/i2c_bus.hpp"

namespace trbc::devices {

/// Register numbers and bits (MPU-6000/6050 register map).
namespace mpu6050_reg {
constexpr std::uint8_t smplrt_div = 0x19;    ///< sample rate = gyro rate / (1 + div)
constexpr std::uint8_t config = 0x1A;        ///< DLPF_CFG [2:0]
constexpr std::uint8_t gyro_config = 0x1B;   ///< FS_SEL [4:3]
constexpr std::uint8_t accel_config = 0x1C;  ///< AFS_SEL [4:3]
constexpr std::uint8_t accel_xout_h = 0x3B;  ///< first of the 14 data bytes (to 0x48)
constexpr std::uint8_t pwr_mgmt_1 = 0x6B;    ///< DEVICE_RESET bit 7, SLEEP bit 6, CLKSEL [2:0]
constexpr std::uint8_t who_am_i = 0x75;      ///< 0x68 on a genuine MPU-6050
constexpr std::uint8_t sleep_bit = 0x40;
constexpr std::uint8_t clksel_pll_x = 0x01;  ///< PLL with the X gyro as reference
}  // namespace mpu6050_reg

/// Bus address, filters, ranges and retry policy.
struct Mpu6050Config {
  std::uint8_t address = 0x68;  ///< 7-bit address: 0x68 (AD0 low) or 0x69 (AD0 high)
  std::uint8_t dlpf_cfg = 3;  ///< DLPF_CFG 0…6 (3: 44/42 Hz accel/gyro, against aliasing at 50 Hz)
  int gyro_range_dps = 250;   ///< ±250/500/1000/2000 °/s
  int accel_range_g = 2;      ///< ±2/4/8/16 g
  std::uint8_t sample_rate_div = 0;                              ///< SMPLRT_DIV
  std::array<std::uint8_t, 4> accepted_who_am_i{0x68, 0, 0, 0};  ///< WHO_AM_I values accepted
  int accepted_count = 1;  ///< how many of accepted_who_am_i are used (1…4)
  int retries = 2;         ///< extra attempts per transfer (>= 0)
};

/// One IMU sample, offsets removed, in the chip's axes.
struct ImuSample {
  double accel[3] = {0, 0, 0};  ///< [m/s²] specific force
  double gyro[3] = {0, 0, 0};   ///< [rad/s] angular rate
  double temperature = 0;       ///< [°C]
};

/// Scale factors of the datasheet (sensitivity per LSB).
struct Mpu6050Scale {
  double accel_lsb_per_g = 16384;  ///< 16384/8192/4096/2048 LSB per g
  double gyro_lsb_per_dps = 131;   ///< 131/65.5/32.8/16.4 LSB per °/s
  std::uint8_t fs_sel = 0, afs_sel = 0;
};

/// The datasheet's scale of the ranges; false when a range is not one of the chip's.
inline bool mpu6050_scale(int gyro_range_dps, int accel_range_g, Mpu6050Scale& out) noexcept {
  switch (gyro_range_dps) {
    case 250:
      out.gyro_lsb_per_dps = 131.0, out.fs_sel = 0;
      break;
    case 500:
      out.gyro_lsb_per_dps = 65.5, out.fs_sel = 1;
      break;
    case 1000:
      out.gyro_lsb_per_dps = 32.8, out.fs_sel = 2;
      break;
    case 2000:
      out.gyro_lsb_per_dps = 16.4, out.fs_sel = 3;
      break;
    default:
      return false;
  }
  switch (accel_range_g) {
    case 2:
      out.accel_lsb_per_g = 16384.0, out.afs_sel = 0;
      break;
    case 4:
      out.accel_lsb_per_g = 8192.0, out.afs_sel = 1;
      break;
    case 8:
      out.accel_lsb_per_g = 4096.0, out.afs_sel = 2;
      break;
    case 16:
      out.accel_lsb_per_g = 2048.0, out.afs_sel = 3;
      break;
    default:
      return false;
  }
  return true;
}

/// Standard gravity [m/s²], the g of the accelerometer's LSB/g.
constexpr double mpu6050_g = 9.80665;

/// One MPU-6050. Holds a non-owning pointer to its bus.
class Mpu6050 {
 public:
  /// An unopened IMU (what a failed `open` holds); reads fail with ENODEV.
  Mpu6050() = default;

  /// Initialises the chip: PWR_MGMT_1 ← 0x01 (wake from sleep, PLL on the X gyro); WHO_AM_I
  /// checked against the accepted set; SMPLRT_DIV, CONFIG, GYRO_CONFIG, ACCEL_CONFIG
  /// (0x19–0x1C) written in one burst and read back; PWR_MGMT_1 read back with SLEEP clear.
  /// Each transfer is tried 1 + retries times.
  /// \return a failure with the address, the step, the errno text (NACK: "check AD0, wiring and
  ///         pull-ups") or the value read (WHO_AM_I = 0x70 …). Design time.
  static tiltctl::Result<Mpu6050> open(hal::I2cBus& bus, const Mpu6050Config& config);

  /// One 14-byte burst from 0x3B: big-endian int16, scaled by the ranges, minus the offsets.
  /// Tried 1 + retries times; every failed attempt adds to fault_count(). A sample of all
  /// zero bytes is checked against PWR_MGMT_1: if the chip is asleep (a brown-out), it is woken
  /// and reconfigured, and EAGAIN is returned for this sample. \return the last errno when all
  /// attempts fail (`out` unchanged). Run time: noexcept, no allocation, bounded time.
  hal::IoStatus read(ImuSample& out) noexcept;

  /// [rad/s] subtracted from each gyro axis (e.g. the warm-up mean at rest). Run time.
  void set_gyro_offset(const double offset[3]) noexcept {
    for (int i = 0; i < 3; ++i) gyro_offset_[i] = offset[i];
  }
  /// [m/s²] subtracted from each accelerometer axis. Run time.
  void set_accel_offset(const double offset[3]) noexcept {
    for (int i = 0; i < 3; ++i) accel_offset_[i] = offset[i];
  }
  /// Failed transfer attempts since open (each retry counts).
  std::uint64_t fault_count() const noexcept { return faults_; }
  /// Times the chip was found asleep and woken during `read`.
  std::uint64_t brownout_count() const noexcept { return brownouts_; }
  /// The WHO_AM_I value read at open.
  std::uint8_t who_am_i() const noexcept { return who_am_i_; }
  const Mpu6050Config& config() const noexcept { return config_; }

 private:
  hal::IoStatus transfer(const std::uint8_t* tx, std::size_t n_tx, std::uint8_t* rx,
                         std::size_t n_rx) noexcept;
  hal::IoStatus configure() noexcept;

  hal::I2cBus* bus_ = nullptr;
  Mpu6050Config config_;
  Mpu6050Scale scale_;
  double gyro_offset_[3] = {0, 0, 0};
  double accel_offset_[3] = {0, 0, 0};
  std::uint64_t faults_ = 0;
  std::uint64_t brownouts_ = 0;
  std::uint8_t who_am_i_ = 0;
};

// ---------------------------------------------------------------------------------------------

inline hal::IoStatus Mpu6050::transfer(const std::uint8_t* tx, std::size_t n_tx, std::uint8_t* rx,
                                       std::size_t n_rx) noexcept {
  hal::IoStatus s;
  for (int attempt = 0; attempt <= config_.retries; ++attempt) {
    s = bus_->transfer(config_.address, tx, n_tx, rx, n_rx);
    if (s.ok()) return s;
    ++faults_;
  }
  return s;
}

inline hal::IoStatus Mpu6050::configure() noexcept {
  namespace r = mpu6050_reg;
  const std::uint8_t wake[2] = {r::pwr_mgmt_1, r::clksel_pll_x};
  hal::IoStatus s = transfer(wake, 2, nullptr, 0);
  if (!s.ok()) return hal::IoStatus::failure(s.error, "write PWR_MGMT_1");
  const std::uint8_t cfg[5] = {r::smplrt_div, config_.sample_rate_div, config_.dlpf_cfg,
                               static_cast<std::uint8_t>(scale_.fs_sel << 3),
                               static_cast<std::uint8_t>(scale_.afs_sel << 3)};
  s = transfer(cfg, 5, nullptr, 0);
  if (!s.ok()) return hal::IoStatus::failure(s.error, "write 0x19-0x1C");
  return s;
}

inline tiltctl::Result<Mpu6050> Mpu6050::open(hal::I2cBus& bus, const Mpu6050Config& config) {
  namespace r = mpu6050_reg;
  using R = tiltctl::Result<Mpu6050>;
  char where[32];
  std::snprintf(where, sizeof where, "Mpu6050 at 0x%02x: ", config.address);
  auto fail = [&](const std::string& m) {
    return R::failure(tiltctl::Status::InvalidArgument, where + m);
  };
  auto io_fail = [&](const char* step, int err) {
    std::string m = std::string(step) + " failed: " + std::strerror(err);
    if (err == ENXIO || err == EREMOTEIO)
      m += " (no ACK: check the address/AD0, wiring and pull-ups)";
    if (err == EBUSY) m += " (a kernel driver such as inv-mpu6050 may own the address)";
    if (err == ETIMEDOUT) m += " (bus held low?)";
    return fail(m);
  };
  Mpu6050 out;
  out.bus_ = &bus;
  out.config_ = config;
  if (config.address > 0x77) return fail("address must be a 7-bit address (0x68 or 0x69)");
  if (!mpu6050_scale(config.gyro_range_dps, config.accel_range_g, out.scale_)) {
    return fail(tiltctl::detail::format(
        "gyro_range_dps = %d must be 250/500/1000/2000 and accel_range_g = %d 2/4/8/16",
        config.gyro_range_dps, config.accel_range_g));
  }
  if (config.dlpf_cfg > 6) return fail("dlpf_cfg must be 0-6 (7 is reserved)");
  if (config.accepted_count < 1 || config.accepted_count > 4) {
    return fail("accepted_count must be 1-4");
  }
  if (config.retries < 0 || config.retries > 100) return fail("retries must be 0-100");

  const std::uint8_t wake[2] = {r::pwr_mgmt_1, r::clksel_pll_x};
  hal::IoStatus s = out.transfer(wake, 2, nullptr, 0);
  if (!s.ok()) return io_fail("wake (PWR_MGMT_1 <- 0x01)", s.error);

  std::uint8_t reg = r::who_am_i, id = 0;
  s = out.transfer(&reg, 1, &id, 1);
  if (!s.ok()) return io_fail("read WHO_AM_I (0x75)", s.error);
  out.who_am_i_ = id;
  bool accepted = false;
  std::string expected;
  for (int i = 0; i < config.accepted_count; ++i) {
    const std::uint8_t a = config.accepted_who_am_i[static_cast<std::size_t>(i)];
    accepted = accepted || a == id;
    expected += tiltctl::detail::format("%s0x%02x", i ? ", " : "", a);
  }
  if (!accepted) {
    return fail(tiltctl::detail::format("WHO_AM_I = 0x%02x, expected ", id) + expected +
                " (not an MPU-6050, or a clone: add the value to accepted_who_am_i)");
  }

  const std::uint8_t cfg[5] = {r::smplrt_div, config.sample_rate_div, config.dlpf_cfg,
                               static_cast<std::uint8_t>(out.scale_.fs_sel << 3),
                               static_cast<std::uint8_t>(out.scale_.afs_sel << 3)};
  s = out.transfer(cfg, 5, nullptr, 0);
  if (!s.ok()) return io_fail("write 0x19-0x1C", s.error);
  std::uint8_t back[4] = {0, 0, 0, 0};
  reg = r::smplrt_div;
  s = out.transfer(&reg, 1, back, 4);
  if (!s.ok()) return io_fail("read back 0x19-0x1C", s.error);
  if (std::memcmp(back, cfg + 1, 4) != 0) {
    return fail(tiltctl::detail::format(
        "0x19-0x1C read back %02x %02x %02x %02x after writing %02x %02x %02x %02x", back[0],
        back[1], back[2], back[3], cfg[1], cfg[2], cfg[3], cfg[4]));
  }
  std::uint8_t pm = 0;
  reg = r::pwr_mgmt_1;
  s = out.transfer(&reg, 1, &pm, 1);
  if (!s.ok()) return io_fail("read back PWR_MGMT_1", s.error);
  if ((pm & r::sleep_bit) != 0) {
    return fail(tiltctl::detail::format("still asleep after wake: PWR_MGMT_1 = 0x%02x", pm));
  }
  return out;
}

inline hal::IoStatus Mpu6050::read(ImuSample& out) noexcept {
  namespace r = mpu6050_reg;
  if (bus_ == nullptr) return hal::IoStatus::failure(ENODEV, "mpu6050 read: not opened");
  const std::uint8_t reg = r::accel_xout_h;
  std::uint8_t b[14];
  const hal::IoStatus s = transfer(&reg, 1, b, 14);
  if (!s.ok()) return hal::IoStatus::failure(s.error, "mpu6050 read 0x3B-0x48");
  bool all_zero = true;
  for (std::uint8_t v : b) all_zero = all_zero && v == 0;
  if (all_zero) {
    // Gravity makes an all-zero accelerometer impossible at rest: is the chip asleep?
    const std::uint8_t pm_reg = r::pwr_mgmt_1;
    std::uint8_t pm = 0;
    const hal::IoStatus ps = transfer(&pm_reg, 1, &pm, 1);
    if (!ps.ok()) return hal::IoStatus::failure(ps.error, "mpu6050 read PWR_MGMT_1");
    if ((pm & r::sleep_bit) != 0) {
      ++brownouts_;
      ++faults_;
      const hal::IoStatus cs = configure();
      if (!cs.ok()) return hal::IoStatus::failure(cs.error, "mpu6050 re-wake after brown-out");
      return hal::IoStatus::failure(EAGAIN, "mpu6050 was asleep (brown-out): woken again");
    }
  }
  auto word = [&b](int i) noexcept {
    return static_cast<double>(static_cast<std::int16_t>(
        static_cast<std::uint16_t>((static_cast<unsigned>(b[i]) << 8) | b[i + 1])));
  };
  constexpr double deg = 3.14159265358979323846 / 180.0;
  const double a_scale = mpu6050_g / scale_.accel_lsb_per_g;
  const double g_scale = deg / scale_.gyro_lsb_per_dps;
  for (int i = 0; i < 3; ++i) {
    out.accel[i] = word(2 * i) * a_scale - accel_offset_[i];
    out.gyro[i] = word(8 + 2 * i) * g_scale - gyro_offset_[i];
  }
  out.temperature = word(6) / 340.0 + 36.53;
  return s;
}

}  // namespace trbc::devices
