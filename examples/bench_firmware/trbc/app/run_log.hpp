#pragma once
/// \file
/// The run's log: one row per RUN sample, all rows allocated before the loop (N is known),
/// filled by the loop without I/O or allocation, written as CSV after the run — also after a
/// fault stop or a stop request, then holding the rows up to the stop. The header names every
/// column with its unit (angles in degrees, as in the tool's CSVs; times in µs or s).
///
/// The file itself is opened at start-up, before any output is armed (LogFile): a log that
/// cannot be written stops the firmware before it moves anything, instead of after the run.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include <tiltctl/core/result.hpp>

namespace trbc::app {

/// One RUN sample. Angles [rad] and rates [rad/s] inside (written in deg, deg/s).
struct RunLogRow {
  std::int64_t k = 0;           ///< sample index in the run (grid slot: skipped slots count)
  double t = 0;                 ///< [s] time of the sample's deadline since RUN started
  double theta1 = 0, theta2 = 0;          ///< encoders [rad]
  double theta4 = 0;                      ///< Kalman estimate [rad]
  double theta1_dot = 0, theta2_dot = 0;  ///< encoder rates [rad/s]
  double theta4_dot = 0;                  ///< gyro rate less the estimated bias [rad/s]
  double theta1_ref = 0, theta2_ref = 0;  ///< references [rad]
  double accel_angle = 0;                 ///< θ4 from the accelerometer [rad]
  double gyro = 0;                        ///< θ̇4 from the gyro, offset removed [rad/s]
  double f_cmd[2] = {0, 0};               ///< thrust commands [N]
  double alpha_cmd[2] = {0, 0};           ///< tilt commands [rad]
  double esc_us[2] = {0, 0};              ///< ESC pulses written [µs]
  double servo_us[2] = {0, 0};            ///< servo pulses written [µs]
  int clamped = 0;        ///< bit i: output i clamped (ESC1, ESC2, servo1, servo2)
  int qp_iterations = 0;  ///< the MPC's QP iterations (0 without MPC)
  int fallback = 0;       ///< 1: the MPC fell back this sample
  int sensor_faults = 0;  ///< consecutive sensor faults at this sample
  double compute_us = 0;  ///< [µs] the previous iteration's compute time (wake → sleep)
  double latency_us = 0;  ///< [µs] this sample's wake latency after its deadline
};

/// The CSV columns, in order.
inline constexpr const char* kRunLogColumns[] = {
    "k",          "t_s",          "theta1_deg",       "theta2_deg",     "theta4_deg",
    "theta1_dot_dps", "theta2_dot_dps", "theta4_dot_dps", "theta1_ref_deg", "theta2_ref_deg",
    "accel_theta4_deg", "gyro_dps",  "f1_cmd_N",        "f2_cmd_N",       "alpha1_cmd_deg",
    "alpha2_cmd_deg", "esc1_us",   "esc2_us",          "servo1_us",      "servo2_us",
    "clamped",    "qp_iterations", "fallback",        "sensor_faults",  "compute_us",
    "latency_us"};

/// The log's file, opened at start-up and written once after the run. Opening creates it when
/// missing but does not truncate it (an earlier log stays until this run's replaces it) and
/// reserves about the run's size on the disk (Linux fallocate, the size unchanged; skipped
/// where the file system cannot), so that a full disk is found before ARM. A file that this
/// process created and never wrote is removed when the LogFile goes (a run that never
/// started leaves no empty log). Move-only. Design time.
class LogFile {
 public:
  /// Bytes reserved per log row: a row of RunLog::csv() is about 200 characters.
  static constexpr std::uint64_t kReserveBytesPerRow = 256;

  LogFile() = default;
  LogFile(const LogFile&) = delete;
  LogFile& operator=(const LogFile&) = delete;
  LogFile(LogFile&& o) noexcept { *this = std::move(o); }
  LogFile& operator=(LogFile&& o) noexcept {
    if (this != &o) {
      close();
      fd_ = o.fd_;
      path_ = std::move(o.path_);
      created_ = o.created_;
      written_ = o.written_;
      o.fd_ = -1;
    }
    return *this;
  }
  ~LogFile() { close(); }

  /// Opens `path` for writing (see the class comment) and reserves `reserve_bytes`.
  /// \return the file, or a failure "log PATH: cannot open for writing (reason)" /
  ///         "log PATH: cannot reserve N bytes (reason)".
  static tiltctl::Result<LogFile> open(const std::string& path, std::uint64_t reserve_bytes) {
    using Out = tiltctl::Result<LogFile>;
    LogFile f;
    f.path_ = path;
    f.fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    f.created_ = f.fd_ >= 0;
    if (f.fd_ < 0 && errno == EEXIST) f.fd_ = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    if (f.fd_ < 0) {
      const int err = errno;
      return Out::failure(tiltctl::Status::InvalidArgument,
                          "log " + path + ": cannot open for writing (" + std::strerror(err) + ")");
    }
#if defined(__linux__) && defined(FALLOC_FL_KEEP_SIZE)
    if (f.regular() && reserve_bytes > 0 &&
        ::fallocate(f.fd_, FALLOC_FL_KEEP_SIZE, 0, static_cast<off_t>(reserve_bytes)) != 0) {
      const int err = errno;  // not supported by the file system: go on without the reservation
      if (err != EOPNOTSUPP && err != ENOSYS && err != EINVAL)
        return Out::failure(tiltctl::Status::InvalidArgument,
                            "log " + path + ": cannot reserve " + std::to_string(reserve_bytes) +
                                " bytes (" + std::strerror(err) + ")");
    }
#else
    (void)reserve_bytes;
#endif
    return Out(std::move(f));
  }

  /// Whether `path` could be opened for writing, leaving no trace (for a dry run): "" or
  /// "log PATH: cannot open for writing (reason)". An existing file is not modified.
  static std::string probe(const std::string& path) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd >= 0) {
      ::close(fd);
      ::unlink(path.c_str());
      return {};
    }
    int err = errno;
    if (err == EEXIST) {
      const int fd2 = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
      if (fd2 >= 0) {
        ::close(fd2);
        return {};
      }
      err = errno;
    }
    return "log " + path + ": cannot open for writing (" + std::strerror(err) + ")";
  }

  /// Replaces the file's content by `text` and flushes it to the disk.
  /// \return true, or a failure "log PATH: cannot write (reason)".
  tiltctl::Result<bool> replace(const std::string& text) {
    using Out = tiltctl::Result<bool>;
    auto fail = [&](int err) {
      return Out::failure(tiltctl::Status::InvalidArgument,
                          "log " + path_ + ": cannot write (" + std::strerror(err) + ")");
    };
    if (fd_ < 0) return fail(EBADF);
    const bool reg = regular();
    if (reg && (::ftruncate(fd_, 0) != 0 || ::lseek(fd_, 0, SEEK_SET) != 0)) return fail(errno);
    std::size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = ::write(fd_, text.data() + done, text.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return fail(n < 0 ? errno : EIO);
      done += static_cast<std::size_t>(n);
    }
    if (reg && ::fsync(fd_) != 0) return fail(errno);
    written_ = true;
    return true;
  }

  const std::string& path() const noexcept { return path_; }
  bool is_open() const noexcept { return fd_ >= 0; }

 private:
  bool regular() const noexcept {
    struct stat st {};
    return ::fstat(fd_, &st) == 0 && S_ISREG(st.st_mode);
  }
  void close() noexcept {
    if (fd_ < 0) return;
    ::close(fd_);
    fd_ = -1;
    if (created_ && !written_) ::unlink(path_.c_str());
  }

  int fd_ = -1;
  std::string path_;
  bool created_ = false;
  bool written_ = false;
};

class RunLog {
 public:
  /// \designtime Allocates `capacity` rows (the run's N samples).
  static tiltctl::Result<RunLog> make(std::size_t capacity) {
    if (capacity > 50'000'000)
      return tiltctl::Result<RunLog>::failure(tiltctl::Status::InvalidArgument,
                                              "run log: more than 5e7 samples; shorten the run");
    RunLog log;
    log.rows_.resize(capacity);
    return log;
  }

  /// \realtime Appends a row; false (row dropped, counted) when the log is full.
  bool push(const RunLogRow& row) noexcept {
    if (size_ >= rows_.size()) {
      ++dropped_;
      return false;
    }
    rows_[size_++] = row;
    return true;
  }

  std::size_t size() const noexcept { return size_; }
  std::size_t capacity() const noexcept { return rows_.size(); }
  std::size_t dropped() const noexcept { return dropped_; }
  const RunLogRow& operator[](std::size_t i) const noexcept { return rows_[i]; }
  /// Forgets the rows (keeps the storage).
  void clear() noexcept { size_ = dropped_ = 0; }

  /// \designtime The CSV text: the header, then one line per row.
  std::string csv() const {
    std::string out;
    for (const char* c : kRunLogColumns) {
      if (!out.empty()) out += ',';
      out += c;
    }
    out += '\n';
    constexpr double kDeg = 180.0 / 3.14159265358979323846;
    char line[1024];
    for (std::size_t i = 0; i < size_; ++i) {
      const RunLogRow& r = rows_[i];
      std::snprintf(line, sizeof line,
                    "%lld,%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,"
                    "%.9g,%.3f,%.3f,%.3f,%.3f,%d,%d,%d,%d,%.3f,%.3f\n",
                    static_cast<long long>(r.k), r.t, r.theta1 * kDeg, r.theta2 * kDeg,
                    r.theta4 * kDeg, r.theta1_dot * kDeg, r.theta2_dot * kDeg,
                    r.theta4_dot * kDeg, r.theta1_ref * kDeg, r.theta2_ref * kDeg,
                    r.accel_angle * kDeg, r.gyro * kDeg, r.f_cmd[0], r.f_cmd[1],
                    r.alpha_cmd[0] * kDeg, r.alpha_cmd[1] * kDeg, r.esc_us[0], r.esc_us[1],
                    r.servo_us[0], r.servo_us[1], r.clamped, r.qp_iterations, r.fallback,
                    r.sensor_faults, r.compute_us, r.latency_us);
      out += line;
    }
    return out;
  }

  /// \designtime Writes the CSV to `path` (replacing it) and flushes it to the disk.
  /// \return true, or a failure naming the file.
  tiltctl::Result<bool> write_csv(const std::string& path) const {
    using Out = tiltctl::Result<bool>;
    const std::string text = csv();
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (f == nullptr) {
      const int err = errno;
      return Out::failure(tiltctl::Status::InvalidArgument,
                          "log " + path + ": cannot open for writing (" + std::strerror(err) + ")");
    }
    const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size();
    const bool flushed = std::fflush(f) == 0;
    const int err = errno;
    const bool closed = std::fclose(f) == 0;
    if (!written || !flushed || !closed) {
      return Out::failure(tiltctl::Status::InvalidArgument,
                          "log " + path + ": cannot write (" + std::strerror(err) + ")");
    }
    return true;
  }

 private:
  std::vector<RunLogRow> rows_;
  std::size_t size_ = 0;
  std::size_t dropped_ = 0;
};

}  // namespace trbc::app
