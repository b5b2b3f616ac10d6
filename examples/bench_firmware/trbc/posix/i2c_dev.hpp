#pragma once
/// \file
/// `I2cDev`: the I2C seam on Linux's i2c-dev (Documentation/i2c/dev-interface.rst). One
/// combined transaction per call through I2C_RDWR (write the register pointer, repeated start,
/// read), so a 14-byte burst is one bus transaction. Adapter numbers are not stable ("can even
/// change from one boot to the next"): the adapter is found by its controller address
/// ("4819c000.i2c" is I2C2 on P9_19/P9_20) through the /sys/bus/i2c/devices/i2c-N symlinks.
#include <fcntl.h>
#include <linux/i2c-dev.h>
#include <linux/i2c.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>

#include <tiltctl/core/result.hpp>

#include "trbc/hal/i2c_bus.hpp"
#include "trbc/hal/sysfs.hpp"
#include "trbc/posix/posix_sysfs.hpp"

namespace trbc::posix {

/// An open /dev/i2c-N. Movable, not copyable; closes its descriptor.
class I2cDev final : public hal::I2cBus {
 public:
  /// A closed device (what a failed `open` holds); transfers fail with EBADF.
  I2cDev() noexcept = default;
  I2cDev(const I2cDev&) = delete;
  I2cDev& operator=(const I2cDev&) = delete;
  I2cDev(I2cDev&& other) noexcept
      : fd_(std::exchange(other.fd_, -1)), path_(std::move(other.path_)) {}
  I2cDev& operator=(I2cDev&& other) noexcept {
    if (this != &other) {
      close();
      fd_ = std::exchange(other.fd_, -1);
      path_ = std::move(other.path_);
    }
    return *this;
  }
  ~I2cDev() override { close(); }

  /// The device path of an adapter given as a device path ("/dev/i2c-2", returned as is) or as
  /// the controller's device name or address ("4819c000.i2c" or "4819c000"): the i2c-N entry
  /// of /sys/bus/i2c/devices whose symlink target has that name as a path component.
  /// \return "/dev/i2c-N", or a failure naming the directory searched and what was found.
  ///         Design time.
  static tiltctl::Result<std::string> resolve_adapter(const hal::Sysfs& sysfs,
                                                      const std::string& adapter) {
    using R = tiltctl::Result<std::string>;
    if (adapter.empty()) {
      return R::failure(tiltctl::Status::InvalidArgument,
                        "i2c adapter is empty; give \"/dev/i2c-N\" or a controller address such "
                        "as \"4819c000.i2c\"");
    }
    if (adapter[0] == '/') return adapter;
    const std::string dir = "/sys/bus/i2c/devices";
    std::string seen;
    for (const std::string& name : sysfs.list(dir)) {
      if (name.compare(0, 4, "i2c-") != 0 || name.size() == 4) continue;
      const auto link = sysfs.read_link(dir + "/" + name);
      if (!link.ok()) continue;
      seen += (seen.empty() ? "" : ", ") + name + " -> " + link.value();
      if (has_component(link.value(), adapter)) return "/dev/" + name;
    }
    return R::failure(tiltctl::Status::InvalidArgument,
                      sysfs.describe(dir) + ": no i2c-N adapter under controller \"" + adapter +
                          "\" (" + (seen.empty() ? std::string("no adapters") : seen) +
                          "); check the device tree / pinmux, or give the /dev/i2c-N path");
  }

  /// Opens the adapter (see `resolve_adapter`; the symlinks and the device are looked up under
  /// `root`), checks that it is an i2c-dev character device that supports plain I2C
  /// (I2C_FUNCS has I2C_FUNC_I2C, needed by I2C_RDWR) and sets the bus timeout (I2C_TIMEOUT,
  /// so a bus held low cannot block a read for long).
  /// \param timeout_ms [ms] the adapter timeout, rounded up to the 10 ms units of I2C_TIMEOUT.
  /// \return a failure naming the device path and the errno text. Design time.
  static tiltctl::Result<I2cDev> open(const std::string& root, const std::string& adapter,
                                      int timeout_ms = 20) {
    using R = tiltctl::Result<I2cDev>;
    PosixSysfs sysfs(root);
    auto dev = resolve_adapter(sysfs, adapter);
    if (!dev.ok()) return tiltctl::detail::forward_failure<I2cDev>(dev, "i2c open");
    const std::string path = sysfs.map(dev.value());
    if (timeout_ms <= 0) {
      return R::failure(tiltctl::Status::InvalidArgument,
                        path + ": timeout_ms must be > 0 (a bus held low would block reads)");
    }
    I2cDev out;
    out.path_ = path;
    out.fd_ = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
    if (out.fd_ < 0) {
      const int err = errno;
      return R::failure(tiltctl::Status::InvalidArgument,
                        path + ": " + std::strerror(err) +
                            (err == ENOENT ? " (load i2c-dev: modprobe i2c-dev)" : "") +
                            (err == EACCES ? " (run as root or join the i2c group)" : ""));
    }
    struct stat st {};
    if (::fstat(out.fd_, &st) != 0 || !S_ISCHR(st.st_mode)) {
      return R::failure(tiltctl::Status::InvalidArgument,
                        path + ": not an i2c-dev character device (give /dev/i2c-N)");
    }
    unsigned long funcs = 0;
    if (::ioctl(out.fd_, I2C_FUNCS, &funcs) != 0) {
      const int err = errno;
      return R::failure(
          tiltctl::Status::InvalidArgument,
          path + ": I2C_FUNCS: " + std::strerror(err) + " (not an i2c-dev character device?)");
    }
    if ((funcs & I2C_FUNC_I2C) == 0) {
      return R::failure(tiltctl::Status::InvalidArgument,
                        path +
                            ": the adapter does not support plain I2C transfers (I2C_FUNC_I2C; "
                            "SMBus-only adapters such as i2c-stub cannot do I2C_RDWR)");
    }
    const unsigned long ticks = static_cast<unsigned long>((timeout_ms + 9) / 10);
    if (::ioctl(out.fd_, I2C_TIMEOUT, ticks) != 0) {
      const int err = errno;
      return R::failure(tiltctl::Status::InvalidArgument,
                        path + ": I2C_TIMEOUT: " + std::strerror(err));
    }
    return R(std::move(out));
  }

  /// One I2C_RDWR transaction: a write message of n_tx bytes, then (if n_rx > 0) a read
  /// message of n_rx bytes after a repeated start, one STOP at the end.
  /// \return the ioctl's errno (ENXIO/EREMOTEIO NACK, ETIMEDOUT, EBUSY, EIO …); EINVAL for an
  ///         empty transfer or a length over 65535; EBADF when closed. Run time: noexcept.
  hal::IoStatus transfer(std::uint8_t address, const std::uint8_t* tx, std::size_t n_tx,
                         std::uint8_t* rx, std::size_t n_rx) noexcept override {
    if (fd_ < 0) return hal::IoStatus::failure(EBADF, "i2c transfer: device not open");
    if ((n_tx == 0 && n_rx == 0) || n_tx > 0xFFFF || n_rx > 0xFFFF) {
      return hal::IoStatus::failure(EINVAL, "i2c transfer: bad length");
    }
    i2c_msg msgs[2]{};
    std::uint32_t n = 0;
    if (n_tx > 0) {
      msgs[n].addr = address;
      msgs[n].flags = 0;
      msgs[n].len = static_cast<std::uint16_t>(n_tx);
      msgs[n].buf = const_cast<std::uint8_t*>(tx);  // the kernel only reads a write message
      ++n;
    }
    if (n_rx > 0) {
      msgs[n].addr = address;
      msgs[n].flags = I2C_M_RD;
      msgs[n].len = static_cast<std::uint16_t>(n_rx);
      msgs[n].buf = rx;
      ++n;
    }
    i2c_rdwr_ioctl_data data{msgs, n};
    if (::ioctl(fd_, I2C_RDWR, &data) < 0) return hal::IoStatus::failure(errno, "i2c transfer");
    return hal::IoStatus::success();
  }

  /// The device path opened ("" when closed).
  const std::string& path() const noexcept { return path_; }
  /// True when open.
  bool is_open() const noexcept { return fd_ >= 0; }

 private:
  // "a/b/4819c000.i2c/i2c-2" has the component "4819c000.i2c"; "4819c000" matches it too.
  static bool has_component(const std::string& target, const std::string& want) {
    std::size_t start = 0;
    while (start <= target.size()) {
      std::size_t end = target.find('/', start);
      if (end == std::string::npos) end = target.size();
      const std::string part = target.substr(start, end - start);
      if (part == want || part.compare(0, want.size() + 1, want + ".") == 0) return true;
      start = end + 1;
    }
    return false;
  }

  void close() noexcept {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

  int fd_ = -1;
  std::string path_;
};

}  // namespace trbc::posix
