#pragma once
/// \file
/// A lock file so that two firmware instances never drive the same outputs (docs/board.md
/// §4, one instance only): an exclusive, non-blocking flock(2) on the file, which then holds
/// the owner's PID. The kernel drops the lock when the process ends, however it ends (also
/// on SIGKILL or a crash), so a stale file never blocks a new run. A second instance is
/// refused with a message naming the file and the holder's PID. Design time.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <tiltctl/core/result.hpp>

namespace trbc::app {

class PidLock {
 public:
  /// Takes the lock on `path` (created 0644 if missing) and writes this process's PID.
  /// \return the held lock; a failure naming the file and, when another process holds it,
  ///         that process's PID ("… is held by process 1234 …").
  static tiltctl::Result<PidLock> acquire(const std::string& path) {
    using Out = tiltctl::Result<PidLock>;
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) {
      const int err = errno;
      return Out::failure(tiltctl::Status::InvalidArgument,
                          "lock file " + path + ": cannot open (" + std::strerror(err) +
                              "); give a writable run.lock_file");
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      std::string holder = "another process";
      char buf[32] = {};
      const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
      if (n > 0) {
        buf[n] = '\0';
        long pid = 0;
        if (std::sscanf(buf, "%ld", &pid) == 1 && pid > 0) holder = "process " + std::to_string(pid);
      }
      ::close(fd);
      if (err == EWOULDBLOCK) {
        return Out::failure(tiltctl::Status::InvalidArgument,
                            "lock file " + path + " is held by " + holder +
                                " (another trbc-bench drives these outputs); stop it first");
      }
      return Out::failure(tiltctl::Status::InvalidArgument,
                          "lock file " + path + ": cannot lock (" + std::strerror(err) + ")");
    }
    const std::string text = std::to_string(static_cast<long>(::getpid())) + "\n";
    if (::ftruncate(fd, 0) != 0 ||
        ::pwrite(fd, text.data(), text.size(), 0) != static_cast<ssize_t>(text.size())) {
      const int err = errno;
      ::close(fd);
      return Out::failure(tiltctl::Status::InvalidArgument,
                          "lock file " + path + ": cannot write the PID (" + std::strerror(err) +
                              ")");
    }
    PidLock lock;
    lock.fd_ = fd;
    lock.path_ = path;
    return Out(std::move(lock));
  }

  PidLock() = default;
  PidLock(PidLock&& o) noexcept : fd_(std::exchange(o.fd_, -1)), path_(std::move(o.path_)) {}
  PidLock& operator=(PidLock&& o) noexcept {
    if (this != &o) {
      release();
      fd_ = std::exchange(o.fd_, -1);
      path_ = std::move(o.path_);
    }
    return *this;
  }
  PidLock(const PidLock&) = delete;
  PidLock& operator=(const PidLock&) = delete;
  ~PidLock() { release(); }

  /// True while the lock is held.
  bool held() const noexcept { return fd_ >= 0; }
  const std::string& path() const noexcept { return path_; }

  /// Empties the file and drops the lock (the file stays: removing it could let a third
  /// instance lock a new file while a second one still holds the old one).
  void release() noexcept {
    if (fd_ < 0) return;
    if (::ftruncate(fd_, 0) != 0) {
      // nothing to do: the lock goes with the descriptor anyway
    }
    ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_ = -1;
  std::string path_;
};

}  // namespace trbc::app
