#pragma once
/// \file
/// `SimPwmChip`: one EHRPWM module as the Linux PWM sysfs shows it, installed into a
/// `MemorySysfs`: /sys/devices/platform/ocp/<epwmss>.epwmss/<epwmss+0x200>.<pwm|ehrpwm>/pwm/
/// pwmchipN/{npwm, export, unexport}, linked from /sys/class/pwm/pwmchipN. Exporting channel M
/// creates its {period, duty_cycle, enable, polarity} in the chosen layout (pwmchipN/pwmM, or
/// pwmchipN/pwm-N:M linked from /sys/class/pwm/pwm-N:M). The kernel's rules are applied:
/// values parsed by kstrtou64 base 0 (leading 0 = octal, "0x" = hex), every store re-applies
/// the whole state and fails with EINVAL when period = 0 or duty > period, the module's two
/// channels share one period register ("period value conflicts with channel"), and a second
/// export of a channel is EBUSY. Every store is logged (capacity reserved at install).
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <tiltctl/core/result.hpp>

#include "trbc/sim/kernel_parse.hpp"
#include "trbc/sim/memory_sysfs.hpp"

namespace trbc::sim {

/// Where the channel directories appear.
enum class PwmLayout {
  ChipSubdir,  ///< pwmchipN/pwmM (4.9, mainline)
  Dash,        ///< pwmchipN/pwm-N:M, linked as /sys/class/pwm/pwm-N:M (TI 4.14.54+)
};

struct SimPwmChipConfig {
  std::string epwmss = "48302000";  ///< EPWMSS base address (hex); the PWM is at +0x200
  int chip_number = 0;              ///< N of pwmchipN
  PwmLayout layout = PwmLayout::ChipSubdir;
  std::string device_suffix = "pwm";  ///< "pwm" (4.14+) or "ehrpwm" (4.1–4.9)
  int npwm = 2;                       ///< channels (A, B)
  std::size_t log_capacity = 512;     ///< write-log entries reserved
  int udev_denials = 0;               ///< the first n opens of channel attributes fail EACCES
};

/// One logged store.
struct PwmWrite {
  int channel = -1;            ///< −1 for the chip's export/unexport
  const char* attribute = "";  ///< "export", "period", "duty_cycle", "enable", …
  char text[32] = {};          ///< what was written (truncated)
  std::size_t len = 0;
  int error = 0;  ///< 0 or the errno returned
  std::string_view str() const noexcept { return std::string_view(text, len); }
};

class SimPwmChip {
 public:
  SimPwmChip(const SimPwmChip&) = delete;
  SimPwmChip& operator=(const SimPwmChip&) = delete;

  /// Installs the chip's tree into `fs` (which must outlive the chip; the chip must outlive
  /// every attribute opened on it). \return a failure for a bad address or channel count.
  static tiltctl::Result<std::unique_ptr<SimPwmChip>> install(MemorySysfs& fs,
                                                              const SimPwmChipConfig& config);

  /// The chip directory (canonical device path).
  const std::string& chip_dir() const noexcept { return chip_dir_; }
  /// The canonical channel directory of channel `ch` (whether exported or not).
  std::string channel_dir(int ch) const {
    return config_.layout == PwmLayout::ChipSubdir
               ? chip_dir_ + "/pwm" + std::to_string(ch)
               : chip_dir_ + "/pwm-" + std::to_string(config_.chip_number) + ":" +
                     std::to_string(ch);
  }

  std::uint64_t duty_ns(int ch) const noexcept { return valid(ch) ? ch_[ch].duty : 0; }
  std::uint64_t period_ns(int ch) const noexcept { return valid(ch) ? ch_[ch].period : 0; }
  bool enabled(int ch) const noexcept { return valid(ch) && ch_[ch].enabled; }
  bool exported(int ch) const noexcept { return valid(ch) && ch_[ch].exported; }
  bool inversed(int ch) const noexcept { return valid(ch) && ch_[ch].inversed; }

  /// The stores so far, in order.
  const std::vector<PwmWrite>& log() const noexcept { return log_; }
  void clear_log() noexcept { log_.clear(); }

 private:
  static constexpr int max_channels = 2;
  struct Channel {
    bool exported = false, enabled = false, inversed = false;
    std::uint64_t period = 0, duty = 0;
  };

  SimPwmChip(MemorySysfs& fs, const SimPwmChipConfig& c) : fs_(fs), config_(c) {}
  bool valid(int ch) const noexcept { return ch >= 0 && ch < config_.npwm; }

  void record(int ch, const char* attr, std::string_view text, int err) noexcept {
    if (log_.size() >= log_.capacity()) return;  // full: never reallocate
    PwmWrite w;
    w.channel = ch;
    w.attribute = attr;
    w.len = text.size() < sizeof w.text ? text.size() : sizeof w.text;
    if (w.len > 0) std::memcpy(w.text, text.data(), w.len);
    w.error = err;
    log_.push_back(w);
  }

  // The PWM core's pwm_apply_state checks, then the tiehrpwm shared-period rule.
  int apply(int ch, const Channel& s) const noexcept {
    if (s.period == 0 || s.duty > s.period) return EINVAL;
    for (int o = 0; o < config_.npwm; ++o) {
      if (o != ch && ch_[o].exported && ch_[o].period != 0 && ch_[o].period != s.period) {
        return EINVAL;  // "period value conflicts with channel o"
      }
    }
    return 0;
  }

  static std::size_t show_u64(std::uint64_t v, char* buf, std::size_t cap) noexcept {
    const int n = std::snprintf(buf, cap, "%llu\n", static_cast<unsigned long long>(v));
    return n < 0 ? 0 : static_cast<std::size_t>(n);
  }

  int store_export(std::string_view text) {
    std::uint64_t m = 0;
    int err = kstrtou64(text, 0, m);
    if (err == 0 && m >= static_cast<std::uint64_t>(config_.npwm)) err = EINVAL;
    if (err == 0 && ch_[m].exported) err = EBUSY;
    if (err == 0) create_channel(static_cast<int>(m));
    record(-1, "export", text, err);
    return err;
  }

  int store_unexport(std::string_view text) {
    std::uint64_t m = 0;
    int err = kstrtou64(text, 0, m);
    if (err == 0 && m >= static_cast<std::uint64_t>(config_.npwm)) err = EINVAL;
    if (err == 0 && !ch_[m].exported) err = ENODEV;
    if (err == 0) {
      const int ch = static_cast<int>(m);
      fs_.remove(channel_dir(ch));
      if (config_.layout == PwmLayout::Dash) fs_.remove(class_link(ch));
      ch_[ch] = Channel{};
    }
    record(-1, "unexport", text, err);
    return err;
  }

  std::string class_link(int ch) const {
    return "/sys/class/pwm/pwm-" + std::to_string(config_.chip_number) + ":" + std::to_string(ch);
  }

  void create_channel(int ch) {
    Channel& c = ch_[ch];
    c = Channel{};
    c.exported = true;
    const std::string dir = channel_dir(ch);
    auto on_open = [this](bool) { return udev_left_ > 0 ? (--udev_left_, EACCES) : 0; };
    FileHooks period;
    period.store_written = false;
    period.on_open = on_open;
    period.on_write = [this, ch](std::string_view t) noexcept {
      Channel s = ch_[ch];
      int err = kstrtou64(t, 0, s.period);
      if (err == 0) err = apply(ch, s);
      if (err == 0) ch_[ch].period = s.period;
      record(ch, "period", t, err);
      return err;
    };
    period.on_read = [this, ch](char* b, std::size_t cap, std::size_t& len) noexcept {
      len = show_u64(ch_[ch].period, b, cap);
      return 0;
    };
    FileHooks duty;
    duty.store_written = false;
    duty.on_open = on_open;
    duty.on_write = [this, ch](std::string_view t) noexcept {
      Channel s = ch_[ch];
      int err = kstrtou64(t, 0, s.duty);
      if (err == 0) err = apply(ch, s);
      if (err == 0) ch_[ch].duty = s.duty;
      record(ch, "duty_cycle", t, err);
      return err;
    };
    duty.on_read = [this, ch](char* b, std::size_t cap, std::size_t& len) noexcept {
      len = show_u64(ch_[ch].duty, b, cap);
      return 0;
    };
    FileHooks enable;
    enable.store_written = false;
    enable.on_open = on_open;
    enable.on_write = [this, ch](std::string_view t) noexcept {
      std::int64_t v = 0;
      int err = kstrtos64(t, 0, v);
      if (err == 0 && v != 0 && v != 1) err = EINVAL;
      Channel s = ch_[ch];
      s.enabled = v == 1;
      if (err == 0) err = apply(ch, s);
      if (err == 0) ch_[ch].enabled = s.enabled;
      record(ch, "enable", t, err);
      return err;
    };
    enable.on_read = [this, ch](char* b, std::size_t cap, std::size_t& len) noexcept {
      len = show_u64(ch_[ch].enabled ? 1 : 0, b, cap);
      return 0;
    };
    FileHooks polarity;
    polarity.store_written = false;
    polarity.on_write = [this, ch](std::string_view t) noexcept {
      const std::string_view v = strip_newline(t);
      int err = 0;
      bool inv = false;
      if (v == "normal") {
        inv = false;
      } else if (v == "inversed") {
        inv = true;
      } else {
        err = EINVAL;
      }
      if (err == 0 && inv != ch_[ch].inversed && ch_[ch].enabled) err = EBUSY;
      if (err == 0) ch_[ch].inversed = inv;
      record(ch, "polarity", t, err);
      return err;
    };
    polarity.on_read = [this, ch](char* b, std::size_t cap, std::size_t& len) noexcept {
      const int n = std::snprintf(b, cap, "%s\n", ch_[ch].inversed ? "inversed" : "normal");
      len = n < 0 ? 0 : static_cast<std::size_t>(n);
      return 0;
    };
    fs_.add_file(dir + "/period", std::move(period));
    fs_.add_file(dir + "/duty_cycle", std::move(duty));
    fs_.add_file(dir + "/enable", std::move(enable));
    fs_.add_file(dir + "/polarity", std::move(polarity));
    if (config_.layout == PwmLayout::Dash) {
      fs_.add_symlink(class_link(ch), "../../devices" + dir.substr(std::strlen("/sys/devices")));
    }
  }

  MemorySysfs& fs_;
  SimPwmChipConfig config_;
  std::string chip_dir_;
  Channel ch_[max_channels];
  std::vector<PwmWrite> log_;
  int udev_left_ = 0;
};

inline tiltctl::Result<std::unique_ptr<SimPwmChip>> SimPwmChip::install(
    MemorySysfs& fs, const SimPwmChipConfig& config) {
  using R = tiltctl::Result<std::unique_ptr<SimPwmChip>>;
  char* end = nullptr;
  const unsigned long base = std::strtoul(config.epwmss.c_str(), &end, 16);
  if (config.epwmss.empty() || *end != '\0' || base == 0) {
    return R::failure(tiltctl::Status::InvalidArgument,
                      "SimPwmChip: epwmss \"" + config.epwmss + "\" is not a hex address");
  }
  if (config.npwm < 1 || config.npwm > max_channels || config.chip_number < 0) {
    return R::failure(tiltctl::Status::InvalidArgument,
                      "SimPwmChip: npwm must be 1 or 2 and chip_number >= 0");
  }
  std::unique_ptr<SimPwmChip> chip(new SimPwmChip(fs, config));
  chip->log_.reserve(config.log_capacity);
  chip->udev_left_ = config.udev_denials;
  char ss[24], dev[24];
  std::snprintf(ss, sizeof ss, "%08lx", base);
  std::snprintf(dev, sizeof dev, "%08lx", base + 0x200UL);
  const std::string rel = std::string("platform/ocp/") + ss + ".epwmss/" + dev + "." +
                          config.device_suffix + "/pwm/pwmchip" +
                          std::to_string(config.chip_number);
  chip->chip_dir_ = "/sys/devices/" + rel;
  SimPwmChip* self = chip.get();
  fs.add_file(chip->chip_dir_ + "/npwm", std::to_string(config.npwm) + "\n", false);
  FileHooks exp;
  exp.store_written = false;
  exp.on_write = [self](std::string_view t) { return self->store_export(t); };
  exp.on_read = [](char*, std::size_t, std::size_t& len) noexcept {
    len = 0;
    return EACCES;  // write-only (0200)
  };
  fs.add_file(chip->chip_dir_ + "/export", std::move(exp));
  FileHooks unexp;
  unexp.store_written = false;
  unexp.on_write = [self](std::string_view t) { return self->store_unexport(t); };
  fs.add_file(chip->chip_dir_ + "/unexport", std::move(unexp));
  fs.add_symlink("/sys/class/pwm/pwmchip" + std::to_string(config.chip_number),
                 "../../devices/" + rel);
  return R(std::move(chip));
}

}  // namespace trbc::sim
