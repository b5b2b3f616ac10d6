#pragma once
/// \file
/// `LegacyEqep`: an eQEP through the legacy TI driver (drivers/misc/tieqep.c, TI kernels about
/// 4.4–4.19): /sys/devices/platform/ocp/<epwmss>.epwmss/<addr>.eqep/{enabled, position,
/// period, mode}. It is used in absolute mode (mode 0: `position` is the running count, and
/// writable); `position` is s32 text of the 32-bit QPOSCNT, unwrapped here to 64 bits.
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <memory>
#include <string>
#include <utility>

#include <tiltctl/core/result.hpp>

#include "trbc/drivers/sysfs_text.hpp"
#include "trbc/hal/quad_counter.hpp"
#include "trbc/hal/sysfs.hpp"

namespace trbc::drivers {

/// One eQEP of the legacy driver, in absolute mode.
class LegacyEqep final : public hal::QuadCounter {
 public:
  /// An unopened counter (what a failed `open` holds); calls fail with EBADF.
  LegacyEqep() = default;

  /// Finds <device>.eqep (device = hex address, e.g. "48304180"; its EPWMSS is the address
  /// rounded down to 4 KiB) under /sys/devices/platform/ocp/<epwmss>.epwmss/, else under any
  /// /sys/devices/platform/ocp/*.epwmss/; then writes mode = 0 (absolute; position is writable
  /// only there), enabled = 1, position = 0.
  /// \return a failure naming the directory or file. Design time.
  static tiltctl::Result<LegacyEqep> open(hal::Sysfs& sysfs, const std::string& device);

  /// The count since zero() (or open): the s32 position, unwrapped by its int32 difference
  /// to the previous read. \return EIO for unparsable text, else the read's errno.
  /// Run time: noexcept, no allocation.
  hal::IoStatus read(std::int64_t& count) noexcept override;
  /// Writes position = 0 and restarts the unwrap. Run time.
  hal::IoStatus zero() noexcept override;

  /// The eqep directory found.
  const std::string& directory() const noexcept { return dir_; }

 private:
  std::unique_ptr<hal::Attribute> position_;
  std::string dir_;
  std::uint32_t last_raw_ = 0;
  std::int64_t total_ = 0;
};

// ---------------------------------------------------------------------------------------------

inline tiltctl::Result<LegacyEqep> LegacyEqep::open(hal::Sysfs& sysfs, const std::string& device) {
  using R = tiltctl::Result<LegacyEqep>;
  auto fail = [](const std::string& m) { return R::failure(tiltctl::Status::InvalidArgument, m); };
  char* end = nullptr;
  const unsigned long addr = device.empty() ? 0UL : std::strtoul(device.c_str(), &end, 16);
  if (device.empty() || end == nullptr || *end != '\0' || addr == 0) {
    return fail("LegacyEqep: device \"" + device +
                "\" is not an eQEP address in hex (e.g. \"48304180\")");
  }
  char ss[24], dev[24];
  std::snprintf(ss, sizeof ss, "%08lx", addr & ~0xFFFUL);
  std::snprintf(dev, sizeof dev, "%08lx", addr);
  const std::string ocp = "/sys/devices/platform/ocp";
  const std::string leaf = std::string(dev) + ".eqep";
  std::string dir = ocp + "/" + ss + ".epwmss/" + leaf;
  if (!sysfs.exists(dir)) {
    dir.clear();
    for (const std::string& e : sysfs.list(ocp)) {
      if (e.size() > 7 && e.compare(e.size() - 7, 7, ".epwmss") == 0 &&
          sysfs.exists(ocp + "/" + e + "/" + leaf)) {
        dir = ocp + "/" + e + "/" + leaf;
        break;
      }
    }
  }
  if (dir.empty()) {
    return fail(sysfs.describe(ocp + "/" + ss + ".epwmss/" + leaf) +
                ": No such file or directory (legacy eQEP driver not loaded? kernels 5.x use the "
                "counter subsystem: CounterEqep)");
  }
  auto mode_a = open_attribute(sysfs, dir + "/mode", true);
  auto en_a = open_attribute(sysfs, dir + "/enabled", true);
  auto pos_a = open_attribute(sysfs, dir + "/position", true);
  for (auto* a : {&mode_a, &en_a, &pos_a}) {
    if (!a->ok()) {
      return tiltctl::detail::forward_failure<LegacyEqep>(
          *a, "LegacyEqep (attribute missing: driver not bound?)");
    }
  }
  const struct {
    hal::Attribute* attr;
    const char* file;
    const char* text;
  } steps[3] = {{mode_a.value().get(), "/mode", "0"},
                {en_a.value().get(), "/enabled", "1"},
                {pos_a.value().get(), "/position", "0"}};
  for (const auto& s : steps) {
    const hal::IoStatus st = s.attr->write(s.text);
    if (!st.ok()) return fail(write_error(sysfs, dir + s.file, s.text, st.error));
  }
  LegacyEqep out;
  out.dir_ = dir;
  out.position_ = std::move(pos_a.value());
  return R(std::move(out));
}

inline hal::IoStatus LegacyEqep::read(std::int64_t& count) noexcept {
  if (!position_) return hal::IoStatus::failure(EBADF, "eqep read: counter not open");
  char buf[32];
  std::size_t len = 0;
  const hal::IoStatus s = position_->read(buf, sizeof buf, len);
  if (!s.ok()) return hal::IoStatus::failure(s.error, "read position");
  std::int64_t v = 0;
  if (!parse_i64(std::string_view(buf, len), v) || v < INT32_MIN || v > UINT32_MAX) {
    return hal::IoStatus::failure(EIO, "read position: not an s32 count");
  }
  // The register is 32 bits: take the text's value modulo 2^32, difference as int32.
  const std::uint32_t raw = static_cast<std::uint32_t>(static_cast<std::uint64_t>(v));
  const std::uint32_t fwd = raw - last_raw_;
  const std::int64_t diff = fwd >= 0x80000000U ? static_cast<std::int64_t>(fwd) - 0x100000000LL
                                               : static_cast<std::int64_t>(fwd);
  total_ += diff;
  last_raw_ = raw;
  count = total_;
  return hal::IoStatus::success();
}

inline hal::IoStatus LegacyEqep::zero() noexcept {
  if (!position_) return hal::IoStatus::failure(EBADF, "eqep zero: counter not open");
  const hal::IoStatus s = position_->write("0");
  if (!s.ok()) return hal::IoStatus::failure(s.error, "write position");
  last_raw_ = 0;
  total_ = 0;
  return s;
}

}  // namespace trbc::drivers
