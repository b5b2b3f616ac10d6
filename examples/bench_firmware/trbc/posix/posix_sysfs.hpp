#pragma once
/// \file
/// `PosixSysfs`: the Linux backend of the sysfs seam. Absolute board paths ("/sys/class/pwm/…")
/// are mapped under a root prefix: "/" on the board, a temporary directory tree in tests (the
/// "fakeroot" backend). Attributes keep their file descriptor open for the run; reads are
/// pread(2) at offset 0 and writes pwrite(2) at offset 0.
///
/// The one difference between sysfs and a regular file is handled here and nowhere else: a
/// sysfs store replaces the whole value, but a shorter pwrite into a regular file leaves the
/// old trailing bytes ("1000000" over "3333333" reads "1000000", "5" over "10" reads "50").
/// So after a write to a *regular* file the file is truncated to the written length. (Sysfs
/// attributes also stat as regular files; they are told apart by the file system's magic
/// number, SYSFS_MAGIC, so a board attribute is never ftruncate'd.)
#include <dirent.h>
#include <fcntl.h>
#include <linux/magic.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/vfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <tiltctl/core/result.hpp>

#include "trbc/hal/sysfs.hpp"

namespace trbc::posix {

/// One open attribute file (sysfs, or a regular file of a fake tree). Owns the descriptor.
class PosixAttribute final : public hal::Attribute {
 public:
  /// Takes ownership of `fd`; `regular` = a regular file outside sysfs (truncate after writes).
  PosixAttribute(int fd, bool regular) noexcept : fd_(fd), regular_(regular) {}
  PosixAttribute(const PosixAttribute&) = delete;
  PosixAttribute& operator=(const PosixAttribute&) = delete;
  ~PosixAttribute() override {
    if (fd_ >= 0) ::close(fd_);
  }

  /// pwrite at offset 0 (one system call on sysfs), then ftruncate for a regular file.
  /// \return the errno of the failing call (EINVAL etc. as the kernel returns them); a short
  ///         write is reported as EIO. Run time: noexcept, no allocation.
  hal::IoStatus write(std::string_view text) noexcept override {
    const ssize_t n = ::pwrite(fd_, text.data(), text.size(), 0);
    if (n < 0) return hal::IoStatus::failure(errno, "pwrite");
    if (static_cast<std::size_t>(n) != text.size())
      return hal::IoStatus::failure(EIO, "short pwrite");
    if (regular_ && ::ftruncate(fd_, static_cast<off_t>(n)) != 0) {
      return hal::IoStatus::failure(errno, "ftruncate");
    }
    return hal::IoStatus::success();
  }

  /// pread at offset 0 of at most cap − 1 bytes, NUL-terminated. Run time: noexcept.
  hal::IoStatus read(char* buf, std::size_t cap, std::size_t& len) noexcept override {
    len = 0;
    if (buf == nullptr || cap == 0) return hal::IoStatus::failure(EINVAL, "pread: no buffer");
    const ssize_t n = ::pread(fd_, buf, cap - 1, 0);
    if (n < 0) {
      buf[0] = '\0';
      return hal::IoStatus::failure(errno, "pread");
    }
    len = static_cast<std::size_t>(n);
    buf[len] = '\0';
    return hal::IoStatus::success();
  }

 private:
  int fd_ = -1;
  bool regular_ = false;
};

/// The sysfs seam on a real (or fake, under `root`) file system.
class PosixSysfs final : public hal::Sysfs {
 public:
  /// \param root the prefix under which absolute paths are looked up: "/" on the board, or a
  ///        directory holding a fake "sys/…" tree. A trailing '/' is ignored.
  explicit PosixSysfs(std::string root = "/") : root_(std::move(root)) {
    while (root_.size() > 1 && root_.back() == '/') root_.pop_back();
    if (root_ == "/") root_.clear();
  }

  /// The root prefix ("" for "/").
  const std::string& root() const noexcept { return root_; }

  /// The host path of a board path: root + path.
  std::string map(const std::string& path) const { return root_ + path; }

  bool exists(const std::string& path) const override {
    struct stat st {};
    return ::lstat(map(path).c_str(), &st) == 0;
  }

  std::vector<std::string> list(const std::string& dir) const override {
    std::vector<std::string> names;
    DIR* d = ::opendir(map(dir).c_str());
    if (d == nullptr) return names;
    while (const dirent* e = ::readdir(d)) {
      const std::string name = e->d_name;
      if (name != "." && name != "..") names.push_back(name);
    }
    ::closedir(d);
    std::sort(names.begin(), names.end());
    return names;
  }

  tiltctl::Result<std::string> read_link(const std::string& path) const override {
    std::string buf(256, '\0');
    for (int i = 0; i < 8; ++i) {
      const ssize_t n = ::readlink(map(path).c_str(), &buf[0], buf.size());
      if (n < 0) {
        const int err = errno;
        return tiltctl::Result<std::string>::failure(
            tiltctl::Status::InvalidArgument, describe(path) + ": readlink: " + std::strerror(err));
      }
      if (static_cast<std::size_t>(n) < buf.size()) {
        buf.resize(static_cast<std::size_t>(n));
        return buf;
      }
      buf.resize(buf.size() * 2);
    }
    return tiltctl::Result<std::string>::failure(tiltctl::Status::InvalidArgument,
                                                 describe(path) + ": readlink: target too long");
  }

  tiltctl::Result<std::unique_ptr<hal::Attribute>> open(const std::string& path,
                                                        bool writable) override {
    using R = tiltctl::Result<std::unique_ptr<hal::Attribute>>;
    const std::string host = map(path);
    const int fd = ::open(host.c_str(), (writable ? O_RDWR : O_RDONLY) | O_CLOEXEC);
    if (fd < 0) {
      const int err = errno;
      return R::failure(tiltctl::Status::InvalidArgument,
                        host + ": " + std::strerror(err) +
                            (err == EACCES ? " (run as root or add the udev rules of the group "
                                             "owning the attribute)"
                                           : ""));
    }
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
      const int err = errno;
      ::close(fd);
      return R::failure(tiltctl::Status::InvalidArgument, host + ": fstat: " + std::strerror(err));
    }
    if (S_ISDIR(st.st_mode)) {
      ::close(fd);
      return R::failure(tiltctl::Status::InvalidArgument,
                        host + ": is a directory, not an attribute file");
    }
    struct statfs fs {};
    const bool on_sysfs = ::fstatfs(fd, &fs) == 0 && fs.f_type == SYSFS_MAGIC;
    const bool regular = S_ISREG(st.st_mode) && !on_sysfs;
    return R(std::unique_ptr<hal::Attribute>(new PosixAttribute(fd, regular)));
  }

  std::string describe(const std::string& path) const override { return map(path); }

 private:
  std::string root_;
};

}  // namespace trbc::posix
