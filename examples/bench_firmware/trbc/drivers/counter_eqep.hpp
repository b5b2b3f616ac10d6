#pragma once
/// \file
/// `CounterEqep`: an eQEP through the Linux counter subsystem (drivers/counter/ti-eqep.c,
/// kernels 5.4+; Documentation/ABI/testing/sysfs-bus-counter):
/// /sys/bus/counter/devices/counterX/{name, count0/{count, ceiling, enable, function}}.
/// The counterX numbers follow probe order, which is not fixed, so the counter is found by its
/// `name` (the DT node, "48304180.counter") or its `device` symlink. `count` is the unsigned
/// 32-bit QPOSCNT, which wraps modulo ceiling + 1; it is unwrapped here to a 64-bit count.
#include <cerrno>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <string>
#include <utility>

#include <tiltctl/core/result.hpp>

#include "trbc/drivers/sysfs_text.hpp"
#include "trbc/hal/quad_counter.hpp"
#include "trbc/hal/sysfs.hpp"

namespace trbc::drivers {

/// One count channel (count0) of a counter-subsystem eQEP.
class CounterEqep final : public hal::QuadCounter {
 public:
  /// The largest ceiling: QPOSMAX = 2^32 − 1, so the count wraps modulo 2^32.
  static constexpr std::uint64_t max_ceiling = 4294967295ULL;

  /// An unopened counter (what a failed `open` holds); calls fail with EBADF.
  CounterEqep() = default;

  /// Finds counterX whose `name` is `device` or "<device>.<anything>" ("48304180" matches
  /// "48304180.counter"), else whose `device` symlink ends in such a name; then initialises
  /// it: ceiling = `ceiling`, function = "quadrature x4", enable = 1, count = 0 (in this order:
  /// the count stays 0 while QPOSMAX is 0, and a count above the ceiling is refused).
  /// \param ceiling the wrap point (count runs 0…ceiling); the default gives a plain u32.
  /// \return a failure naming the directory searched (with the names found) or the file whose
  ///         open/write failed. Design time.
  static tiltctl::Result<CounterEqep> open(hal::Sysfs& sysfs, const std::string& device,
                                           std::uint64_t ceiling = max_ceiling);

  /// The count since `zero()` (or open), unwrapped: each read adds the difference to the
  /// previous raw count taken modulo ceiling + 1 into [−(ceiling+1)/2, (ceiling+1)/2) (the
  /// int32 difference when ceiling = 2^32 − 1). Correct while the shaft turns less than half
  /// a wrap between reads. \return EIO for unparsable text or a count above the ceiling,
  /// else the read's errno (state unchanged). Run time: noexcept, no allocation.
  hal::IoStatus read(std::int64_t& count) noexcept override;
  /// Writes count = 0 and restarts the unwrap at 0. Run time.
  hal::IoStatus zero() noexcept override;

  /// The counter directory found ("/sys/bus/counter/devices/counter2").
  const std::string& directory() const noexcept { return dir_; }
  /// The ceiling in use (read back after writing it).
  std::uint64_t ceiling() const noexcept { return ceiling_; }

 private:
  std::unique_ptr<hal::Attribute> count_;
  std::string dir_;
  std::uint64_t ceiling_ = max_ceiling;
  std::uint64_t last_raw_ = 0;
  std::int64_t total_ = 0;
};

// ---------------------------------------------------------------------------------------------

namespace detail {

/// "48304180" matches "48304180" and "48304180.counter".
inline bool device_name_matches(const std::string& name, const std::string& device) {
  return name == device ||
         (name.size() > device.size() && name.compare(0, device.size(), device) == 0 &&
          name[device.size()] == '.');
}

}  // namespace detail

inline tiltctl::Result<CounterEqep> CounterEqep::open(hal::Sysfs& sysfs, const std::string& device,
                                                      std::uint64_t ceiling) {
  using R = tiltctl::Result<CounterEqep>;
  auto fail = [](const std::string& m) { return R::failure(tiltctl::Status::InvalidArgument, m); };
  if (device.empty()) return fail("CounterEqep: device is empty; give e.g. \"48304180\" (eQEP2)");
  if (ceiling == 0 || ceiling > max_ceiling) {
    return fail("CounterEqep " + device + ": ceiling " + std::to_string(ceiling) +
                " must be in 1…4294967295");
  }
  const std::string root = "/sys/bus/counter/devices";
  std::string found, seen;
  for (const std::string& entry : sysfs.list(root)) {
    if (entry.compare(0, 7, "counter") != 0) continue;
    const std::string dir = root + "/" + entry;
    std::string name;
    if (sysfs.exists(dir + "/name")) {
      auto t = read_text(sysfs, dir + "/name");
      if (t.ok()) name = t.value();
    }
    std::string link_name;
    if (sysfs.exists(dir + "/device")) {
      auto l = sysfs.read_link(dir + "/device");
      if (l.ok()) {
        const std::size_t s = l.value().find_last_of('/');
        link_name = s == std::string::npos ? l.value() : l.value().substr(s + 1);
      }
    }
    seen += (seen.empty() ? "" : ", ") + entry + " \"" + name + "\"";
    if (detail::device_name_matches(name, device) ||
        detail::device_name_matches(link_name, device)) {
      found = dir;
      break;
    }
  }
  if (found.empty()) {
    return fail(sysfs.describe(root) + ": no counter named \"" + device +
                ".counter\" (found: " + (seen.empty() ? std::string("none") : seen) +
                "); is the ti-eqep driver loaded and the eQEP enabled in the device tree?");
  }
  const std::string c0 = found + "/count0";
  auto ceil_a = open_attribute(sysfs, c0 + "/ceiling", true);
  auto func_a = open_attribute(sysfs, c0 + "/function", true);
  auto en_a = open_attribute(sysfs, c0 + "/enable", true);
  auto count_a = open_attribute(sysfs, c0 + "/count", true);
  for (auto* a : {&ceil_a, &func_a, &en_a, &count_a}) {
    if (!a->ok()) return tiltctl::detail::forward_failure<CounterEqep>(*a, "CounterEqep");
  }
  char num[24];
  const std::size_t n = format_u64(ceiling, num, sizeof num);
  const struct {
    hal::Attribute* attr;
    const char* file;
    std::string text;
  } steps[4] = {{ceil_a.value().get(), "/ceiling", std::string(num, n)},
                {func_a.value().get(), "/function", "quadrature x4"},
                {en_a.value().get(), "/enable", "1"},
                {count_a.value().get(), "/count", "0"}};
  for (const auto& s : steps) {
    const hal::IoStatus st = s.attr->write(s.text);
    if (!st.ok()) return fail(write_error(sysfs, c0 + s.file, s.text, st.error));
  }
  CounterEqep out;
  out.dir_ = found;
  out.ceiling_ = ceiling;
  char buf[32];
  std::size_t len = 0;
  std::uint64_t v = 0;
  if (ceil_a.value()->read(buf, sizeof buf, len).ok() && parse_u64(std::string_view(buf, len), v)) {
    if (v != ceiling) {
      return fail(sysfs.describe(c0 + "/ceiling") + " reads " + std::to_string(v) + " after " +
                  std::string(num, n) + " was written");
    }
  }
  out.count_ = std::move(count_a.value());
  return R(std::move(out));
}

inline hal::IoStatus CounterEqep::read(std::int64_t& count) noexcept {
  if (!count_) return hal::IoStatus::failure(EBADF, "eqep read: counter not open");
  char buf[32];
  std::size_t len = 0;
  const hal::IoStatus s = count_->read(buf, sizeof buf, len);
  if (!s.ok()) return hal::IoStatus::failure(s.error, "read count");
  std::uint64_t raw = 0;
  if (!parse_u64(std::string_view(buf, len), raw) || raw > ceiling_) {
    return hal::IoStatus::failure(EIO, "read count: not a count within the ceiling");
  }
  // Difference modulo M = ceiling + 1 (≤ 2^32, so all of this fits in 64 bits), centred.
  const std::uint64_t m = ceiling_ + 1;
  const std::uint64_t fwd = raw >= last_raw_ ? raw - last_raw_ : raw + m - last_raw_;  // [0, M)
  const std::int64_t diff = fwd >= (m + 1) / 2
                                ? static_cast<std::int64_t>(fwd) - static_cast<std::int64_t>(m)
                                : static_cast<std::int64_t>(fwd);
  total_ += diff;
  last_raw_ = raw;
  count = total_;
  return hal::IoStatus::success();
}

inline hal::IoStatus CounterEqep::zero() noexcept {
  if (!count_) return hal::IoStatus::failure(EBADF, "eqep zero: counter not open");
  const hal::IoStatus s = count_->write("0");
  if (!s.ok()) return hal::IoStatus::failure(s.error, "write count");
  last_raw_ = 0;
  total_ = 0;
  return s;
}

}  // namespace trbc::drivers
