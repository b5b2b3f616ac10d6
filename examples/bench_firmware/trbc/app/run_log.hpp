#pragma once
/// \file
/// The run's log: one row per RUN sample, all rows allocated before the loop (N is known),
/// filled by the loop without I/O or allocation, written as CSV after the run — also after a
/// fault stop or a stop request, then holding the rows up to the stop. The header names every
/// column with its unit (angles in degrees, as in the tool's CSVs; times in µs or s).
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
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
