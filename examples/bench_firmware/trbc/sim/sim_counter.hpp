#pragma once
/// \file
/// `SimCounter`: one eQEP as Linux shows it, installed into a `MemorySysfs`, in either ABI:
///   - the counter subsystem (ti-eqep): /sys/bus/counter/devices/counterX → the device's
///     counterX/{name, num_counts, device, count0/{count, ceiling, enable, function,
///     function_available}}. `count` is QPOSCNT, which runs modulo ceiling + 1 (QPOSMAX) and
///     stays 0 while the ceiling is 0 (its reset value, until written); a count above the
///     ceiling is EINVAL; the u64 stores are kstrtou64 base 0, enable is kstrtobool;
///   - the legacy TI driver: /sys/devices/platform/ocp/<epwmss>.epwmss/<addr>.eqep/{enabled,
///     position, period, mode}, QPOSMAX = 2^32 − 1, position shown as s32, writable in absolute
///     mode (mode 0). Relative mode (the per-period latch) is not modelled: position reads 0.
/// `set_position(counts)` says where the shaft has turned to (x4 counts since power-up); the
/// counter follows by the difference while enabled. Run time: no allocation.
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <string_view>

#include <tiltctl/core/result.hpp>

#include "trbc/sim/kernel_parse.hpp"
#include "trbc/sim/memory_sysfs.hpp"

namespace trbc::sim {

enum class CounterLayout {
  CounterSubsystem,  ///< /sys/bus/counter/devices/counterX (kernels 5.4+)
  LegacyEqep,        ///< …/<addr>.eqep/{enabled, position, period, mode} (TI 4.x)
};

struct SimCounterConfig {
  std::string device = "48304180";  ///< eQEP address (hex); its EPWMSS is rounded down to 4 KiB
  int counter_index = 0;            ///< X of counterX (probe order: not tied to the device)
  CounterLayout layout = CounterLayout::CounterSubsystem;
  std::string name;  ///< counterX/name; "" = "<device>.counter"
};

class SimCounter {
 public:
  SimCounter(const SimCounter&) = delete;
  SimCounter& operator=(const SimCounter&) = delete;

  /// Installs the tree into `fs` (which must outlive the counter; the counter must outlive
  /// every attribute opened on it). \return a failure for a bad address.
  static tiltctl::Result<std::unique_ptr<SimCounter>> install(MemorySysfs& fs,
                                                              const SimCounterConfig& config);

  /// The shaft is now at `counts` (x4 edges since power-up). While enabled, the register
  /// moves by the difference, modulo ceiling + 1. Run time.
  void set_position(std::int64_t counts) noexcept {
    const std::int64_t delta = counts - position_;
    position_ = counts;
    if (!enabled_) return;
    const std::uint64_t m = ceiling_ + 1;  // <= 2^32
    const std::int64_t sm = static_cast<std::int64_t>(m);
    std::int64_t r = static_cast<std::int64_t>(reg_) + delta % sm;
    r %= sm;
    if (r < 0) r += sm;
    reg_ = static_cast<std::uint64_t>(r);
  }

  /// QPOSCNT, in [0, ceiling].
  std::uint64_t register_value() const noexcept { return reg_; }
  std::uint64_t ceiling() const noexcept { return ceiling_; }
  bool enabled() const noexcept { return enabled_; }
  /// counter subsystem: the function's name; legacy: "".
  const char* function() const noexcept { return function_; }
  /// legacy: 0 absolute, 1 relative.
  int mode() const noexcept { return mode_; }
  /// The directory installed (canonical): counterX or <addr>.eqep.
  const std::string& directory() const noexcept { return dir_; }

 private:
  SimCounter() = default;

  static std::size_t print(char* b, std::size_t cap, const char* fmt, long long v) noexcept {
    const int n = std::snprintf(b, cap, fmt, v);
    return n < 0 ? 0 : static_cast<std::size_t>(n);
  }

  void install_counter(MemorySysfs& fs, const std::string& ocp_dev, const SimCounterConfig& c);
  void install_legacy(MemorySysfs& fs, const std::string& eqep_dir);

  std::string dir_;
  std::int64_t position_ = 0;
  std::uint64_t reg_ = 0;
  std::uint64_t ceiling_ = 0;  // QPOSMAX reset value
  bool enabled_ = false;
  const char* function_ = "quadrature x4";
  int mode_ = 0;
  std::uint64_t period_ = 0;
};

inline void SimCounter::install_counter(MemorySysfs& fs, const std::string& ocp_dev,
                                        const SimCounterConfig& c) {
  const std::string x = "counter" + std::to_string(c.counter_index);
  dir_ = ocp_dev + "/" + x;
  const std::string dev_name = ocp_dev.substr(ocp_dev.find_last_of('/') + 1);
  fs.add_file(dir_ + "/name", (c.name.empty() ? dev_name : c.name) + "\n", false);
  fs.add_file(dir_ + "/num_counts", "1\n", false);
  fs.add_symlink(dir_ + "/device", "../../" + dev_name);
  fs.add_symlink("/sys/bus/counter/devices/" + x,
                 "../../../devices" + dir_.substr(std::string("/sys/devices").size()));
  const std::string c0 = dir_ + "/count0";
  FileHooks count;
  count.store_written = false;
  count.on_write = [this](std::string_view t) noexcept {
    std::uint64_t v = 0;
    const int err = kstrtou64(t, 0, v);
    if (err != 0) return err;
    if (v > ceiling_) return EINVAL;
    reg_ = v;
    return 0;
  };
  count.on_read = [this](char* b, std::size_t cap, std::size_t& len) noexcept {
    len = print(b, cap, "%lld\n", static_cast<long long>(reg_));
    return 0;
  };
  FileHooks ceiling;
  ceiling.store_written = false;
  ceiling.on_write = [this](std::string_view t) noexcept {
    std::uint64_t v = 0;
    const int err = kstrtou64(t, 0, v);
    if (err != 0) return err;
    if (v > 0xFFFFFFFFULL) return ERANGE;  // QPOSMAX is 32 bits
    ceiling_ = v;
    return 0;
  };
  ceiling.on_read = [this](char* b, std::size_t cap, std::size_t& len) noexcept {
    len = print(b, cap, "%lld\n", static_cast<long long>(ceiling_));
    return 0;
  };
  FileHooks enable;
  enable.store_written = false;
  enable.on_write = [this](std::string_view t) noexcept {
    bool v = false;
    const int err = kstrtobool(t, v);
    if (err == 0) enabled_ = v;
    return err;
  };
  enable.on_read = [this](char* b, std::size_t cap, std::size_t& len) noexcept {
    len = print(b, cap, "%lld\n", enabled_ ? 1 : 0);
    return 0;
  };
  FileHooks function;
  function.store_written = false;
  function.on_write = [this](std::string_view t) noexcept {
    static const char* const names[] = {"quadrature x4", "pulse-direction", "increase", "decrease"};
    const std::string_view v = strip_newline(t);
    for (const char* n : names) {
      if (v == n) {
        function_ = n;
        return 0;
      }
    }
    return EINVAL;
  };
  function.on_read = [this](char* b, std::size_t cap, std::size_t& len) noexcept {
    const int n = std::snprintf(b, cap, "%s\n", function_);
    len = n < 0 ? 0 : static_cast<std::size_t>(n);
    return 0;
  };
  fs.add_file(c0 + "/count", std::move(count));
  fs.add_file(c0 + "/ceiling", std::move(ceiling));
  fs.add_file(c0 + "/enable", std::move(enable));
  fs.add_file(c0 + "/function", std::move(function));
  fs.add_file(c0 + "/function_available", "quadrature x4\npulse-direction\nincrease\ndecrease\n",
              false);
}

inline void SimCounter::install_legacy(MemorySysfs& fs, const std::string& eqep_dir) {
  dir_ = eqep_dir;
  ceiling_ = 0xFFFFFFFFULL;  // the legacy driver sets QPOSMAX at probe
  FileHooks enabled;
  enabled.store_written = false;
  enabled.on_write = [this](std::string_view t) noexcept {
    std::uint64_t v = 0;
    const int err = kstrtou64(t, 0, v);
    if (err != 0) return err;
    if (v > 255) return ERANGE;  // kstrtou8
    enabled_ = v != 0;
    return 0;
  };
  enabled.on_read = [this](char* b, std::size_t cap, std::size_t& len) noexcept {
    len = print(b, cap, "%lld\n", enabled_ ? 1 : 0);
    return 0;
  };
  FileHooks position;
  position.store_written = false;
  position.on_write = [this](std::string_view t) noexcept {
    std::int64_t v = 0;
    const int err = kstrtos64(t, 0, v);
    if (err != 0) return err;
    if (v < INT32_MIN || v > INT32_MAX) return ERANGE;  // kstrtos32
    if (mode_ == 0) reg_ = static_cast<std::uint32_t>(static_cast<std::int32_t>(v));
    return 0;
  };
  position.on_read = [this](char* b, std::size_t cap, std::size_t& len) noexcept {
    const std::int32_t shown =
        mode_ == 0 ? static_cast<std::int32_t>(static_cast<std::uint32_t>(reg_)) : 0;
    len = print(b, cap, "%lld\n", shown);
    return 0;
  };
  FileHooks mode;
  mode.store_written = false;
  mode.on_write = [this](std::string_view t) noexcept {
    std::uint64_t v = 0;
    const int err = kstrtou64(t, 0, v);
    if (err != 0) return err;
    if (v > 1) return EINVAL;
    mode_ = static_cast<int>(v);
    return 0;
  };
  mode.on_read = [this](char* b, std::size_t cap, std::size_t& len) noexcept {
    len = print(b, cap, "%lld\n", mode_);
    return 0;
  };
  FileHooks period;
  period.store_written = false;
  period.on_write = [this](std::string_view t) noexcept { return kstrtou64(t, 0, period_); };
  period.on_read = [this](char* b, std::size_t cap, std::size_t& len) noexcept {
    len = print(b, cap, "%lld\n", static_cast<long long>(period_));
    return 0;
  };
  fs.add_file(dir_ + "/enabled", std::move(enabled));
  fs.add_file(dir_ + "/position", std::move(position));
  fs.add_file(dir_ + "/mode", std::move(mode));
  fs.add_file(dir_ + "/period", std::move(period));
}

inline tiltctl::Result<std::unique_ptr<SimCounter>> SimCounter::install(
    MemorySysfs& fs, const SimCounterConfig& config) {
  using R = tiltctl::Result<std::unique_ptr<SimCounter>>;
  char* end = nullptr;
  const unsigned long addr = std::strtoul(config.device.c_str(), &end, 16);
  if (config.device.empty() || *end != '\0' || addr == 0 || config.counter_index < 0) {
    return R::failure(
        tiltctl::Status::InvalidArgument,
        "SimCounter: device \"" + config.device + "\" is not a hex address, or counter_index < 0");
  }
  char ss[24], dev[24];
  std::snprintf(ss, sizeof ss, "%08lx", addr & ~0xFFFUL);
  std::snprintf(dev, sizeof dev, "%08lx", addr);
  const std::string epwmss = std::string("/sys/devices/platform/ocp/") + ss + ".epwmss/";
  std::unique_ptr<SimCounter> c(new SimCounter());
  if (config.layout == CounterLayout::CounterSubsystem) {
    c->install_counter(fs, epwmss + dev + ".counter", config);
  } else {
    c->install_legacy(fs, epwmss + dev + ".eqep");
  }
  return R(std::move(c));
}

}  // namespace trbc::sim
