#pragma once
/// \file
/// `SysfsPwm`: one EHRPWM channel through the Linux PWM sysfs ABI
/// (Documentation/ABI/testing/sysfs-class-pwm). The chip is found by the EPWMSS address, never
/// by its pwmchipN number (which changes between kernels); both channel-directory layouts are
/// handled: `pwmchipN/pwmM` (4.9 and mainline) and `pwm-N:M` (TI 4.14.54+ kernels, also
/// linked from /sys/class/pwm). Values are ns, written as plain decimal (the kernel parses base
/// 0: a leading zero means octal), in the order the PWM core accepts: period → duty_cycle →
/// enable, with the duty lowered first when the new period is below the present duty.
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <tiltctl/core/result.hpp>

#include "trbc/drivers/sysfs_text.hpp"
#include "trbc/hal/pwm_channel.hpp"
#include "trbc/hal/sysfs.hpp"

namespace trbc::drivers {

/// Which output: the EPWMSS module and its channel.
struct PwmPin {
  std::string epwmss;  ///< EPWMSS base address in hex, e.g. "48302000" (EHRPWM1)
  int channel = 0;     ///< 0 = A, 1 = B
};

/// The pwmchip directory of the EHRPWM in EPWMSS `epwmss` (hex address, "48302000"; a
/// "0x" prefix is accepted). Looks for
/// /sys/devices/platform/ocp/<epwmss>.epwmss/<epwmss+0x200>.{pwm,ehrpwm}/pwm/pwmchip*, then
/// for a /sys/class/pwm/pwmchip* whose symlink target has "<epwmss+0x200>.pwm" or ".ehrpwm"
/// as a path component (the class links always point into the device's directory).
/// \return the chip directory (e.g. "/sys/devices/platform/ocp/48302000.epwmss/48302200.pwm/
///         pwm/pwmchip3" or "/sys/class/pwm/pwmchip3"), or a failure naming what was searched.
///         Design time.
tiltctl::Result<std::string> find_pwm_chip(const hal::Sysfs& sysfs, const std::string& epwmss);

/// One PWM channel, its period/duty_cycle/enable attributes kept open.
class SysfsPwm final : public hal::PwmChannel {
 public:
  /// An unopened channel (what a failed `open` holds); every call fails with EBADF.
  SysfsPwm() = default;

  /// Finds the chip, exports the channel (EBUSY = exported already, e.g. by a previous run:
  /// fine), finds the channel directory in either layout and opens its attributes. Right after
  /// an export udev may not have created the directory or fixed its permissions yet: one retry
  /// after `udev_delay` (0 in tests: no sleep). The present period and duty are read back, so
  /// the first `configure` orders its writes right for whatever a previous run left.
  /// Nothing is written to period/duty_cycle/enable here.
  /// \return a failure naming the file (export, npwm, the channel directory, an attribute) and
  ///         the reason. Design time.
  static tiltctl::Result<SysfsPwm> open(
      hal::Sysfs& sysfs, const PwmPin& pin,
      std::chrono::milliseconds udev_delay = std::chrono::milliseconds(600));

  /// period → duty_cycle → enable = 1; when the present duty exceeds the new period:
  /// duty_cycle → period → enable = 1. \return EINVAL without writing when period = 0 or duty >
  /// period (checked in user space), else the errno of the failing write. Run time: noexcept, no
  /// allocation.
  hal::IoStatus configure(std::uint64_t period_ns, std::uint64_t duty_ns) noexcept override;
  /// Writes duty_cycle. \return EINVAL without writing when duty > period. Run time.
  hal::IoStatus set_duty_ns(std::uint64_t duty_ns) noexcept override;
  /// enable = 0 (the output stops driving; the period and duty stay). Run time.
  hal::IoStatus disable() noexcept override;
  std::uint64_t duty_ns() const noexcept override { return duty_ns_; }
  std::uint64_t period_ns() const noexcept override { return period_ns_; }

  /// The channel directory in use (board path), e.g. ".../pwmchip3/pwm0" or
  /// "/sys/class/pwm/pwm-3:0".
  const std::string& channel_dir() const noexcept { return channel_dir_; }

 private:
  std::unique_ptr<hal::Attribute> period_, duty_, enable_;
  std::uint64_t period_ns_ = 0, duty_ns_ = 0;
  std::string channel_dir_;
};

// ---------------------------------------------------------------------------------------------

namespace detail {

/// The number N of "pwmchipN" (−1 if the name is not of that form).
inline int pwmchip_number(const std::string& name) {
  if (name.compare(0, 7, "pwmchip") != 0 || name.size() == 7) return -1;
  std::uint64_t n = 0;
  if (!parse_u64(std::string_view(name).substr(7), n) || n > 100000) return -1;
  return static_cast<int>(n);
}

/// The last path component of a path.
inline std::string basename_of(const std::string& path) {
  const std::size_t s = path.find_last_of('/');
  return s == std::string::npos ? path : path.substr(s + 1);
}

inline bool has_path_component(const std::string& target, const std::string& want) {
  std::size_t start = 0;
  while (start <= target.size()) {
    std::size_t end = target.find('/', start);
    if (end == std::string::npos) end = target.size();
    if (target.compare(start, end - start, want) == 0) return true;
    start = end + 1;
  }
  return false;
}

}  // namespace detail

inline tiltctl::Result<std::string> find_pwm_chip(const hal::Sysfs& sysfs,
                                                  const std::string& epwmss) {
  using R = tiltctl::Result<std::string>;
  std::string hex = epwmss;
  if (hex.compare(0, 2, "0x") == 0 || hex.compare(0, 2, "0X") == 0) hex.erase(0, 2);
  char* end = nullptr;
  const unsigned long base = hex.empty() ? 0UL : std::strtoul(hex.c_str(), &end, 16);
  if (hex.empty() || end == nullptr || *end != '\0' || base == 0 || (base & 0xFFFUL) != 0) {
    return R::failure(tiltctl::Status::InvalidArgument,
                      "find_pwm_chip: epwmss \"" + epwmss +
                          "\" is not an EPWMSS base address in hex (e.g. \"48302000\")");
  }
  char ss[24], dev[24];
  std::snprintf(ss, sizeof ss, "%08lx", base);
  std::snprintf(dev, sizeof dev, "%08lx", base + 0x200UL);
  const std::string ocp = "/sys/devices/platform/ocp/" + std::string(ss) + ".epwmss/";
  std::string searched;
  for (const char* suffix : {".pwm", ".ehrpwm"}) {
    const std::string dir = ocp + dev + suffix + "/pwm";
    searched += (searched.empty() ? "" : ", ") + sysfs.describe(dir);
    for (const std::string& name : sysfs.list(dir)) {
      if (detail::pwmchip_number(name) >= 0) return dir + "/" + name;
    }
  }
  const std::string cls = "/sys/class/pwm";
  searched += ", " + sysfs.describe(cls) + "/pwmchip* links";
  for (const std::string& name : sysfs.list(cls)) {
    if (detail::pwmchip_number(name) < 0) continue;
    const auto link = sysfs.read_link(cls + "/" + name);
    if (!link.ok()) continue;
    if (detail::has_path_component(link.value(), std::string(dev) + ".pwm") ||
        detail::has_path_component(link.value(), std::string(dev) + ".ehrpwm")) {
      return cls + "/" + name;
    }
  }
  return R::failure(tiltctl::Status::InvalidArgument,
                    "find_pwm_chip: no pwmchip of EHRPWM " + std::string(dev) + " (EPWMSS " + ss +
                        ") in " + searched +
                        "; is the EHRPWM enabled in the device tree (a kernel/overlay mismatch "
                        "gives \"can't find pwm export file\")?");
}

inline tiltctl::Result<SysfsPwm> SysfsPwm::open(hal::Sysfs& sysfs, const PwmPin& pin,
                                                std::chrono::milliseconds udev_delay) {
  using R = tiltctl::Result<SysfsPwm>;
  auto fail = [](const std::string& m) { return R::failure(tiltctl::Status::InvalidArgument, m); };
  if (pin.channel < 0 || pin.channel > 1) {
    return fail("SysfsPwm: channel " + std::to_string(pin.channel) + " of EPWMSS " + pin.epwmss +
                " must be 0 (A) or 1 (B)");
  }
  auto chip = find_pwm_chip(sysfs, pin.epwmss);
  if (!chip.ok()) return tiltctl::detail::forward_failure<SysfsPwm>(chip, "SysfsPwm");
  const std::string chip_dir = chip.value();
  const int n = detail::pwmchip_number(detail::basename_of(chip_dir));
  const std::string m = std::to_string(pin.channel);

  // npwm (when present) bounds the channel number.
  const std::string npwm_path = chip_dir + "/npwm";
  if (sysfs.exists(npwm_path)) {
    auto npwm = read_text(sysfs, npwm_path);
    std::uint64_t count = 0;
    if (npwm.ok() && parse_u64(npwm.value(), count) &&
        static_cast<std::uint64_t>(pin.channel) >= count) {
      return fail(sysfs.describe(npwm_path) + " = " + npwm.value() + ": channel " + m +
                  " does not exist on this chip");
    }
  }

  // Export (EBUSY: already exported).
  const std::string export_path = chip_dir + "/export";
  auto exp = open_attribute(sysfs, export_path, true);
  if (!exp.ok()) {
    return fail(std::string(exp.message()) +
                " (can't find or open the pwm export file: kernel/device-tree mismatch?)");
  }
  const hal::IoStatus st = exp.value()->write(m);
  if (!st.ok() && st.error != EBUSY) return fail(write_error(sysfs, export_path, m, st.error));

  // The channel directory, in either layout; then its attributes. One retry for udev.
  const std::string name_dash = "pwm-" + std::to_string(n) + ":" + m;
  const std::string candidates[3] = {chip_dir + "/pwm" + m, chip_dir + "/" + name_dash,
                                     "/sys/class/pwm/" + name_dash};
  SysfsPwm out;
  std::string last_error;
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (attempt == 1 && udev_delay.count() > 0) std::this_thread::sleep_for(udev_delay);
    out.channel_dir_.clear();
    for (const std::string& c : candidates) {
      if (sysfs.exists(c + "/duty_cycle")) {
        out.channel_dir_ = c;
        break;
      }
    }
    if (out.channel_dir_.empty()) {
      last_error = "no channel directory after export: looked for " +
                   sysfs.describe(candidates[0]) + ", " + sysfs.describe(candidates[1]) + " and " +
                   sysfs.describe(candidates[2]) + " (with a duty_cycle file)";
      continue;
    }
    auto p = open_attribute(sysfs, out.channel_dir_ + "/period", true);
    auto d = open_attribute(sysfs, out.channel_dir_ + "/duty_cycle", true);
    auto e = open_attribute(sysfs, out.channel_dir_ + "/enable", true);
    if (!p.ok() || !d.ok() || !e.ok()) {
      last_error = !p.ok() ? p.message() : !d.ok() ? d.message() : e.message();
      continue;
    }
    out.period_ = std::move(p.value());
    out.duty_ = std::move(d.value());
    out.enable_ = std::move(e.value());
    last_error.clear();
    break;
  }
  if (!last_error.empty()) return fail("SysfsPwm " + pin.epwmss + "/" + m + ": " + last_error);

  // What is set now (a previous run may have left values).
  char buf[32];
  std::size_t len = 0;
  std::uint64_t v = 0;
  if (out.period_->read(buf, sizeof buf, len).ok() && parse_u64(std::string_view(buf, len), v)) {
    out.period_ns_ = v;
  }
  if (out.duty_->read(buf, sizeof buf, len).ok() && parse_u64(std::string_view(buf, len), v)) {
    out.duty_ns_ = v;
  }
  return R(std::move(out));
}

inline hal::IoStatus SysfsPwm::configure(std::uint64_t period_ns, std::uint64_t duty_ns) noexcept {
  if (!period_) return hal::IoStatus::failure(EBADF, "pwm configure: channel not open");
  if (period_ns == 0) return hal::IoStatus::failure(EINVAL, "pwm configure: period is 0");
  if (duty_ns > period_ns) return hal::IoStatus::failure(EINVAL, "pwm configure: duty > period");
  hal::IoStatus s;
  if (duty_ns_ > period_ns) {  // lower the duty first, or the period write is refused
    s = write_u64(*duty_, duty_ns, "write duty_cycle");
    if (!s.ok()) return s;
    duty_ns_ = duty_ns;
    s = write_u64(*period_, period_ns, "write period");
    if (!s.ok()) return s;
    period_ns_ = period_ns;
  } else {
    s = write_u64(*period_, period_ns, "write period");
    if (!s.ok()) return s;
    period_ns_ = period_ns;
    s = write_u64(*duty_, duty_ns, "write duty_cycle");
    if (!s.ok()) return s;
    duty_ns_ = duty_ns;
  }
  s = enable_->write("1");
  return s.ok() ? s : hal::IoStatus::failure(s.error, "write enable");
}

inline hal::IoStatus SysfsPwm::set_duty_ns(std::uint64_t duty_ns) noexcept {
  if (!duty_) return hal::IoStatus::failure(EBADF, "pwm set_duty: channel not open");
  if (duty_ns > period_ns_) return hal::IoStatus::failure(EINVAL, "pwm set_duty: duty > period");
  const hal::IoStatus s = write_u64(*duty_, duty_ns, "write duty_cycle");
  if (s.ok()) duty_ns_ = duty_ns;
  return s;
}

inline hal::IoStatus SysfsPwm::disable() noexcept {
  if (!enable_) return hal::IoStatus::failure(EBADF, "pwm disable: channel not open");
  const hal::IoStatus s = enable_->write("0");
  return s.ok() ? s : hal::IoStatus::failure(s.error, "write enable");
}

}  // namespace trbc::drivers
