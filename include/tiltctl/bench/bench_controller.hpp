#pragma once

/// \file
/// Every bench controller of ch. VII and VIII behind one run-time call: the attitude LQR
/// (§7.2.2), the LQT servomechanisms with fixed and with tilting rotors (§7.3.3) and the
/// decoupled LQR + LQT + MPC of Fig 8.1, designed from an ExperimentSpec's controller kind,
/// weights, design parameter set and Ts. `run_experiment` (bench/run_experiment.hpp) and the
/// bench firmware (examples/bench_firmware) both build their controller with
/// make_bench_controller(), so the simulated experiment and the bench run the same gains.
///
/// make_bench_controller() is design time (it allocates the MPC's workspace);
/// BenchController::step() is run time: noexcept, no allocation, bounded by the MPC's QP
/// iteration cap.

#include <string>
#include <utility>

#include "tiltctl/bench/decoupled_controller.hpp"
#include "tiltctl/bench/experiment.hpp"
#include "tiltctl/bench/lqt_controllers.hpp"

namespace tiltctl::bench {

/// One of the bench controllers, selected by `kind`, with its run-time state. Only the member
/// of `kind` is designed; the others stay default.
struct BenchController {
  ControllerKind kind{};
  AttitudeController<double> attitude;   ///< AttitudeLqr
  LqtController<double, 2> lqt_fixed;    ///< LqtFixed
  LqtController<double, 4> lqt_tilt;     ///< LqtTilt
  LqtState<double> lqt_state;            ///< the LQT integrator [rad s]
  DecoupledController<double> decoupled; ///< Decoupled
  DecoupledWorkspace<double> workspace;  ///< Decoupled: MPC, observer, integrator
  double tilt_min = 0, tilt_max = 0;     ///< the declared tilt command limits [rad]

  /// \realtime One controller step: measurement in eq 5.38's order, references [rad];
  /// returns the absolute command [f1 f2 α1 α2] [N, N, rad, rad] and what replaced part of it
  /// (ControlReport). noexcept, no allocation.
  ControlReport<double> step(const BenchMeasurement<double>& m,
                             const BenchReference<double>& r) noexcept {
    switch (kind) {
      case ControllerKind::AttitudeLqr:
        return attitude_step(attitude, m);
      case ControllerKind::LqtFixed:
        return lqt_step(lqt_fixed, lqt_state, m, r);
      case ControllerKind::LqtTilt:
        return lqt_step(lqt_tilt, lqt_state, m, r);
      case ControllerKind::Decoupled:
        return decoupled_step(decoupled, workspace, m, r);
    }
    return {};
  }
};

/// \designtime Designs the controller of `s.controller` on `s.design_parameters` with the
/// spec's weights at `s.Ts` (the Ts fields of the weight structs are overridden; the LQT's
/// `tilting` follows the kind), and sets up its run-time state.
/// \return the controller, or the failing design's status with a message starting
///         "controller: ".
inline Result<BenchController> make_bench_controller(const ExperimentSpec& s) {
  using Out = Result<BenchController>;
  BenchController c;
  c.kind = s.controller;
  const auto& p = s.design_parameters;
  c.tilt_min = p.alpha_min;
  c.tilt_max = p.alpha_max;
  switch (s.controller) {
    case ControllerKind::AttitudeLqr: {
      AttitudeDesign w = s.attitude;
      w.Ts = s.Ts;
      const auto a = design_attitude_controller<double>(p, w);
      if (!a.ok()) return detail::fail_as<BenchController>(a, "controller");
      c.attitude = a.value();
      return Out(std::move(c));
    }
    case ControllerKind::LqtFixed:
    case ControllerKind::LqtTilt: {
      LqtDesign w = s.lqt;
      w.Ts = s.Ts;
      w.tilting = s.controller == ControllerKind::LqtTilt;
      if (w.tilting) {
        const auto l = design_lqt_controller<double, 4>(p, w);
        if (!l.ok()) return detail::fail_as<BenchController>(l, "controller");
        c.lqt_tilt = l.value();
      } else {
        const auto l = design_lqt_controller<double, 2>(p, w);
        if (!l.ok()) return detail::fail_as<BenchController>(l, "controller");
        c.lqt_fixed = l.value();
      }
      return Out(std::move(c));
    }
    case ControllerKind::Decoupled: {
      DecoupledDesign w = s.decoupled;
      w.attitude.Ts = s.Ts;
      const auto d = design_decoupled_controller<double>(p, w);
      if (!d.ok()) return detail::fail_as<BenchController>(d, "controller");
      c.decoupled = d.value();
      auto ws = make_decoupled_workspace(c.decoupled);
      if (!ws.ok()) return detail::fail_as<BenchController>(ws, "controller");
      c.workspace = std::move(ws.value());
      c.tilt_min = w.alpha_min;
      c.tilt_max = w.alpha_max;
      return Out(std::move(c));
    }
  }
  return Out::failure(Status::InvalidArgument, "controller: unknown kind");
}

}  // namespace tiltctl::bench
