#include "trbc/estimation/kalman_angle.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <limits>

namespace test_kalman_angle {

using trbc::estimation::KalmanAngle;
using trbc::estimation::KalmanAngleTuning;
constexpr double kPi = 3.14159265358979323846;
constexpr double kD2r = kPi / 180.0;

// A deterministic standard normal (xorshift64* + Box–Muller), for reproducible noise.
struct KalmanTestNoise {
  std::uint64_t s = 0x9E3779B97F4A7C15ULL;
  double uniform() {
    s ^= s >> 12;
    s ^= s << 25;
    s ^= s >> 27;
    return static_cast<double>((s * 2685821657736338717ULL) >> 11) * 0x1.0p-53;
  }
  double normal() {
    const double u1 = uniform() + 1e-300, u2 = uniform();
    return std::sqrt(-2 * std::log(u1)) * std::cos(2 * kPi * u2);
  }
};

// The same filter in generic matrix form, as an independent reference: P⁻ = F P Fᵀ + Q dt,
// K = P⁻Hᵀ(H P⁻Hᵀ + R)⁻¹, P = (I − K H) P⁻ (I − K H)ᵀ + K R Kᵀ (Joseph form).
struct ReferenceRiccati {
  double P[2][2] = {{0, 0}, {0, 0}};
  double K[2] = {0, 0};
  void step(double qa, double qb, double r, double dt) {
    const double F[2][2] = {{1, -dt}, {0, 1}};
    double FP[2][2], M[2][2];
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) FP[i][j] = F[i][0] * P[0][j] + F[i][1] * P[1][j];
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) M[i][j] = FP[i][0] * F[j][0] + FP[i][1] * F[j][1];
    M[0][0] += qa * dt;
    M[1][1] += qb * dt;
    const double s = M[0][0] + r;
    K[0] = M[0][0] / s;
    K[1] = M[1][0] / s;
    const double A[2][2] = {{1 - K[0], 0}, {-K[1], 1}};
    double AM[2][2];
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) AM[i][j] = A[i][0] * M[0][j] + A[i][1] * M[1][j];
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j)
        P[i][j] = AM[i][0] * A[j][0] + AM[i][1] * A[j][1] + K[i] * r * K[j];
  }
};

TEST_CASE("KalmanAngle gains equal the matrix-form Riccati recursion; P stays symmetric",
          "[firmware][kalman]") {
  KalmanAngle k;
  k.reset(0.0);
  ReferenceRiccati ref;
  const double u = kD2r * kD2r;  // the tuning is in degrees
  for (int i = 0; i < 400; ++i) {
    const double dt = 0.02 + 0.004 * std::sin(i);  // changing dt
    k.update(0.0, 0.0, dt);
    ref.step(0.001 * u, 0.003 * u, 0.03 * u, dt);
    REQUIRE(k.gain_angle() == Approx(ref.K[0]).epsilon(1e-9));
    REQUIRE(k.gain_bias() == Approx(ref.K[1]).epsilon(1e-9));
    REQUIRE(k.P(0, 0) == Approx(ref.P[0][0]).epsilon(1e-8));
    REQUIRE(k.P(1, 1) == Approx(ref.P[1][1]).epsilon(1e-8));
    // The in-place (already-updated P00/P01) variant loses the symmetry; the fix keeps it.
    REQUIRE(std::fabs(k.P(0, 1) - k.P(1, 0)) <= 1e-12 * std::fabs(k.P(0, 0)));
  }
}

TEST_CASE("KalmanAngle at 50 Hz with the TKJ defaults: the steady gains of the table",
          "[firmware][kalman]") {
  KalmanAngle k;
  k.reset(0.0);
  int n95 = -1;
  for (int i = 1; i <= 2000; ++i) k.update(0.0, 0.0, 0.02);
  const double k_steady = k.gain_angle();
  CHECK(k_steady == Approx(0.048).margin(0.0005));        // docs/board.md §3: ≈ 0.048
  CHECK(k.gain_bias() == Approx(-0.044).margin(0.0005));  // ≈ −0.044, negative
  k.reset(0.0);
  for (int i = 1; i <= 2000 && n95 < 0; ++i) {
    k.update(0.0, 0.0, 0.02);
    if (k.gain_angle() >= 0.95 * k_steady) n95 = i;
  }
  CHECK(n95 == Approx(83).margin(2));  // ≈ 83 samples: the thesis's 100-sample warm-up
  // At 250 Hz with the same per-sample R: ≈ 0.017.
  KalmanAngle f;
  f.reset(0.0);
  for (int i = 0; i < 5000; ++i) f.update(0.0, 0.0, 0.004);
  CHECK(f.gain_angle() == Approx(0.017).margin(0.0005));
}

TEST_CASE("KalmanAngle converges on a static tilt", "[firmware][kalman]") {
  const double theta = 0.2;
  KalmanAngle k;
  k.reset(0.0);  // started wrong on purpose
  for (int i = 0; i < 500; ++i) k.update(theta, 0.0, 0.02);
  CHECK(k.angle() == Approx(theta).margin(1e-4));
  CHECK(k.bias() == Approx(0.0).margin(1e-4));
  // With accelerometer noise of the assumed variance (0.03 deg²): the error is a fraction of
  // the measurement's: its steady variance is below K0·R (the posterior P00).
  KalmanTestNoise n;
  const double sigma = std::sqrt(0.03) * kD2r;
  KalmanAngle m;
  m.reset(theta);
  double se = 0;
  int count = 0;
  for (int i = 0; i < 5000; ++i) {
    m.update(theta + sigma * n.normal(), 0.0, 0.02);
    if (i >= 500) {
      se += (m.angle() - theta) * (m.angle() - theta);
      ++count;
    }
  }
  const double rms = std::sqrt(se / count);
  CHECK(rms < std::sqrt(0.0484) * sigma);
  CHECK(rms > 0.05 * sigma);  // it does filter, it is not frozen
}

TEST_CASE("KalmanAngle estimates an injected gyro bias (sign of K1)", "[firmware][kalman]") {
  for (double b0 : {2.0 * kD2r, -3.0 * kD2r}) {
    const double theta = -0.1;
    KalmanAngle k;
    k.reset(theta);
    for (int i = 0; i < 1500; ++i) k.update(theta, 0.0 + b0, 0.02);  // at rest, gyro reads b0
    CHECK(k.gain_bias() < 0);  // a positive innovation lowers the bias estimate
    CHECK(k.bias() == Approx(b0).margin(1e-4));
    CHECK(k.rate() == Approx(0.0).margin(1e-4));
    CHECK(k.angle() == Approx(theta).margin(1e-4));
  }
}

TEST_CASE("KalmanAngle: the same continuous-time filter at 50 Hz and 250 Hz",
          "[firmware][kalman]") {
  // With r_reference_dt the per-sample R scales as 1/dt, and the filter tends to the
  // Kalman–Bucy filter of θ̇ = ω − b + w, ḃ = w_b, z = θ + v with r_c = R·dt_ref: from the
  // continuous Riccati equation 0 = AP + PAᵀ + Q − PHᵀHP/r_c,
  //   P01 = −√(q_b r_c), P00 = √(r_c (q_a − 2 P01)), K_c = [P00, P01] / r_c.
  // A first-order discretisation gives K_d = K_c dt (1 + O(K_c dt)); the bound used is
  // |K_d/dt − K_c| <= K_c · |K_c0 dt|.
  const double qa = 0.001, qb = 0.003, rc = 0.03 * 0.02;  // degree units, K is unit-free
  const double p01 = -std::sqrt(qb * rc), p00 = std::sqrt(rc * (qa - 2 * p01));
  const double kc0 = p00 / rc, kc1 = p01 / rc;
  KalmanAngleTuning t;
  t.r_reference_dt = 0.02;
  for (double dt : {0.02, 0.004}) {
    KalmanAngle k(t);
    k.reset(0.0);
    for (int i = 0; i < static_cast<int>(40 / dt); ++i) k.update(0.0, 0.0, dt);
    const double tol = kc0 * dt;
    CHECK(std::fabs(k.gain_angle() / dt - kc0) <= std::fabs(kc0) * tol);
    CHECK(std::fabs(k.gain_bias() / dt - kc1) <= std::fabs(kc1) * tol);
  }
  // The step response of the estimate: 50 Hz and 250 Hz agree to the 50 Hz bound.
  KalmanAngle a(t), b(t);
  a.reset(0.0);
  b.reset(0.0);
  for (int i = 0; i < 1000; ++i) a.update(0.0, 0.0, 0.02);
  for (int i = 0; i < 5000; ++i) b.update(0.0, 0.0, 0.004);
  for (int i = 1; i <= 100; ++i) {  // 2 s after a unit step of the measured angle
    a.update(1.0, 0.0, 0.02);
    for (int j = 0; j < 5; ++j) b.update(1.0, 0.0, 0.004);
    REQUIRE(std::fabs(a.angle() - b.angle()) <= kc0 * 0.02);
    REQUIRE(std::fabs(a.bias() - b.bias()) <= std::fabs(kc1) * 0.02);
  }
}

TEST_CASE("KalmanAngle integrates the gyro over the dt it is given", "[firmware][kalman]") {
  // A constant rate with jittered sample times: with the true dt the prediction is exact and
  // the error dies out; with the nominal dt it stays at the jitter's integration error.
  const double w = 0.3;
  KalmanTestNoise n;
  KalmanAngle exact, nominal;
  exact.reset(0.0);
  nominal.reset(0.0);
  double t = 0, worst_exact = 0, worst_nominal = 0;
  for (int i = 0; i < 5000; ++i) {
    const double dt = 0.02 + 0.005 * (2 * n.uniform() - 1);
    t += dt;
    exact.update(w * t, w, dt);
    nominal.update(w * t, w, 0.02);
    if (i > 4500) {
      // The estimate is kept in (−π, π]: compare modulo 2π.
      worst_exact =
          std::fmax(worst_exact, std::fabs(std::remainder(exact.angle() - w * t, 2 * kPi)));
      worst_nominal =
          std::fmax(worst_nominal, std::fabs(std::remainder(nominal.angle() - w * t, 2 * kPi)));
    }
  }
  CHECK(worst_exact < 1e-9);
  CHECK(worst_nominal > 1e-5);
}

TEST_CASE("KalmanAngle: through ±180°, NaN inputs, bad dt", "[firmware][kalman]") {
  KalmanAngle k;
  k.reset(kPi - 0.05);
  const double w = 0.5;
  double truth = kPi - 0.05;
  for (int i = 0; i < 50; ++i) {  // 0.5 rad through +π: the measurement jumps to −π
    truth += w * 0.02;
    const double z = std::remainder(truth, 2 * kPi);
    k.update(z, w, 0.02);
    REQUIRE(std::fabs(std::remainder(k.angle() - truth, 2 * kPi)) < 1e-9);
    REQUIRE(k.angle() <= kPi);
    REQUIRE(k.angle() > -kPi);
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  KalmanAngle m;
  m.reset(0.1);
  m.update(nan, 1.0, 0.02);  // predict only
  CHECK(m.angle() == Approx(0.12));
  m.update(0.5, nan, 0.02);  // correct only
  CHECK(std::isfinite(m.angle()));
  CHECK(m.angle() > 0.12);
  const double before = m.angle();
  m.update(nan, 1.0, -1.0);  // nothing to do
  CHECK(m.angle() == before);
}

TEST_CASE("accel_angle: atan2 of the IMU's y and z at rest", "[firmware][kalman]") {
  const double g = 9.80665;
  for (double th : {-3.0, -1.2, -0.3, 0.0, 0.1, 0.35, 1.5, 3.1}) {
    CHECK(trbc::estimation::accel_angle(g * std::sin(th), g * std::cos(th)) ==
          Approx(th).margin(1e-12));
  }
}

}  // namespace test_kalman_angle
