// Trim at a commanded attitude and acceleration: closed forms of a plus quad tilting about its
// arms (β = 2φ with equal thrusts is a trim; minimum Σf² gives tan β = 2 tan φ; the 30° tilt
// limit table and its infeasible row), KKT optimality against a finite-difference Jacobian, the
// underactuated thrust direction a + g e3 − F_ext/m, wind, body rates, coupled actuators.

#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include <Eigen/QR>

#include <tiltctl/dynamics.hpp>

namespace {

constexpr double kTrimPi = 3.141592653589793;
double trim_deg(double d) { return d * kTrimPi / 180.0; }

/// Rigid-body accelerations at the trim, from the library's nonlinear wrench and rigid-body
/// model (no Jacobians): v̇ − a and ω̇ must vanish.
template <int Nr>
double trim_balance_error(const tiltctl::Vehicle<double, Nr>& v,
                          const tiltctl::Trim<double, Nr>& t) {
  tiltctl::RotorState<double, Nr> st;
  st.Omega = t.Omega;
  st.q = t.q;
  Eigen::Matrix<double, 6, 1> w;
  tiltctl::rotor_wrench(v, tiltctl::WrenchTerms{}, st, t.omega_B, w);
  tiltctl::RigidBodyState<double> x;
  x.q_WB = Eigen::Quaterniond(t.R_WB());
  x.omega_B = t.omega_B;
  x.v_W = t.velocity_W;
  Eigen::Matrix<double, 6, 1> w_tot = w;
  w_tot.tail<3>() += t.R_WB().transpose() * t.force_ext_W;  // the external force, in B
  tiltctl::RigidBodyDerivative<double> xd;
  tiltctl::rigid_body_derivatives(v, x, w_tot, xd);
  return std::max((xd.v_dot - t.accel_W).norm() * v.mass,
                  (v.J * xd.omega_dot).norm());
}

/// A plus quad tilting about its arms with reaction torque κ [m] (κ = 1e-15: none to speak of).
tiltctl::Vehicle<double, 4> trim_plus_quad(double tilt_limit, double kappa) {
  tiltctl::ExampleVehicleParams<double> p;
  p.tilt_limit = tilt_limit;
  p.coefficients.k_m = kappa * p.coefficients.k_f;
  return tiltctl::make_ryll_quad(p, tiltctl::QuadLayout::Plus).value();
}

}  // namespace

TEST_CASE("trim: the Ryll quad hovers in place at roll 15 deg within its limits",
          "[dynamics][trim]") {
  const auto v = tiltctl::make_ryll_quad().value();
  const auto r = tiltctl::trim(v, tiltctl::TrimTarget::attitude(trim_deg(15.0), 0.0, 0.3));
  REQUIRE(r.ok());
  const auto& t = r.value();
  CHECK(t.fully_actuated);
  CHECK(t.attitude_held);
  CHECK(t.feasible);
  CHECK(t.note.empty());
  CHECK(t.roll == trim_deg(15.0));
  CHECK(t.yaw == 0.3);
  for (int i = 0; i < 4; ++i) {
    const auto& c = v.rotors[static_cast<std::size_t>(i)].coefficients;
    CHECK(t.f(i) >= c.k_f * c.omega_min * c.omega_min);
    CHECK(t.f(i) <= c.k_f * c.omega_max * c.omega_max);
    CHECK(std::abs(t.q(i, 0)) <= 0.6);
  }
  CHECK(t.residual <= 1e-9);
  CHECK(trim_balance_error(v, t) <= 1e-9);
}

TEST_CASE("trim: plus quad without reaction torque, closed forms", "[dynamics][trim]") {
  const auto v = trim_plus_quad(trim_deg(60.0), 1e-15);
  const double mg = v.mass * v.gravity;
  for (double phi_deg : {10.0, 15.0}) {
    const double phi = trim_deg(phi_deg);
    // β = 2φ with equal thrusts mg / (4 cos φ) is a trim (front rotor tilts −β, back +β).
    tiltctl::RotorState<double, 4> eq;
    const double f_eq = mg / (4.0 * std::cos(phi));
    for (int i = 0; i < 4; ++i) eq.Omega(i) = tiltctl::rotor_speed_for_thrust(v.rotors[0], f_eq);
    eq.q(0, 0) = -2.0 * phi;
    eq.q(2, 0) = 2.0 * phi;
    Eigen::Matrix<double, 6, 1> w;
    tiltctl::rotor_wrench(v, tiltctl::WrenchTerms::static_only(), eq, Eigen::Vector3d::Zero(), w);
    CHECK(std::abs(w(4) - mg * std::sin(phi)) < 1e-9);
    CHECK(std::abs(w(5) - mg * std::cos(phi)) < 1e-9);
    CHECK(w.head<3>().norm() < 1e-9);
    CHECK(f_eq / mg == Approx(phi_deg == 10.0 ? 0.2539 : 0.2588).margin(5e-5));
    // The solver's preferred trim (minimum Σf²) is tan β = 2 tan φ, f_s = mg cos φ / 4,
    // f_fb = f_s / cos β; it costs less Σf² than the equal-thrust one.
    const auto r = tiltctl::trim(v, tiltctl::TrimTarget::attitude(phi, 0.0));
    REQUIRE(r.ok());
    const auto& t = r.value();
    const double beta = std::atan(2.0 * std::tan(phi));
    const double f_s = mg * std::cos(phi) / 4.0;
    CHECK(std::abs(t.q(0, 0) + beta) < 1e-9);
    CHECK(std::abs(t.q(2, 0) - beta) < 1e-9);
    CHECK(std::abs(t.q(1, 0)) < 1e-9);
    CHECK(std::abs(t.q(3, 0)) < 1e-9);
    CHECK(std::abs(t.f(1) - f_s) < 1e-9);
    CHECK(std::abs(t.f(3) - f_s) < 1e-9);
    CHECK(std::abs(t.f(0) - f_s / std::cos(beta)) < 1e-9);
    CHECK(std::abs(t.f(2) - f_s / std::cos(beta)) < 1e-9);
    CHECK(t.f.squaredNorm() < 4.0 * f_eq * f_eq - 1e-3);
    CHECK(trim_balance_error(v, t) <= 1e-9);
  }
}

TEST_CASE("trim: with reaction torque, tan beta = 2 tan phi and KKT optimality",
          "[dynamics][trim]") {
  const auto v = trim_plus_quad(trim_deg(60.0), 0.016);
  const double mg = v.mass * v.gravity, phi = trim_deg(10.0);
  const auto r = tiltctl::trim(v, tiltctl::TrimTarget::attitude(phi, 0.0));
  REQUIRE(r.ok());
  const auto& t = r.value();
  // Reference (4 digits): β = 19.43°, f_fb = 0.2611 mg, f_s = 0.2462 mg; the front and back
  // thrusts and tilts differ slightly to trim the pitch of the tilted reaction torques; their
  // mean is the closed form.
  const double beta_mean = 0.5 * (std::abs(t.q(0, 0)) + std::abs(t.q(2, 0)));
  CHECK(beta_mean * 180.0 / kTrimPi == Approx(19.43).margin(0.01));
  CHECK(std::abs(std::tan(beta_mean) - 2.0 * std::tan(phi)) < 1e-3);
  CHECK(0.5 * (t.f(0) + t.f(2)) / mg == Approx(0.2611).margin(2e-4));
  CHECK(t.f(1) / mg == Approx(0.2462).margin(2e-4));
  CHECK(trim_balance_error(v, t) <= 1e-9);
  // KKT: no bound active, so ∇(½Σf²) = [f; 0] must lie in the row space of ∂r/∂(f, q),
  // here by central differences of the nonlinear wrench.
  Eigen::Matrix<double, 8, 1> z;
  z << t.f, t.q.col(0);
  auto wrench = [&](const Eigen::Matrix<double, 8, 1>& zz) {
    tiltctl::RotorState<double, 4> st;
    for (int i = 0; i < 4; ++i) {
      st.Omega(i) = tiltctl::rotor_speed_for_thrust(v.rotors[0], zz(i));
      st.q(i, 0) = zz(4 + i);
    }
    Eigen::Matrix<double, 6, 1> w;
    tiltctl::rotor_wrench(v, tiltctl::WrenchTerms{}, st, Eigen::Vector3d::Zero(), w);
    return w;
  };
  Eigen::Matrix<double, 6, 8> Jfd;
  for (int j = 0; j < 8; ++j) {
    Eigen::Matrix<double, 8, 1> zp = z, zm = z;
    const double h = 1e-6;
    zp(j) += h;
    zm(j) -= h;
    Jfd.col(j) = (wrench(zp) - wrench(zm)) / (2.0 * h);
  }
  Eigen::Matrix<double, 8, 1> grad = Eigen::Matrix<double, 8, 1>::Zero();
  grad.head<4>() = t.f;
  const Eigen::Matrix<double, 6, 1> lambda =
      Jfd.transpose().colPivHouseholderQr().solve(grad);
  CHECK((Jfd.transpose() * lambda - grad).norm() / grad.norm() < 1e-7);
}

TEST_CASE("trim: the 30 deg tilt-limit table and the infeasible 31 deg", "[dynamics][trim]") {
  const double bmax = trim_deg(30.0);
  const auto v = trim_plus_quad(bmax, 1e-15);
  const double mg = v.mass * v.gravity;
  const double table_fb[] = {0.342, 0.4226, 0.5}, table_s[] = {0.1736, 0.0872, 0.0};
  int row = 0;
  for (double phi_deg : {20.0, 25.0, 30.0}) {
    const double phi = trim_deg(phi_deg);
    const auto r = tiltctl::trim(v, tiltctl::TrimTarget::attitude(phi, 0.0));
    REQUIRE(r.ok());
    const auto& t = r.value();
    const double f_fb = mg * std::sin(phi) / (2.0 * std::sin(bmax));
    const double f_s = 0.5 * mg * std::sin(bmax - phi) / std::sin(bmax);
    CHECK(std::abs(t.q(0, 0) + bmax) < 1e-12);  // at the limit
    CHECK(std::abs(t.q(2, 0) - bmax) < 1e-12);
    CHECK(std::abs(t.f(0) - f_fb) < 1e-9);
    CHECK(std::abs(t.f(2) - f_fb) < 1e-9);
    CHECK(std::abs(t.f(1) - f_s) < 1e-9);
    CHECK(std::abs(t.f(3) - f_s) < 1e-9);
    CHECK(t.f(0) / mg == Approx(table_fb[row]).margin(5e-4));
    CHECK(t.f(1) / mg == Approx(table_s[row]).margin(5e-4));
    CHECK(trim_balance_error(v, t) <= 1e-9);
    ++row;
  }
  const auto bad = tiltctl::trim(v, tiltctl::TrimTarget::attitude(trim_deg(31.0), 0.0));
  REQUIRE(bad.status() == tiltctl::Status::Infeasible);
  const std::string msg = bad.message();
  INFO(msg);
  const double f_s31 = 0.5 * mg * std::sin(bmax - trim_deg(31.0)) / std::sin(bmax);
  CHECK(f_s31 / mg == Approx(-0.0175).margin(5e-5));
  CHECK(msg.find("trim: no trim within the limits: thrust of rotor ") == 0);
  CHECK(msg.find(tiltctl::detail::format("would be %.4g N, below its minimum 0 N", f_s31)) !=
        std::string::npos);
  CHECK(msg.find("at its limit -0.5236 rad") != std::string::npos);
  // With the thrusts kept >= 0 the tilts would have to reach φ = 31° = 0.5411 rad.
  CHECK(msg.find("tilt joint 1 would need -0.541") != std::string::npos);
  CHECK(msg.find("would need -0.5411 rad, beyond its limit -0.5236 rad") != std::string::npos);
  CHECK(msg.find("beyond its limit -0.5236 rad") != std::string::npos);
  // On request the out-of-limit trim is returned, flagged.
  tiltctl::TrimSettings lax;
  lax.allow_limit_violation = true;
  const auto flagged = tiltctl::trim(v, tiltctl::TrimTarget::attitude(trim_deg(31.0), 0.0), lax);
  REQUIRE(flagged.ok());
  CHECK_FALSE(flagged.value().feasible);
  CHECK(std::abs(flagged.value().f(1) - f_s31) < 1e-9);
  CHECK(flagged.value().note.find("thrust of rotor") != std::string::npos);
}

TEST_CASE("trim: an attitude beyond the Ryll quad's authority names the limit",
          "[dynamics][trim]") {
  const auto v = tiltctl::make_ryll_quad().value();  // |β| <= 0.6 rad
  const auto r = tiltctl::trim(v, tiltctl::TrimTarget::attitude(trim_deg(45.0), 0.0));
  REQUIRE(r.status() == tiltctl::Status::Infeasible);
  const std::string msg = r.message();
  INFO(msg);
  CHECK(msg.find("below its minimum 0 N") != std::string::npos);
  CHECK(msg.find("beyond its limit") != std::string::npos);
  // A thrust ceiling binds before the tilts at a steep climb.
  tiltctl::TrimTarget climb;
  climb.accel_W << 0.0, 0.0, 60.0;
  const auto c = tiltctl::trim(v, climb);
  REQUIRE(c.status() == tiltctl::Status::Infeasible);
  CHECK(std::string(c.message()).find("above its maximum 22.5 N") != std::string::npos);
}

TEST_CASE("trim: underactuated vehicles follow the thrust direction a + g e3 - F_ext / m",
          "[dynamics][trim]") {
  const auto hexa = tiltctl::make_fixed_hexa().value();  // rotors not canted: rank 4
  tiltctl::TrimTarget tt;
  tt.roll = 0.2;  // cannot be held
  tt.yaw = 0.4;
  tt.accel_W << 1.0, -0.5, 0.3;
  tt.force_ext_W << 0.6, 1.2, -0.2;
  const auto r = tiltctl::trim(hexa, tt);
  REQUIRE(r.ok());
  const auto& t = r.value();
  CHECK_FALSE(t.fully_actuated);
  CHECK_FALSE(t.attitude_held);
  CHECK(t.note.find("underactuated (rank 4 of 6)") == 0);
  const Eigen::Vector3d c =
      hexa.mass * (tt.accel_W + hexa.gravity * Eigen::Vector3d::UnitZ()) - tt.force_ext_W;
  const Eigen::Vector3d n = Eigen::AngleAxisd(-tt.yaw, Eigen::Vector3d::UnitZ()) * c.normalized();
  CHECK(std::abs(t.roll - -std::asin(n.y())) < 1e-12);
  CHECK(std::abs(t.pitch - std::atan2(n.x(), n.z())) < 1e-12);
  CHECK((t.R_WB().col(2) - c.normalized()).norm() < 1e-12);
  CHECK(t.yaw == 0.4);
  CHECK((t.f.array() - c.norm() / 6.0).abs().maxCoeff() < 1e-9);  // no moment: equal thrusts
  CHECK(trim_balance_error(hexa, t) <= 1e-9);
  // The tail-tilt tri keeps its hover roll (the hover_trim closed form) when asked for level.
  tiltctl::ExampleVehicleParams<double> p;
  p.arm_length = 0.3;
  p.coefficients.k_m = 0.016 * p.coefficients.k_f;
  const auto tri = tiltctl::make_tail_tilt_tricopter(p).value();
  const auto rt = tiltctl::trim(tri, tiltctl::TrimTarget::attitude(0.0, 0.0));
  REQUIRE(rt.ok());
  CHECK_FALSE(rt.value().fully_actuated);
  const auto ht = tiltctl::hover_trim(tri).value();
  CHECK(std::abs(rt.value().roll - ht.roll) < 1e-9);
  CHECK(std::abs(rt.value().q(1, 0) - ht.q(1, 0)) < 1e-9);
}

TEST_CASE("trim: wind, acceleration and body rates on the fully actuated quad",
          "[dynamics][trim]") {
  const auto v = tiltctl::make_ryll_quad().value();
  tiltctl::TrimTarget wind = tiltctl::TrimTarget::attitude(0.0, 0.0, 0.5);
  wind.force_ext_W << 1.5, -2.0, 0.0;  // [N]
  const auto rw = tiltctl::trim(v, wind);
  REQUIRE(rw.ok());
  CHECK(rw.value().attitude_held);
  CHECK(trim_balance_error(v, rw.value()) <= 1e-9);
  // Level, so the rotors push against the wind in the yawed body frame.
  tiltctl::RotorState<double, 4> st;
  st.Omega = rw.value().Omega;
  st.q = rw.value().q;
  Eigen::Matrix<double, 6, 1> w;
  tiltctl::rotor_wrench(v, tiltctl::WrenchTerms{}, st, Eigen::Vector3d::Zero(), w);
  const Eigen::Vector3d F_expect = rw.value().R_WB().transpose() *
                                   (v.mass * v.gravity * Eigen::Vector3d::UnitZ() - wind.force_ext_W);
  CHECK((w.tail<3>() - F_expect).norm() < 1e-9);

  tiltctl::TrimTarget turn = tiltctl::TrimTarget::attitude(trim_deg(8.0), trim_deg(-5.0), 1.0);
  turn.accel_W << 0.8, 0.4, -0.2;
  turn.omega_B << 0.3, -0.2, 1.5;
  turn.velocity_W << 3.0, 1.0, 0.0;
  const auto rt = tiltctl::trim(v, turn);
  REQUIRE(rt.ok());
  CHECK(rt.value().residual <= 1e-9);
  CHECK(trim_balance_error(v, rt.value()) <= 1e-9);  // includes ω × Jω and the gyroscopic torque
  // float vehicles are trimmed in double.
  const auto vf = tiltctl::make_ryll_quad<float>().value();
  const auto rf = tiltctl::trim(vf, tiltctl::TrimTarget::attitude(trim_deg(10.0), 0.0));
  REQUIRE(rf.ok());
  const auto rd = tiltctl::trim(v, tiltctl::TrimTarget::attitude(trim_deg(10.0), 0.0));
  REQUIRE(rd.ok());
  CHECK(static_cast<double>(rf.value().f(1)) == Approx(rd.value().f(1)).epsilon(1e-5));
}

TEST_CASE("trim: coupled actuators hold the coupling", "[dynamics][trim]") {
  // Front and back tilts driven by one actuator with gains −1 and +1 (the roll pair).
  tiltctl::ExampleVehicleParams<double> p;
  auto v0 = tiltctl::make_ryll_quad(p).value();
  std::array<tiltctl::RotorSpec<double>, 4> rotors = v0.rotors;
  rotors[0].joints[0].actuator = 0;
  rotors[0].joints[0].gain = -1.0;
  rotors[2].joints[0].actuator = 0;
  rotors[2].joints[0].gain = 1.0;
  rotors[2].joints[0].bias = 0.01;
  const auto v = tiltctl::make_vehicle<double, 4>(v0.mass, v0.J, rotors, v0.gravity).value();
  const auto r = tiltctl::trim(v, tiltctl::TrimTarget::attitude(trim_deg(12.0), trim_deg(3.0), 0.2));
  REQUIRE(r.ok());
  const auto& t = r.value();
  CHECK(t.num_actuators == 3);
  CHECK(t.q(0, 0) == -t.s(0));
  CHECK(t.q(2, 0) == t.s(0) + 0.01);
  CHECK(t.fully_actuated);
  CHECK(trim_balance_error(v, t) <= 1e-9);
}

TEST_CASE("trim: bad input is refused with what to fix", "[dynamics][trim]") {
  const auto v = tiltctl::make_ryll_quad().value();
  tiltctl::TrimTarget t;
  t.accel_W.x() = std::nan("");
  const auto r = tiltctl::trim(v, t);
  CHECK(r.status() == tiltctl::Status::InvalidArgument);
  CHECK(std::string(r.message()).find("trim: the target has non-finite entries") == 0);
  tiltctl::TrimSettings s;
  s.tilt_weight = -1.0;
  CHECK(tiltctl::trim(v, tiltctl::TrimTarget{}, s).status() == tiltctl::Status::InvalidArgument);
  // Centred-tilt preference: a level hover then needs no tilt at all.
  s.tilt_weight = 1e3;
  const auto c = tiltctl::trim(v, tiltctl::TrimTarget{}, s);
  REQUIRE(c.ok());
  CHECK(c.value().q.cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("trim: the fixed-tilt hexa hovers in place at roll 15 deg, not at 25 deg",
          "[dynamics][trim]") {
  // Its rotors are canted ±30° about their arms: the only way it makes lateral force is by
  // thrusting more on one set of rotors than the other, so its authority ends where a rotor's
  // thrust reaches 0.
  const auto v = tiltctl::make_canted_hexa().value();
  const auto r = tiltctl::trim(v, tiltctl::TrimTarget::attitude(trim_deg(15.0), 0.0, 0.0));
  REQUIRE(r.ok());
  const auto& t = r.value();
  CHECK(t.fully_actuated);
  CHECK(t.attitude_held);
  CHECK(t.feasible);
  CHECK(t.roll == trim_deg(15.0));
  CHECK(t.pitch == 0.0);
  for (int i = 0; i < 6; ++i) {
    const auto& c = v.rotors[static_cast<std::size_t>(i)].coefficients;
    CHECK(t.f(i) > c.k_f * c.omega_min * c.omega_min);
    CHECK(t.f(i) < c.k_f * c.omega_max * c.omega_max);
  }
  CHECK(trim_balance_error(v, t) <= 1e-9);

  const auto beyond = tiltctl::trim(v, tiltctl::TrimTarget::attitude(trim_deg(25.0), 0.0, 0.0));
  REQUIRE_FALSE(beyond.ok());
  CHECK(beyond.status() == tiltctl::Status::Infeasible);
  const std::string m = beyond.message();
  INFO(m);
  CHECK(m.find("thrust of rotor") != std::string::npos);
  CHECK(m.find("below its minimum 0 N") != std::string::npos);
}

TEST_CASE("trim: the quad-X needs the attitude of its thrust direction for an acceleration",
          "[dynamics][trim]") {
  // Underactuated: for a = (2, 0, 0) m/s² the thrust axis R_WB e3 must be parallel to
  // a + g e3 (no external force), whatever roll and pitch are commanded; the yaw is kept.
  const auto v = tiltctl::make_quad_x().value();
  tiltctl::TrimTarget target = tiltctl::TrimTarget::attitude(0.2, 0.0, 0.3);
  target.accel_W << 2.0, 0.0, 0.0;
  const auto r = tiltctl::trim(v, target);
  REQUIRE(r.ok());
  const auto& t = r.value();
  CHECK_FALSE(t.fully_actuated);
  CHECK_FALSE(t.attitude_held);
  CHECK(t.note.find("underactuated") != std::string::npos);
  CHECK(t.yaw == 0.3);
  const Eigen::Vector3d need = Eigen::Vector3d(2.0, 0.0, v.gravity).normalized();
  CHECK((t.R_WB().col(2) - need).norm() <= 1e-9);
  CHECK(t.f.sum() == Approx(v.mass * std::hypot(2.0, v.gravity)).epsilon(1e-9));
  CHECK(trim_balance_error(v, t) <= 1e-9);
}
