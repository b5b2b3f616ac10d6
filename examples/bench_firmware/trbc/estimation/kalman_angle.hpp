#pragma once
/// \file
/// `KalmanAngle`: the two-state (angle, gyro bias) Kalman filter that fuses a gyro rate with an
/// accelerometer angle, re-derived from its model (docs/board.md §3; the equations
/// below are this file's own derivation, in radians).
///
/// Model, per step of dt [s]: θₖ = θₖ₋₁ + dt (ωₖ − bₖ₋₁) + w_θ, bₖ = bₖ₋₁ + w_b; measurement
/// zₖ = θₖ + v. So F = [[1, −dt], [0, 1]], H = [1, 0], Q_d = diag(q_angle, q_bias)·dt (the
/// process noise is white in continuous time, its variance grows with dt) and R = r_measure.
///   predict:  θ ← θ + dt (ω − b);  P ← F P Fᵀ + Q_d, written out:
///             P00 += dt (dt P11 − P01 − P10 + q_angle), P01 −= dt P11, P10 −= dt P11,
///             P11 += q_bias dt
///   correct:  S = P00 + R, K = [P00, P10] / S, y = z − θ, θ += K0 y, b += K1 y,
///             P ← (I − K H) P using the *pre-update* P00 and P01 for every entry
///             (updating in place would use the already-corrected P00, P01 for P10, P11).
/// The gains are independent of the angle unit (K0 is dimensionless, K1 in 1/s): the
/// tuning, given in degree units as commonly published, is converted to rad² internally and
/// the filter behaves as the degree version does. Q is per second but R per sample, so the
/// steady gain depends on dt: at 50 Hz K0 ≈ 0.048, K1 ≈ −0.044 /s (TKJ defaults); set
/// `r_reference_dt` to keep the same continuous-time filter when the rate changes.
#include <cmath>

namespace trbc::estimation {

/// Noise intensities, in degree units (TKJ defaults).
struct KalmanAngleTuning {
  double q_angle = 0.001;   ///< [deg²/s] angle process noise (per second of dt)
  double q_bias = 0.003;    ///< [(deg/s)²/s] bias random-walk intensity
  double r_measure = 0.03;  ///< [deg²] accelerometer-angle variance per sample
  /// [s] when > 0: r_measure is the variance at this sample period, and the variance used at
  /// a step of dt is r_measure·r_reference_dt/dt (white noise averaged over the sample), so the
  /// filter's continuous-time behaviour does not change with the rate. 0: R = r_measure always.
  double r_reference_dt = 0;
};

/// The filter. Run-time calls are noexcept, allocation-free and fixed-time.
class KalmanAngle {
 public:
  explicit KalmanAngle(const KalmanAngleTuning& tuning = {}) noexcept { set_tuning(tuning); }

  /// Changes the noise intensities (keeps the state). \pre finite, q >= 0, r > 0.
  void set_tuning(const KalmanAngleTuning& tuning) noexcept {
    constexpr double d2r = 3.14159265358979323846 / 180.0;
    q_angle_ = tuning.q_angle * d2r * d2r;
    q_bias_ = tuning.q_bias * d2r * d2r;
    r_ = tuning.r_measure * d2r * d2r;
    r_dt_ = tuning.r_reference_dt;
  }

  /// Sets the angle [rad] (the first accelerometer angle), bias 0 and P = 0.
  void reset(double angle) noexcept {
    theta_ = angle;
    bias_ = 0;
    rate_ = 0;
    p00_ = p01_ = p10_ = p11_ = 0;
    k0_ = k1_ = 0;
  }

  /// One predict + correct step.
  /// \param measured_angle [rad] accelerometer angle z; NaN skips the correction.
  /// \param gyro_rate [rad/s] measured rate ω (bias included); NaN skips the prediction.
  /// \param dt [s] time since the previous update (measure it); not finite or <= 0 skips the
  ///        prediction.
  /// The innovation is wrapped to (−π, π] and the angle kept there, so a tilt through ±180°
  /// does not make the filter swing the long way round.
  /// \return the angle estimate [rad]. Run time.
  double update(double measured_angle, double gyro_rate, double dt) noexcept {
    if (std::isfinite(gyro_rate) && std::isfinite(dt) && dt > 0) {
      rate_ = gyro_rate - bias_;
      theta_ += dt * rate_;
      p00_ += dt * (dt * p11_ - p01_ - p10_ + q_angle_);
      p01_ -= dt * p11_;
      p10_ -= dt * p11_;
      p11_ += q_bias_ * dt;
    }
    if (std::isfinite(measured_angle)) {
      const double r = r_dt_ > 0 && std::isfinite(dt) && dt > 0 ? r_ * r_dt_ / dt : r_;
      const double s = p00_ + r;
      k0_ = p00_ / s;
      k1_ = p10_ / s;
      const double y = wrap(measured_angle - theta_);
      theta_ = wrap(theta_ + k0_ * y);
      bias_ += k1_ * y;
      const double p00 = p00_, p01 = p01_;
      p00_ -= k0_ * p00;
      p01_ -= k0_ * p01;
      p10_ -= k1_ * p00;
      p11_ -= k1_ * p01;
    }
    return theta_;
  }

  /// [rad] the angle estimate.
  double angle() const noexcept { return theta_; }
  /// [rad/s] the gyro bias estimate.
  double bias() const noexcept { return bias_; }
  /// [rad/s] the unbiased rate ω − b of the last prediction.
  double rate() const noexcept { return rate_; }
  /// The error covariance P (rad², rad²/s, (rad/s)²), row/col 0 = angle, 1 = bias.
  double P(int row, int col) const noexcept {
    return row == 0 ? (col == 0 ? p00_ : p01_) : (col == 0 ? p10_ : p11_);
  }
  /// The last correction's gains: K0 (angle, dimensionless), K1 (bias, [1/s]).
  double gain_angle() const noexcept { return k0_; }
  double gain_bias() const noexcept { return k1_; }

 private:
  static double wrap(double a) noexcept {
    constexpr double two_pi = 6.283185307179586476925;
    if (a > -3.14159265358979323846 && a <= 3.14159265358979323846) return a;
    double w = std::remainder(a, two_pi);
    if (w <= -3.14159265358979323846) w += two_pi;
    return w;
  }

  double q_angle_ = 0, q_bias_ = 0, r_ = 0, r_dt_ = 0;
  double theta_ = 0, bias_ = 0, rate_ = 0;
  double p00_ = 0, p01_ = 0, p10_ = 0, p11_ = 0;
  double k0_ = 0, k1_ = 0;
};

/// [rad] the tilt about the IMU's x axis from the accelerometer at rest: the sensor reads
/// a = [0, g sin θ, g cos θ], so θ = atan2(a_y, a_z) (full ±π range). Run time.
inline double accel_angle(double a_y, double a_z) noexcept { return std::atan2(a_y, a_z); }

}  // namespace trbc::estimation
