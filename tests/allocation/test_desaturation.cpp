// The fixed-rotor fast path: PX4's sequential desaturation against the flat-hexacopter table
// (97 % collective with a roll demand), PX4's own quad-X unit-test cases restated as
// behaviours, and properties on seeded random demands (bounds, priorities, the pseudo-inverse
// fast path, float against double, slew limits).

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <random>
#include <string>

#include <tiltctl/allocation/desaturation.hpp>
#include <tiltctl/dynamics.hpp>

namespace {

using V6 = tiltctl::Vector<double, 6>;
template <int N>
using Vn = tiltctl::Vector<double, N>;

bool desat_contains(const char* haystack, const char* needle) {
  return std::string(haystack).find(needle) != std::string::npos;
}

template <int Nr>
tiltctl::FixedRotorMixer<double, Nr> desat_mixer(const tiltctl::Vehicle<double, Nr>& v,
                                                 tiltctl::Airmode mode, bool normalize = true) {
  tiltctl::FixedRotorMixerSettings<double, Nr> s;
  s.airmode = mode;
  s.normalize = normalize;
  auto m = tiltctl::make_fixed_rotor_mixer(v, s);
  INFO(m.message());
  REQUIRE(m.ok());
  return m.value();
}

// PX4's unit-test quad-X (ActuatorEffectivenessRotors geometry of its desaturation tests),
// written in FLU: rotors at (±1, ±1) m, thrust coefficient 1 (f_max = 1 N: outputs are
// newtons), moment ratio 0.05 (k_m / k_f), PX4 rotor order front-right, back-left,
// front-left, back-right, the first two with positive FRD yaw moment (σ = +1 here).
tiltctl::Vehicle<double, 4> desat_px4_test_quad() {
  tiltctl::RotorCoefficients<double> c;
  c.k_f = 1e-4;
  c.k_m = 0.05 * c.k_f;
  c.omega_max = 100.0;  // k_f Ω_max² = 1 N
  const std::array<tiltctl::Vector<double, 3>, 4> pos{
      tiltctl::Vector<double, 3>(1, -1, 0), tiltctl::Vector<double, 3>(-1, 1, 0),
      tiltctl::Vector<double, 3>(1, 1, 0), tiltctl::Vector<double, 3>(-1, -1, 0)};
  const std::array<int, 4> sigma{1, 1, -1, -1};
  std::array<tiltctl::RotorSpec<double>, 4> rotors{};
  for (std::size_t i = 0; i < 4; ++i) {
    rotors[i] =
        tiltctl::rotor_from_axis(pos[i], tiltctl::Vector<double, 3>::UnitZ().eval(), sigma[i], c)
            .value();
  }
  return tiltctl::make_vehicle<double, 4>(1.0, tiltctl::Matrix<double, 3, 3>::Identity(), rotors)
      .value();
}

// PX4's control set-point (FRD: roll, pitch, yaw, Tx, Ty, Tz) as our FLU wrench.
V6 desat_from_frd(double roll, double pitch, double yaw, double tz) {
  V6 w;
  w << roll, -pitch, -yaw, 0.0, 0.0, -tz;
  return w;
}

// Hex-X roll pattern of the table: the outer rotors (arms at 90° and 270°) move twice as much.
Vn<6> desat_hex_roll_pattern() {
  Vn<6> r;
  r << 0.5, 1.0, 0.5, -0.5, -1.0, -0.5;
  return r;
}

// The static wrench of thrusts f, from the rotor model itself (speeds Ω = √(f / k_f)), not from
// the mixer's matrix.
template <int Nr>
V6 desat_wrench(const tiltctl::Vehicle<double, Nr>& v, const Vn<Nr>& f) {
  tiltctl::RotorState<double, Nr> st;
  for (int i = 0; i < Nr; ++i) {
    st.Omega(i) = tiltctl::rotor_speed_for_thrust(v.rotors[static_cast<std::size_t>(i)], f(i));
  }
  V6 w;
  tiltctl::rotor_wrench(v, tiltctl::WrenchTerms::static_only(), st,
                        tiltctl::Vector<double, 3>::Zero().eval(), w);
  return w;
}

}  // namespace

TEST_CASE("desaturation: flat hexacopter at 97 % collective with a roll demand (PX4 table)",
          "[allocation][desaturation]") {
  const auto hexa = tiltctl::make_fixed_hexa().value();
  const Vn<6> r = desat_hex_roll_pattern();
  // The table's roll unit is Σ r_i u_i; B_u maps outputs to the wrench, so a demand that
  // un-desaturated would give u0 = 0.97 + a r is w = B_u u0 (both vectors lie in the row
  // space of B_u: collective and roll).
  for (const auto mode : {tiltctl::Airmode::Disabled, tiltctl::Airmode::RollPitch}) {
    INFO("airmode " << static_cast<int>(mode));
    const auto m = desat_mixer(hexa, mode);
    CHECK(m.rank == 4);
    // The normalised roll direction of the mix is the table's pattern, up to scale.
    const Vn<6> roll_dir = m.mix.col(0) / m.mix(1, 0);
    CHECK((roll_dir - r).cwiseAbs().maxCoeff() < 1e-12);
    const double f_sum = m.f_max.sum();

    const V6 w_small = m.B_u * (Vn<6>::Constant(0.97) + 0.1 * r);
    tiltctl::MixerOutput<double, 6> out;
    CHECK(tiltctl::desaturate(m, w_small, out) == tiltctl::Status::Infeasible);
    Vn<6> expect;
    expect << 0.95, 1.0, 0.95, 0.85, 0.80, 0.85;
    CHECK((out.u - expect).cwiseAbs().maxCoeff() < 1e-12);
    CHECK_FALSE(out.clipped);
    CHECK(r.dot(out.u) == Approx(0.3).margin(1e-12));   // roll exact
    CHECK(out.u.mean() == Approx(0.90).margin(1e-12));  // the collective dropped by 0.07
    CHECK(std::abs(out.unallocated(0)) < 1e-12 * std::abs(w_small(0)));
    CHECK(out.unallocated.segment<4>(1).cwiseAbs().maxCoeff() < 1e-12);
    CHECK(out.unallocated(5) / f_sum == Approx(0.07).margin(1e-12));  // reported: 0.07
    CHECK((out.achieved - desat_wrench(hexa, out.f)).norm() < 1e-12);
  }

  // ±0.6 on the outer rotors (roll 1.8): mode 0 keeps the largest spread that fits, 1.5.
  const auto m0 = desat_mixer(hexa, tiltctl::Airmode::Disabled);
  const V6 w_large = m0.B_u * (Vn<6>::Constant(0.97) + 0.6 * r);
  tiltctl::MixerOutput<double, 6> out;
  CHECK(tiltctl::desaturate(m0, w_large, out) == tiltctl::Status::Infeasible);
  Vn<6> expect;
  expect << 0.75, 1.0, 0.75, 0.25, 0.0, 0.25;
  CHECK((out.u - expect).cwiseAbs().maxCoeff() < 1e-12);
  CHECK_FALSE(out.clipped);  // in [0, 1] by desaturation, not by the final clip
  CHECK(out.u.minCoeff() >= 0.0);
  CHECK(out.u.maxCoeff() <= 1.0);
  CHECK(r.dot(out.u) == Approx(1.5).margin(1e-12));
  CHECK(out.u.mean() == Approx(0.5).margin(1e-12));
  // The naive clip of the same demand keeps only 0.96 of the roll.
  const Vn<6> naive = (Vn<6>::Constant(0.97) + 0.6 * r).cwiseMax(0.0).cwiseMin(1.0);
  CHECK(r.dot(naive) == Approx(0.96).margin(1e-12));
}

TEST_CASE("desaturation: PX4's quad-X unit-test cases (airmode disabled, plain mix)",
          "[allocation][desaturation]") {
  const auto quad = desat_px4_test_quad();
  const auto m = desat_mixer(quad, tiltctl::Airmode::Disabled, false);
  // The plain pseudo-inverse of this geometry (orthogonal rows: each column is its row over
  // the row's squared norm): roll, pitch ±1/4 per N m, yaw ±1/(4 · 0.05) = ±5, thrust −1/4.
  Vn<4> yaw_col, pitch_col, thrust_col;
  yaw_col << 5, 5, -5, -5;
  pitch_col << 0.25, -0.25, 0.25, -0.25;
  thrust_col.setConstant(-0.25);
  CHECK((m.mix.col(2) - yaw_col).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((m.mix.col(1) - pitch_col).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((m.mix.col(5) - thrust_col).cwiseAbs().maxCoeff() < 1e-12);
  tiltctl::MixerOutput<double, 4> out;
  auto run = [&](double roll, double pitch, double yaw, double tz) {
    tiltctl::desaturate(m, desat_from_frd(roll, pitch, yaw, tz), out);
    INFO("u = " << out.u.transpose());
    return out.u;
  };
  Vn<4> e;
  // Yaw alone at zero thrust: yaw gives way completely; nothing spins.
  CHECK(run(0, 0, 1, 0).cwiseAbs().maxCoeff() < 1e-12);
  // Thrust alone: split equally.
  CHECK((run(0, 0, 0, -0.75) - Vn<4>::Constant(0.1875)).cwiseAbs().maxCoeff() < 1e-12);
  // Thrust and a small yaw: ±5 · 0.02 on the two pairs.
  e << 0.2875, 0.2875, 0.0875, 0.0875;
  CHECK((run(0, 0, 0.02, -0.75) - e).cwiseAbs().maxCoeff() < 1e-12);
  // Thrust and a saturating yaw: one pair carries all the thrust, the other stops.
  e << 0.375, 0.375, 0.0, 0.0;
  CHECK((run(0, 0, 0.25, -0.75) - e).cwiseAbs().maxCoeff() < 1e-12);
  // Thrust and a small pitch: the front pair up, the back pair down by 0.1 / 4.
  e << 0.2125, 0.1625, 0.2125, 0.1625;
  CHECK((run(0, 0.1, 0, -0.75) - e).cwiseAbs().maxCoeff() < 1e-12);
  // 0.8 per motor and a full yaw: the 15 % yaw margin lets the high pair reach 1.15, then
  // the collective drops 0.15 to bring it back to 1: [1, 1, 0.3, 0.3].
  e << 1.0, 1.0, 0.3, 0.3;
  CHECK((run(0, 0, 1, -3.2) - e).cwiseAbs().maxCoeff() < 1e-12);
  CHECK(out.unallocated(5) == Approx(4 * 0.8 - 2.6).margin(1e-12));  // the thrust given up
  // 0.75 per motor and a pitch of 2 (±0.5): the collective drops by the 0.25 overshoot and
  // the pitch is kept whole.
  e << 1.0, 0.0, 1.0, 0.0;
  CHECK((run(0, 2, 0, -3) - e).cwiseAbs().maxCoeff() < 1e-12);
  CHECK(std::abs(out.unallocated(1)) < 1e-12);
  CHECK(out.achieved(5) == Approx(2.0).margin(1e-12));
}

TEST_CASE("desaturation: seeded random demands keep the bounds and PX4's priorities",
          "[allocation][desaturation]") {
  const auto hexa = tiltctl::make_fixed_hexa().value();
  std::mt19937 gen(20240611);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), coll(0.0, 1.2);
  int thrust_sufficed = 0, spread_fit = 0, unclipped_yaw = 0, fast_path = 0;
  for (const auto mode :
       {tiltctl::Airmode::Disabled, tiltctl::Airmode::RollPitch, tiltctl::Airmode::RollPitchYaw}) {
    const auto m = desat_mixer(hexa, mode);
    const double fmax = m.f_max(0);
    for (int k = 0; k < 3000; ++k) {
      // Roll and pitch up to ±0.6 of full output per rotor, yaw up to ±0.4, collective 0–120 %.
      const double yaw = k % 3 == 0 ? 0.0 : 0.4 * unit(gen);
      V6 w;
      w << 0.6 * fmax * 0.25 * unit(gen), 0.6 * fmax * 0.25 * unit(gen), 0.4 * yaw, 0.0, 0.0,
          6 * fmax * coll(gen);
      INFO("mode " << static_cast<int>(mode) << ", demand " << w.transpose());
      tiltctl::MixerOutput<double, 6> out;
      const auto st = tiltctl::desaturate(m, w, out);
      REQUIRE(st != tiltctl::Status::InvalidArgument);
      CHECK(out.u.minCoeff() >= 0.0);
      CHECK(out.u.maxCoeff() <= 1.0);
      CHECK((out.f - fmax * out.u).cwiseAbs().maxCoeff() < 1e-12);
      CHECK((out.achieved - desat_wrench(hexa, out.f)).cwiseAbs().maxCoeff() < 1e-11);
      CHECK((out.unallocated - (w - out.achieved)).cwiseAbs().maxCoeff() == 0.0);
      // The un-desaturated outputs without and with yaw: u0 = B⁺ w / f_max.
      V6 w_rpt = w;
      w_rpt(2) = 0.0;
      const Vn<6> u0 = m.B_pinv * w_rpt / fmax;
      const Vn<6> u0y = m.B_pinv * w / fmax;
      // The fast path: inside the limits, the pseudo-inverse is PX4's answer, in modes 0 and 1
      // when the outputs before yaw is added are inside them too (PX4 desaturates those first).
      Vn<6> f;
      const bool before_yaw_inside = u0.minCoeff() >= 0.0 && u0.maxCoeff() <= 1.0;
      if (tiltctl::pinv_feasible(m, w, f)) {
        CHECK((f - fmax * u0y).cwiseAbs().maxCoeff() < 1e-12 * fmax);
        if (mode == tiltctl::Airmode::RollPitchYaw || before_yaw_inside) {
          ++fast_path;
          CHECK(st == tiltctl::Status::Ok);
          CHECK((out.f - f).cwiseAbs().maxCoeff() < 1e-12 * fmax);
        }
      }
      const double top = u0.maxCoeff(), bottom = u0.minCoeff();
      const double scale = std::abs(w(0)) + std::abs(w(1)) + 1.0;
      if (mode == tiltctl::Airmode::Disabled && top - std::max(top - 1.0, 0.0) <= 1.0 &&
          bottom - std::max(top - 1.0, 0.0) >= 0.0) {
        // A drop of the collective alone fits roll and pitch: they are never cut.
        ++thrust_sufficed;
        if (!out.clipped) {
          ++unclipped_yaw;
          CHECK(std::abs(out.unallocated(0)) < 1e-12 * scale);
          CHECK(std::abs(out.unallocated(1)) < 1e-12 * scale);
          CHECK(out.unallocated(5) >= -1e-9);  // the collective never rose above the demand
        }
        if (yaw == 0.0) CHECK_FALSE(out.clipped);
      }
      if (mode != tiltctl::Airmode::Disabled) {
        // A collective shift either way fits everything mixed before yaw (mode 1: roll and
        // pitch; mode 2: roll, pitch and yaw): those axes are exact.
        const Vn<6>& mixed = mode == tiltctl::Airmode::RollPitchYaw ? u0y : u0;
        const bool fits = mixed.maxCoeff() - mixed.minCoeff() <= 1.0 - 1e-12;
        if (fits && (mode == tiltctl::Airmode::RollPitchYaw || yaw == 0.0)) {
          ++spread_fit;
          CHECK_FALSE(out.clipped);
          CHECK(out.unallocated.head<3>().cwiseAbs().maxCoeff() < 1e-12 * scale);
        }
      }
    }
  }
  // The properties above were exercised, not skipped.
  CHECK(thrust_sufficed > 300);
  CHECK(unclipped_yaw > 300);
  CHECK(spread_fit > 300);
  CHECK(fast_path > 300);
}

TEST_CASE("desaturation: float follows double", "[allocation][desaturation]") {
  const auto hexa = tiltctl::make_fixed_hexa().value();
  const auto hexa_f = tiltctl::make_fixed_hexa<float>().value();
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (const auto mode :
       {tiltctl::Airmode::Disabled, tiltctl::Airmode::RollPitch, tiltctl::Airmode::RollPitchYaw}) {
    const auto md = desat_mixer(hexa, mode);
    tiltctl::FixedRotorMixerSettings<float, 6> sf;
    sf.airmode = mode;
    const auto mf = tiltctl::make_fixed_rotor_mixer(hexa_f, sf);
    REQUIRE(mf.ok());
    double worst = 0.0;
    for (int k = 0; k < 1000; ++k) {
      V6 w;
      w << 2.0 * unit(gen), 2.0 * unit(gen), 0.3 * unit(gen), 0.0, 0.0, 70.0 + 60.0 * unit(gen);
      tiltctl::MixerOutput<double, 6> od;
      tiltctl::MixerOutput<float, 6> of;
      tiltctl::desaturate(md, w, od);
      tiltctl::desaturate(mf.value(), w.cast<float>().eval(), of);
      CHECK(of.u.minCoeff() >= 0.0f);
      CHECK(of.u.maxCoeff() <= 1.0f);
      worst = std::max(worst, (of.u.cast<double>() - od.u).cwiseAbs().maxCoeff());
    }
    CHECK(worst < 1e-5);
  }
}

TEST_CASE("desaturation: the slew limit is PX4's step dt (max - min) / slew_time",
          "[allocation][desaturation]") {
  const auto octo = tiltctl::make_fixed_octo().value();
  tiltctl::FixedRotorMixerSettings<double, 8> s;
  s.slew_time.setConstant(0.5);  // a full sweep in 0.5 s
  s.slew_time(3) = 0.0;          // rotor 4 unlimited
  const auto m = tiltctl::make_fixed_rotor_mixer(octo, s).value();
  const auto free = desat_mixer(octo, tiltctl::Airmode::Disabled);
  const double dt = 0.01;  // step 0.02 per sample
  const Vn<8> u_prev = Vn<8>::Constant(0.3);
  V6 w;
  w << 1.0, -0.5, 0.05, 0.0, 0.0, 0.6 * m.f_max.sum();  // a step well above 0.02
  tiltctl::MixerOutput<double, 8> out, ref;
  tiltctl::desaturate(m, w, u_prev, dt, out);
  tiltctl::desaturate(free, w, ref);
  CHECK(out.slew_limited);
  for (int i = 0; i < 8; ++i) {
    INFO("rotor " << i + 1);
    if (i == 3) {
      CHECK(out.u(i) == ref.u(i));
    } else {
      CHECK(std::abs(out.u(i) - u_prev(i)) <= 0.02 + 1e-15);
      CHECK(out.u(i) == Approx(std::min(std::max(ref.u(i), 0.28), 0.32)).margin(1e-15));
    }
  }
  CHECK((out.unallocated - (w - desat_wrench(octo, out.f))).cwiseAbs().maxCoeff() < 1e-12);
  // From the unlimited answer itself, nothing is limited.
  tiltctl::desaturate(m, w, ref.u, dt, out);
  CHECK_FALSE(out.slew_limited);
  CHECK((out.u - ref.u).cwiseAbs().maxCoeff() == 0.0);
  // The fast-path test with the slew limit: hover is reachable from hover, not from idle.
  V6 hover = V6::Zero();
  hover(5) = octo.mass * octo.gravity;
  Vn<8> f;
  CHECK(tiltctl::pinv_feasible(m, hover, f));
  CHECK(tiltctl::pinv_feasible(m, hover, f, dt, f));
  CHECK_FALSE(tiltctl::pinv_feasible(m, hover, Vn<8>::Zero().eval(), dt, f));
}

TEST_CASE("desaturation: the fast-path test is the pseudo-inverse inside the limits",
          "[allocation][desaturation]") {
  const auto octo = tiltctl::make_fixed_octo().value();
  const auto m = desat_mixer(octo, tiltctl::Airmode::Disabled);
  CHECK(m.rank == 4);
  V6 hover = V6::Zero();
  hover(5) = octo.mass * octo.gravity;
  Vn<8> f;
  REQUIRE(tiltctl::pinv_feasible(m, hover, f));
  CHECK((f - Vn<8>::Constant(hover(5) / 8)).cwiseAbs().maxCoeff() < 1e-12);  // symmetric
  CHECK((desat_wrench(octo, f) - hover).cwiseAbs().maxCoeff() < 1e-12);
  // A lateral force on a flat frame: the thrusts ignore it (B⁺ projects it out) and stay
  // feasible; the rest is exact.
  V6 lateral = hover;
  lateral(3) = 1.0;
  lateral(4) = -2.0;
  REQUIRE(tiltctl::pinv_feasible(m, lateral, f));
  const V6 got = desat_wrench(octo, f);
  CHECK((got - hover).cwiseAbs().maxCoeff() < 1e-12);
  // More collective than 8 f_max, or a roll that needs negative thrust: not feasible.
  V6 big = hover;
  big(5) = 8.1 * m.f_max(0);
  CHECK_FALSE(tiltctl::pinv_feasible(m, big, f));
  V6 roll = hover;
  roll(0) = 10.0;
  CHECK_FALSE(tiltctl::pinv_feasible(m, roll, f));
  V6 nan = hover;
  nan(2) = std::nan("");
  CHECK_FALSE(tiltctl::pinv_feasible(m, nan, f));
  tiltctl::MixerOutput<double, 8> out;
  CHECK(tiltctl::desaturate(m, nan, out) == tiltctl::Status::InvalidArgument);
  CHECK(out.u == m.u_min);
  CHECK(out.unallocated.isZero());
  CHECK(tiltctl::desaturate(m, hover, Vn<8>::Zero().eval(), -0.01, out) ==
        tiltctl::Status::InvalidArgument);
}

TEST_CASE("desaturation: make_fixed_rotor_mixer refuses what it cannot mix",
          "[allocation][desaturation]") {
  const auto ryll = tiltctl::make_ryll_quad().value();
  const auto r = tiltctl::make_fixed_rotor_mixer(ryll);
  REQUIRE_FALSE(r.ok());
  CHECK(r.status() == tiltctl::Status::InvalidArgument);
  CHECK(desat_contains(r.message(), "make_fixed_rotor_mixer: rotor 1 has 1 tilt joint"));
  CHECK(desat_contains(r.message(), "make_priority_allocator"));
  const auto hexa = tiltctl::make_fixed_hexa().value();
  tiltctl::FixedRotorMixerSettings<double, 6> s;
  s.yaw_margin = -0.1;
  CHECK(desat_contains(tiltctl::make_fixed_rotor_mixer(hexa, s).message(), "yaw_margin = -0.1"));
  s = {};
  s.weak_threshold = 1.0;
  CHECK(desat_contains(tiltctl::make_fixed_rotor_mixer(hexa, s).message(), "weak_threshold = 1"));
  s = {};
  s.slew_time(2) = std::nan("");
  CHECK(desat_contains(tiltctl::make_fixed_rotor_mixer(hexa, s).message(), "slew_time(3)"));
  s = {};
  s.airmode = static_cast<tiltctl::Airmode>(7);
  CHECK(desat_contains(tiltctl::make_fixed_rotor_mixer(hexa, s).message(), "airmode = 7"));
  // Idle speed: the lower output bound is f_min / f_max.
  tiltctl::ExampleVehicleParams<double> p;
  p.coefficients.omega_min = 300.0;
  const auto m = desat_mixer(tiltctl::make_fixed_hexa(p).value(), tiltctl::Airmode::Disabled);
  CHECK(m.u_min(0) == Approx(300.0 * 300.0 / (1500.0 * 1500.0)));
  tiltctl::MixerOutput<double, 6> out;
  tiltctl::desaturate(m, V6::Zero().eval(), out);
  CHECK((out.u - m.u_min).cwiseAbs().maxCoeff() < 1e-15);  // zero demand: idle, not below
}

TEST_CASE("desaturation: a canted fixed-rotor hexa allocates lateral force on the fast path",
          "[allocation][desaturation]") {
  // The hexa's rotors with their thrust axes turned about their arms by ±30° (alternating): no
  // joints, but the effectiveness has rank 6, so a lateral force is allocated too.
  const auto flat = tiltctl::make_fixed_hexa().value();
  std::array<tiltctl::RotorSpec<double>, 6> rotors = flat.rotors;
  for (std::size_t i = 0; i < 6; ++i) {
    const double cant = (i % 2 == 0 ? 1.0 : -1.0) * 30.0 * 3.141592653589793 / 180.0;
    rotors[i].R_mount =
        rotors[i].R_mount * Eigen::AngleAxisd(cant, Eigen::Vector3d::UnitX()).toRotationMatrix();
  }
  const auto canted =
      tiltctl::make_vehicle<double, 6>(flat.mass, flat.J, rotors, flat.gravity).value();
  std::mt19937 gen(99);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (const auto mode :
       {tiltctl::Airmode::Disabled, tiltctl::Airmode::RollPitch, tiltctl::Airmode::RollPitchYaw}) {
    const auto m = desat_mixer(canted, mode);
    CHECK(m.rank == 6);
    int exact = 0;
    for (int k = 0; k < 500; ++k) {
      V6 w;
      w << 0.5 * unit(gen), 0.5 * unit(gen), 0.2 * unit(gen), 3.0 * unit(gen), 3.0 * unit(gen),
          canted.mass * canted.gravity * (1.0 + 0.5 * unit(gen));
      tiltctl::MixerOutput<double, 6> out;
      const auto st = tiltctl::desaturate(m, w, out);
      CHECK(out.u.minCoeff() >= 0.0);
      CHECK(out.u.maxCoeff() <= 1.0);
      CHECK((out.unallocated - (w - desat_wrench(canted, out.f))).cwiseAbs().maxCoeff() < 1e-11);
      Vn<6> f;
      V6 w_no_yaw = w;
      w_no_yaw(2) = 0.0;
      Vn<6> f_no_yaw;
      const bool before_yaw_inside = tiltctl::pinv_feasible(m, w_no_yaw, f_no_yaw);
      if (tiltctl::pinv_feasible(m, w, f) &&
          (mode == tiltctl::Airmode::RollPitchYaw || before_yaw_inside)) {
        ++exact;
        // Full rank: the pseudo-inverse is the inverse, and the whole wrench is allocated.
        CHECK((desat_wrench(canted, f) - w).cwiseAbs().maxCoeff() < 1e-11);
        CHECK(st == tiltctl::Status::Ok);
        CHECK((out.f - f).cwiseAbs().maxCoeff() < 1e-11);
      }
    }
    CHECK(exact > 100);
  }
}
