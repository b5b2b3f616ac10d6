// The nonlinear bench plant: its finite-difference linearisation at hover against the linear
// models of the same parameter set (eq 5.40, eq 8.16, a motor-lag and an eq 6.11 augmentation
// written out here), the hover equilibrium, the actuator limits and a conservation law.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include <tiltctl/bench/linear_models.hpp>
#include <tiltctl/bench/plant.hpp>
#include <tiltctl/sim/rk4.hpp>

using Eigen::MatrixXd;
namespace tb = tiltctl::bench;

namespace {
using PV = tb::PlantVector<double>;
using Cmd = tb::BenchCommand<double>;

// Central differences of f at hover, over the plant states `states` and all four inputs.
void fd_linearise(const tb::BenchPlant<double>& plant, const std::vector<int>& states, MatrixXd& A,
                  MatrixXd& B) {
  const PV x0 = tb::hover_state(plant);
  const Cmd u0 = tb::hover_command(plant);
  const auto n = static_cast<Eigen::Index>(states.size());
  A = MatrixXd::Zero(n, n);
  B = MatrixXd::Zero(n, 4);
  const double h = 1e-6;
  auto column = [&](const PV& xp, const PV& xm, const Cmd& up, const Cmd& um) {
    PV fp, fm;
    tb::plant_rhs(plant, xp, up, fp);
    tb::plant_rhs(plant, xm, um, fm);
    Eigen::VectorXd col(n);
    for (Eigen::Index i = 0; i < n; ++i)
      col(i) = (fp(states[static_cast<std::size_t>(i)]) - fm(states[static_cast<std::size_t>(i)])) /
               (2 * h);
    return col;
  };
  for (Eigen::Index j = 0; j < n; ++j) {
    PV xp = x0, xm = x0;
    xp(states[static_cast<std::size_t>(j)]) += h;
    xm(states[static_cast<std::size_t>(j)]) -= h;
    A.col(j) = column(xp, xm, u0, u0);
  }
  for (int j = 0; j < 4; ++j) {
    Cmd up = u0, um = u0;
    up(j) += h;
    um(j) -= h;
    B.col(j) = column(x0, x0, up, um);
  }
}

tb::BenchPlant<double> unclamped(tb::BenchParameters<double> p, tb::TiltActuator tilt) {
  tb::BenchPlant<double> plant{p, {}};
  plant.options.tilt = tilt;
  // The linear model has no limits; hover tilt 0 sits on the lower one, so lift them here.
  plant.options.clamp_tilt = plant.options.clamp_thrust = false;
  return plant;
}

const std::vector<int> kJoints = {tb::kPlantTheta1,    tb::kPlantTheta2,    tb::kPlantTheta4,
                                  tb::kPlantTheta1Dot, tb::kPlantTheta2Dot, tb::kPlantTheta4Dot};
}  // namespace

TEST_CASE("the plant linearised at hover is eq 5.40 of the same parameter set", "[bench]") {
  for (const auto& p : {tb::identified_parameters<double>(), tb::calculated_parameters<double>(),
                        tb::lqt_design_parameters<double>()}) {
    MatrixXd A, B;
    fd_linearise(unclamped(p, tb::TiltActuator::Ideal), kJoints, A, B);
    const auto m = tb::bench_linear_model(p);
    CHECK((A - m.A).cwiseAbs().maxCoeff() < 1e-6);
    CHECK((B - m.B).cwiseAbs().maxCoeff() < 1e-6);
  }
}

TEST_CASE("with the tilt servos the linearisation is the observer model 8.16", "[bench]") {
  // 8.16's state order: [θ4 θ̇4 θ1 θ̇1 θ2 θ̇2 αef1 αef2 α̇ef1 α̇ef2].
  const std::vector<int> order = {tb::kPlantTheta4,    tb::kPlantTheta4Dot, tb::kPlantTheta1,
                                  tb::kPlantTheta1Dot, tb::kPlantTheta2,    tb::kPlantTheta2Dot,
                                  tb::kPlantAlpha1,    tb::kPlantAlpha2,    tb::kPlantAlpha1Dot,
                                  tb::kPlantAlpha2Dot};
  const auto p = tb::identified_parameters<double>();
  MatrixXd A, B;
  fd_linearise(unclamped(p, tb::TiltActuator::Servo), order, A, B);
  const auto m = tb::observer_model(p);
  CHECK((A - m.A).cwiseAbs().maxCoeff() < 1e-6);
  CHECK((B - m.B).cwiseAbs().maxCoeff() < 1e-6);
}

TEST_CASE("motor lags add ḟ = p (f_cmd − f) and move the thrust inputs behind them", "[bench]") {
  const auto p = tb::identified_parameters<double>();
  auto plant = unclamped(p, tb::TiltActuator::Ideal);
  plant.options.motor_lag = true;
  std::vector<int> states = kJoints;
  states.push_back(tb::kPlantF1);
  states.push_back(tb::kPlantF2);
  MatrixXd A, B;
  fd_linearise(plant, states, A, B);
  const auto m = tb::bench_linear_model(p);
  MatrixXd A_want = MatrixXd::Zero(8, 8), B_want = MatrixXd::Zero(8, 4);
  A_want.topLeftCorner(6, 6) = m.A;
  A_want.block(0, 6, 6, 2) = m.B.leftCols(2);  // thrust acts through the lagged states
  B_want.topRightCorner(6, 2) = m.B.rightCols(2);
  for (int i = 0; i < 2; ++i) {
    A_want(6 + i, 6 + i) = -p.motor_pole[static_cast<std::size_t>(i)];
    B_want(6 + i, i) = p.motor_pole[static_cast<std::size_t>(i)];
  }
  CHECK((A - A_want).cwiseAbs().maxCoeff() < 1e-6);
  CHECK((B - B_want).cwiseAbs().maxCoeff() < 1e-6);
}

TEST_CASE("the eq 6.11 lateral response has the third-order fit's transfer function", "[bench]") {
  const auto p = tb::identified_parameters<double>();
  auto plant = unclamped(p, tb::TiltActuator::Ideal);
  plant.options.lateral = tb::LateralResponse::ThirdOrderFit;
  const std::vector<int> states = {tb::kPlantTheta1Dot, tb::kPlantFit0, tb::kPlantFit1,
                                   tb::kPlantFit2};
  MatrixXd A, B;
  fd_linearise(plant, states, A, B);
  // θ̇1(s)/α1(s) = C (sI − A)⁻¹ B must be 9.936 / (s³ + 8.66 s² + 0.8724 s + 3.986).
  const Eigen::RowVector4d C(1, 0, 0, 0);
  for (const double w : {0.1, 0.68, 3.0}) {
    const std::complex<double> s(0, w);
    const Eigen::Matrix4cd M = s * Eigen::Matrix4cd::Identity() - A.cast<std::complex<double>>();
    const std::complex<double> G =
        (C.cast<std::complex<double>>() * M.inverse() * B.col(2).cast<std::complex<double>>())(0);
    const std::complex<double> want = 9.936 / (s * s * s + 8.66 * s * s + 0.8724 * s + 3.986);
    CHECK(std::abs(G - want) < 1e-6 * std::abs(want));
    // α2 is mirrored with −e2/e1.
    const std::complex<double> G2 =
        (C.cast<std::complex<double>>() * M.inverse() * B.col(3).cast<std::complex<double>>())(0);
    CHECK(std::abs(G2 + p.e_tilt[1] / p.e_tilt[0] * want) < 1e-6 * std::abs(want));
  }
}

TEST_CASE("hover is an equilibrium of every configuration", "[bench]") {
  for (const auto tilt : {tb::TiltActuator::Ideal, tb::TiltActuator::Servo}) {
    for (const bool lag : {false, true}) {
      tb::BenchPlant<double> plant{tb::identified_parameters<double>(), {}};
      plant.options.tilt = tilt;
      plant.options.motor_lag = lag;
      PV f;
      tb::plant_rhs(plant, tb::hover_state(plant), tb::hover_command(plant), f);
      CHECK(f.cwiseAbs().maxCoeff() == 0.0);
    }
  }
}

TEST_CASE("the actuators clamp to the tilt excursion and the ESC thrust range", "[bench]") {
  tb::BenchPlant<double> plant{tb::identified_parameters<double>(), {}};
  Cmd u;
  u << 5.0, -1.0, -0.2, 0.9;
  const Cmd v = tb::limited_command(plant, u);
  CHECK(v(0) == plant.p.f_max[0]);
  CHECK(v(1) == plant.p.f_min[1]);
  CHECK(v(2) == 0.0);
  CHECK(v(3) == plant.p.alpha_max);
  plant.options.clamp_thrust = plant.options.clamp_tilt = false;
  CHECK(tb::limited_command(plant, u) == u);
  // With ideal tilts, a negative command gives no lateral acceleration (the mechanism stops).
  plant.options.clamp_tilt = true;
  plant.options.tilt = tb::TiltActuator::Ideal;
  Cmd neg = tb::hover_command(plant);
  neg(2) = -0.3;
  PV f;
  tb::plant_rhs(plant, tb::hover_state(plant), neg, f);
  CHECK(f(tb::kPlantTheta1Dot) == 0.0);
  Cmd nan_cmd = neg;
  nan_cmd(0) = std::nan("");
  tb::plant_rhs(plant, tb::hover_state(plant), nan_cmd, f);
  CHECK_FALSE(f.allFinite());
}

TEST_CASE("without friction the attitude pendulum conserves its energy", "[bench]") {
  // θ̈4 = −c sin θ4 at hover thrust: E = θ̇4²/2 + c (1 − cos θ4) is constant, far outside the
  // linear range (θ4 = 60°), which the linear model cannot show.
  tb::BenchPlant<double> plant{tb::calculated_parameters<double>(), {}};  // μ4 = 0
  plant.options.tilt = tb::TiltActuator::Ideal;
  PV x = tb::hover_state(plant);
  x(tb::kPlantTheta4) = M_PI / 3;
  const Cmd u = tb::hover_command(plant);
  auto energy = [&](const PV& s) {
    return 0.5 * s(tb::kPlantTheta4Dot) * s(tb::kPlantTheta4Dot) +
           plant.p.c * (1 - std::cos(s(tb::kPlantTheta4)));
  };
  const double E0 = energy(x);
  auto rhs = [&](double, const PV& s, PV& ds) { tb::plant_rhs(plant, s, u, ds); };
  for (int k = 0; k < 500; ++k) REQUIRE(tiltctl::sim::rk4_sample(rhs, 0.02 * k, 0.02, 10, x) == 10);
  CHECK(std::abs(energy(x) - E0) < 1e-8 * E0);
  CHECK(std::abs(x(tb::kPlantTheta4)) <= M_PI / 3 + 1e-9);
}

TEST_CASE("the plant runs in float", "[bench]") {
  tb::BenchPlant<float> plant{tb::identified_parameters<float>(), {}};
  tb::PlantVector<float> x = tb::hover_state(plant), f;
  x(tb::kPlantTheta4) = 0.1f;
  tb::plant_rhs(plant, x, tb::hover_command(plant), f);
  CHECK(std::abs(f(tb::kPlantTheta4Dot) + plant.p.c * std::sin(0.1f)) < 1e-5f);
}

TEST_CASE("the bench plant's servo states are the shared servo model, continuous and discrete",
          "[bench][servo]") {
  // A 0.2 rad step of tilt 1 inside the excursion [0, 0.3491] (overshoot 2.6 %), thrusts at
  // hover: the plant's α1 states, RK4 of servo_rate on their own, the exact ZOH step and the
  // closed-form step response of s² + 8.145 s + 28.695.
  tb::BenchPlant<double> plant{tb::identified_parameters<double>(), {}};
  const tiltctl::ServoModel<double>& m = plant.p.servo[0];
  const double Ts = 0.02, u_step = 0.2, h = Ts / 20.0;
  Cmd u = tb::hover_command(plant);
  u(2) = u_step;
  PV x = tb::hover_state(plant);
  tiltctl::ServoLimits<double> lim;  // the bench limits the command: inside them, none bind
  lim.q_min = plant.p.alpha_min;
  lim.q_max = plant.p.alpha_max;
  const auto d = tiltctl::discretize_servo(m, lim, Ts);
  REQUIRE(d.ok());
  tiltctl::TiltServoState<double> c, z;
  const double wd = m.omega_n * std::sqrt(1.0 - m.zeta * m.zeta);
  double gap_plant = 0.0, gap_zoh = 0.0, gap_exact = 0.0, peak = 0.0;
  auto rhs = [&](double, const PV& xs, PV& xd) { tb::plant_rhs(plant, xs, u, xd); };
  for (int k = 1; k <= 150; ++k) {
    REQUIRE(tiltctl::sim::rk4_sample(rhs, (k - 1) * Ts, Ts, 20, x) == 20);
    for (int i = 0; i < 20; ++i) {
      auto f = [&](const Eigen::Vector2d& v) {
        tiltctl::TiltServoState<double> t;
        t.q = v(0);
        t.q_dot = v(1);
        return tiltctl::servo_rate(m, lim, t, u_step);
      };
      const Eigen::Vector2d v(c.q, c.q_dot);
      const Eigen::Vector2d k1 = f(v), k2 = f(v + 0.5 * h * k1), k3 = f(v + 0.5 * h * k2),
                            k4 = f(v + h * k3);
      const Eigen::Vector2d vn = v + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      c.q = vn(0);
      c.q_dot = vn(1);
    }
    REQUIRE(tiltctl::servo_step(d.value(), z, u_step));
    const double t = k * Ts;
    const double exact =
        u_step * (1.0 - std::exp(-m.zeta * m.omega_n * t) *
                            (std::cos(wd * t) + m.zeta / std::sqrt(1 - m.zeta * m.zeta) * std::sin(wd * t)));
    gap_plant = std::max({gap_plant, std::abs(x(tb::kPlantAlpha1) - c.q),
                          std::abs(x(tb::kPlantAlpha1Dot) - c.q_dot)});
    gap_zoh = std::max(gap_zoh, std::abs(z.q - c.q));
    gap_exact = std::max(gap_exact, std::abs(z.q - exact));
    peak = std::max(peak, x(tb::kPlantAlpha1));
  }
  INFO("plant vs RK4 " << gap_plant << ", ZOH vs RK4 " << gap_zoh << ", ZOH vs closed form "
                       << gap_exact << " rad; peak " << peak << " rad");
  CHECK(peak > u_step * 1.01);       // the overshoot is there
  CHECK(peak < plant.p.alpha_max);   // and inside the excursion
  CHECK(gap_plant < 1e-14);
  CHECK(gap_zoh < 1e-9);
  CHECK(gap_exact < 1e-13);
  CHECK(x(tb::kPlantAlpha2) == 0.0);  // tilt 2 held at its zero command
}
