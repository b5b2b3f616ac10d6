#pragma once

/// \file
/// The decoupled controller of thesis Fig 8.1 (§8.5): the attitude LQR on the thrusts
/// (eq 8.6), an altitude LQT on the collective thrust (§8.5.2, eq 8.24), and a lateral MPC on
/// the tilts (appendix A, eq 8.33) with 0 ≤ α ≤ 20° (eq 8.34), its prediction model 8.14 (tilt
/// servos included, §8.5.2) or 8.10 (without, §8.5.1), its state from the observer of §8.2
/// (eqs 8.16–8.18) or measured.
///
///   f = f_h − K̄ [θ4 θ̇4] − K_alt [ξ2 θ2 θ̇2],   α = MPC(x_mpc, α(k−1), [θ1_ref 0])
///
/// Design time builds everything once; decoupled_step() is noexcept and allocation-free.

#include <array>
#include <limits>

#include "tiltctl/bench/lqt_controllers.hpp"
#include "tiltctl/control/lqe.hpp"
#include "tiltctl/control/observer.hpp"
#include "tiltctl/mpc/controller.hpp"

namespace tiltctl::bench {

/// The MPC's prediction model.
enum class LateralPrediction {
  WithTiltDynamics,     ///< eq 8.14 (8 states): §8.5.2
  WithoutTiltDynamics,  ///< eq 8.10 (4 states): §8.5.1
};

/// Where the MPC's state comes from.
enum class StateSource {
  Observer,           ///< the §8.2 observer in filter form: x̂(k|k), y(k) already used
  ObserverPredictor,  ///< the §8.2 observer in the predictor form of eq 8.18: x̂(k|k−1)
  Measured,  ///< the measured joints, and the servo states from the simulation ("full state")
};

/// Weights, horizons and limits of the decoupled controller (defaults: §8.5.2).
struct DecoupledDesign {
  AttitudeDesign attitude{};                        ///< the inner loop (eq 7.15)
  std::array<double, 3> altitude_Q{{1, 1.2, 0.1}};  ///< diag Q_kalt on [∫(θ2 − r) θ2 θ̇2]
  std::array<double, 2> altitude_R{{0.7, 0.7}};     ///< diag R_kalt
  LateralPrediction prediction = LateralPrediction::WithTiltDynamics;
  std::array<double, 2> mpc_Q{{3, 0.4}};                        ///< diag Q_mpc on [θ1 θ̇1]
  std::array<double, 2> mpc_R{{0.2, 0.2}};                      ///< diag R_mpc on [Δα1 Δα2]
  int Nx = 18;                                                  ///< prediction horizon
  int Nu = 6;                                                   ///< control horizon
  double alpha_min = 0.0;                                       ///< [rad] (eq 8.34)
  double alpha_max = 0.3491;                                    ///< [rad] (eq 8.34)
  double dalpha_max = std::numeric_limits<double>::infinity();  ///< |Δα| per sample [rad]
  StateSource state = StateSource::Observer;
  /// diag Q_obs on eq 8.16's states (the printed one is garbled; this is the reading of
  /// reference thesis-gains §5) and diag R_obs on the six measured joint states.
  std::array<double, 10> observer_Q{{0.01, 0.01, 20, 10, 20, 10, 1e3, 1e3, 1e3, 1e3}};
  std::array<double, 6> observer_R{{5, 10, 1, 1, 1, 1}};
};

/// The designed controller: immutable gains and models.
template <class Scalar = double>
struct DecoupledController {
  AttitudeController<Scalar> attitude;  ///< K̄ around the hover thrust
  ServoLaw<Scalar, 2, 2, 1> altitude;   ///< K1alt, Kxalt on [θ2 θ̇2]
  Observer<Scalar, 10, 4, 6> observer;  ///< eq 8.16 discretised, predictor and filter gains
  mpc::MpcProblem<double> mpc_problem;  ///< the lateral MPC as designed (for reports)
  LateralPrediction prediction = LateralPrediction::WithTiltDynamics;
  StateSource state = StateSource::Observer;
};

/// The run-time workspace: the MPC (its QP and warm start), the integrator and the observer
/// state. Set up once by make_decoupled_workspace(); then only decoupled_step() touches it.
template <class Scalar = double>
struct DecoupledWorkspace {
  mpc::Mpc<Scalar> mpc;
  ServoState<Scalar, 1> altitude;
  ObserverState<Scalar, 10> observer;
  Vector<Scalar, 2> alpha_prev = Vector<Scalar, 2>::Zero();  ///< the MPC's input at k−1
  VectorX<Scalar> x_mpc;                                     ///< (4 or 8) the MPC's state
};

/// Designs the controller of Fig 8.1 on the models of `p` (the thesis uses the identified set).
/// \return the controller; the failing part's status and message otherwise. Design time.
template <class Scalar = double>
Result<DecoupledController<Scalar>> design_decoupled_controller(const BenchParameters<double>& p,
                                                                const DecoupledDesign& w = {}) {
  using Out = DecoupledController<Scalar>;
  DecoupledController<Scalar> c;
  c.prediction = w.prediction;
  c.state = w.state;
  // 1. Inner loop (eq 7.15). The MPC model closes it with the gain designed here, in double.
  const auto att_m = attitude_model(p);
  const auto att_d = c2d_zoh(att_m.A, att_m.B, w.attitude.Ts);
  if (!att_d.ok()) return detail::fail_as<Out>(att_d, "decoupled: attitude LQR");
  const auto att_g = design_lqr(att_d.value().A, att_d.value().B, detail::diag_of(w.attitude.Q),
                                detail::diag_of(w.attitude.R));
  if (!att_g.ok()) return detail::fail_as<Out>(att_g, "decoupled: attitude LQR");
  const Eigen::MatrixXd K_bar = att_g.value().K;
  const auto att = design_attitude_controller<Scalar>(p, w.attitude);
  if (!att.ok()) return detail::fail_as<Out>(att, "decoupled");
  c.attitude = att.value();

  // 2. Altitude LQT (eq 8.24).
  const auto alt_m = altitude_model(p);
  const auto alt_g = design_servo_lqt(alt_m.A, alt_m.B, alt_m.C, detail::diag_of(w.altitude_Q),
                                      detail::diag_of(w.altitude_R), w.attitude.Ts);
  if (!alt_g.ok()) return detail::fail_as<Out>(alt_g, "decoupled: altitude LQT");
  const auto alt = make_servo_law<2, 2, 1, Scalar>(alt_g.value());  // the designed integrator
  if (!alt.ok()) return detail::fail_as<Out>(alt, "decoupled: altitude LQT");
  c.altitude = alt.value();

  // 3. Observer (eqs 8.16–8.18): steady-state Kalman gains of the discretised model.
  const auto obs_m = observer_model(p);
  const auto obs_d = c2d_zoh(obs_m.A, obs_m.B, w.attitude.Ts);
  if (!obs_d.ok()) return detail::fail_as<Out>(obs_d, "decoupled: observer");
  const auto obs_g = design_lqe(obs_d.value().A, obs_m.C, detail::diag_of(w.observer_Q),
                                detail::diag_of(w.observer_R));
  if (!obs_g.ok()) return detail::fail_as<Out>(obs_g, "decoupled: observer");
  const auto obs = make_observer<10, 4, 6>(obs_d.value().A.template cast<Scalar>().eval(),
                                           obs_d.value().B.template cast<Scalar>().eval(),
                                           obs_m.C.template cast<Scalar>().eval(),
                                           obs_g.value().L.template cast<Scalar>().eval(),
                                           obs_g.value().L_filter.template cast<Scalar>().eval());
  if (!obs.ok()) return detail::fail_as<Out>(obs, "decoupled: observer");
  c.observer = obs.value();

  // 4. Lateral MPC on eq 8.14 or 8.10, the inner loop closed.
  const auto lat = w.prediction == LateralPrediction::WithTiltDynamics
                       ? lateral_model_with_tilt_dynamics(p, K_bar, w.attitude.Ts)
                       : lateral_model_without_tilt_dynamics(p, K_bar, w.attitude.Ts);
  if (!lat.ok()) return detail::fail_as<Out>(lat, "decoupled: lateral MPC");
  mpc::MpcProblem<double>& pr = c.mpc_problem;
  pr.A = lat.value().model.A;
  pr.B = lat.value().model.B;
  pr.C = lat.value().C;
  pr.Nx = w.Nx;
  pr.Nu = w.Nu;
  pr.Q = detail::diag_of(w.mpc_Q);
  pr.R = detail::diag_of(w.mpc_R);
  pr.u_min = Eigen::Vector2d::Constant(w.alpha_min);
  pr.u_max = Eigen::Vector2d::Constant(w.alpha_max);
  if (w.dalpha_max < std::numeric_limits<double>::infinity()) {
    pr.du_min = Eigen::Vector2d::Constant(-w.dalpha_max);
    pr.du_max = Eigen::Vector2d::Constant(w.dalpha_max);
  }
  const auto cond = mpc::condense(pr);
  if (!cond.ok()) return detail::fail_as<Out>(cond, "decoupled: lateral MPC");
  return Out(std::move(c));
}

/// Sets up the run-time workspace of a designed controller (factors the MPC's QP). Design time.
template <class Scalar>
Result<DecoupledWorkspace<Scalar>> make_decoupled_workspace(const DecoupledController<Scalar>& c) {
  using Out = Result<DecoupledWorkspace<Scalar>>;
  DecoupledWorkspace<Scalar> ws;
  const auto cond = mpc::condense(c.mpc_problem);
  if (!cond.ok()) return detail::fail_as<DecoupledWorkspace<Scalar>>(cond, "decoupled: MPC");
  const auto s = ws.mpc.setup(cond.value().template cast<Scalar>());
  if (!s.ok()) return detail::fail_as<DecoupledWorkspace<Scalar>>(s, "decoupled: MPC");
  ws.x_mpc = VectorX<Scalar>::Zero(c.mpc_problem.A.rows());
  return Out(std::move(ws));
}

/// \realtime One step of the decoupled controller: noexcept, no allocation, bounded by the
/// MPC's QP iteration cap. Reports (never hides) a non-finite measurement (the laws hold their
/// trim, the MPC its clipped previous tilt) and an MPC fallback.
template <class Scalar>
ControlReport<Scalar> decoupled_step(const DecoupledController<Scalar>& c,
                                     DecoupledWorkspace<Scalar>& ws,
                                     const BenchMeasurement<Scalar>& m,
                                     const BenchReference<Scalar>& r) noexcept {
  ControlReport<Scalar> rep;
  const auto& y = m.y;
  // The joints in eq 8.16's order [θ4 θ̇4 θ1 θ̇1 θ2 θ̇2].
  Vector<Scalar, 6> y_obs;
  y_obs << y(kTheta4), y(kTheta4Dot), y(kTheta1), y(kTheta1Dot), y(kTheta2), y(kTheta2Dot);
  Vector<Scalar, 10> xh;
  if (c.state == StateSource::Observer) {
    if (observer_correct(c.observer, ws.observer, y_obs) != Status::Ok)
      rep.status = Status::InvalidArgument;
    xh = ws.observer.x_filt;
  } else if (c.state == StateSource::ObserverPredictor) {
    if (!y_obs.allFinite()) rep.status = Status::InvalidArgument;
    xh = ws.observer.x_pred;
  } else {
    xh.template head<6>() = y_obs;
    xh.template tail<4>() << m.tilt_state(0), m.tilt_state(2), m.tilt_state(1), m.tilt_state(3);
  }

  // Attitude (eq 8.6) and altitude (eq 8.24) on the thrusts.
  Vector<Scalar, 2> f_att, f_alt;
  if (lqr_step(c.attitude.law, Vector<Scalar, 2>(xh(0), xh(1)), Vector<Scalar, 2>::Zero(), f_att) !=
      Status::Ok)
    rep.status = Status::InvalidArgument;
  if (servo_step(c.altitude, ws.altitude, Vector<Scalar, 2>(xh(4), xh(5)),
                 Vector<Scalar, 1>(r.theta2), f_alt) != Status::Ok)
    rep.status = Status::InvalidArgument;

  // Lateral MPC on [θ4 θ̇4 θ1 θ̇1 (αef1 α̇ef1 αef2 α̇ef2)].
  ws.x_mpc.template head<4>() = xh.template head<4>();
  if (ws.x_mpc.size() == 8) ws.x_mpc.template tail<4>() << xh(6), xh(8), xh(7), xh(9);
  const Status ms = ws.mpc.step(ws.x_mpc, ws.alpha_prev, Vector<Scalar, 2>(r.theta1, Scalar(0)));
  const auto& out = ws.mpc.output();
  rep.fallback = out.fallback;
  rep.qp_iterations = out.iterations;
  if (ms != Status::Ok && rep.status == Status::Ok) rep.status = ms;
  ws.alpha_prev = out.u;

  rep.u << f_att + f_alt, out.u;  // f_att holds f_h (the LQR law's trim), f_alt the rest
  if (c.state != StateSource::Measured) {
    Vector<Scalar, 4> u_pert;
    u_pert << rep.u(0) - c.attitude.f_hover, rep.u(1) - c.attitude.f_hover, out.u;
    if (c.state == StateSource::Observer) {
      observer_predict(c.observer, ws.observer, u_pert);
    } else {
      observer_step(c.observer, ws.observer, u_pert, y_obs);  // eq 8.18
    }
  }
  return rep;
}

}  // namespace tiltctl::bench
