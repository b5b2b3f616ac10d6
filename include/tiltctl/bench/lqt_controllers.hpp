#pragma once

/// \file
/// The controllers of thesis ch. VII on the bench: the attitude LQR of §7.2.2 (eq 7.15) and the
/// LQT servomechanisms of §7.3.3 with fixed and with tilting rotors. Designed from the thesis
/// weights with the library's recipe (continuous model → integral augmentation → ZOH → DARE:
/// the one that reproduces the printed gains); run-time steps noexcept, fixed size, no
/// allocation.

#include <array>
#include <string>

#include "tiltctl/bench/linear_models.hpp"
#include "tiltctl/bench/measurement.hpp"
#include "tiltctl/control/lqr.hpp"
#include "tiltctl/control/lqr_law.hpp"
#include "tiltctl/control/servo_law.hpp"
#include "tiltctl/control/servo_lqt.hpp"

namespace tiltctl::bench {

/// Weights of the attitude LQR (§7.2.2): x = [θ4 θ̇4], u = [f1 f2].
struct AttitudeDesign {
  std::array<double, 2> Q{{1.6, 0.3}};  ///< diag Q_k
  std::array<double, 2> R{{0.2, 0.2}};  ///< diag R_k
  double Ts = 0.02;                     ///< [s]
};

/// Weights of the LQT servomechanism (§7.3.3): z = [∫e1 ∫e2 θ1 θ2 θ4 θ̇1 θ̇2 θ̇4].
struct LqtDesign {
  bool tilting = true;  ///< inputs [f1 f2 α1 α2] (true) or [f1 f2] (fixed rotors)
  std::array<double, 8> Q{{0.1, 0.8, 0.3, 0.08, 0.5, 0.1, 0.3, 0.2}};  ///< diag Q_k
  std::array<double, 4> R{{1, 1, 0.2, 0.2}};  ///< diag R_k (the first two without tilt)
  double Ts = 0.02;                           ///< [s]
};

namespace detail {
template <std::size_t N>
Eigen::MatrixXd diag_of(const std::array<double, N>& d, std::size_t n = N) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) v(static_cast<Eigen::Index>(i)) = d[i];
  return v.asDiagonal();
}
template <class T, class U>
Result<T> fail_as(const Result<U>& r, const char* where) {
  return Result<T>::failure(r.status(), std::string(where) + ": " + r.message());
}
}  // namespace detail

/// The attitude LQR: f = f_h − K̄ [θ4 θ̇4], tilts vertical. Immutable once designed.
template <class Scalar = double>
struct AttitudeController {
  LqrLaw<Scalar, 2, 2> law;  ///< K̄ (eq 7.15) around the hover thrust
  Scalar f_hover{0};         ///< [N]
};

/// Designs the attitude LQR on eq 7.15's plant of the parameter set `p`.
/// \return the controller; the DARE's status when the design fails. Design time.
template <class Scalar = double>
Result<AttitudeController<Scalar>> design_attitude_controller(const BenchParameters<double>& p,
                                                              const AttitudeDesign& w = {}) {
  using Out = AttitudeController<Scalar>;
  const auto m = attitude_model(p);
  const auto d = c2d_zoh(m.A, m.B, w.Ts);
  if (!d.ok()) return detail::fail_as<Out>(d, "attitude LQR");
  const auto g = design_lqr(d.value().A, d.value().B, detail::diag_of(w.Q), detail::diag_of(w.R));
  if (!g.ok()) return detail::fail_as<Out>(g, "attitude LQR");
  const Vector<Scalar, 2> trim = Vector<Scalar, 2>::Constant(static_cast<Scalar>(p.f_hover));
  const auto law = make_lqr_law<2, 2>(g.value().K.cast<Scalar>().eval(), trim);
  if (!law.ok()) return detail::fail_as<Out>(law, "attitude LQR");
  return Out{law.value(), static_cast<Scalar>(p.f_hover)};
}

/// \realtime One step of the attitude LQR. A non-finite θ4 or θ̇4 holds the hover thrust and
/// returns InvalidArgument.
template <class Scalar>
ControlReport<Scalar> attitude_step(const AttitudeController<Scalar>& c,
                                    const BenchMeasurement<Scalar>& m) noexcept {
  ControlReport<Scalar> rep;
  const Vector<Scalar, 2> x(m.y(kTheta4), m.y(kTheta4Dot));
  Vector<Scalar, 2> f;
  rep.status = lqr_step(c.law, x, Vector<Scalar, 2>::Zero(), f);
  rep.u << f(0), f(1), Scalar(0), Scalar(0);
  return rep;
}

/// The LQT servomechanism u = −K1 ξ − Kx χ around hover, ξ the integral of [θ1 θ2] − r as
/// the design discretised it (servo_law.hpp).
/// \tparam Nu 2 (fixed rotors: tilts held vertical) or 4 (tilting rotors).
template <class Scalar, int Nu>
struct LqtController {
  static_assert(Nu == 2 || Nu == 4, "the bench LQT has 2 (fixed) or 4 (tilting) inputs");
  ServoLaw<Scalar, 6, Nu, 2> law;  ///< K1, Kx, Cc = [θ1 θ2], trim [f_h f_h (0 0)]
};

/// The integrator of an LQT controller (run-time workspace).
template <class Scalar>
using LqtState = ServoState<Scalar, 2>;

/// Designs the §7.3.3 LQT on the eq 5.40 plant of `p` (the thesis's gains come from
/// lqt_design_parameters()). \return the controller; the design's status when it fails.
template <class Scalar, int Nu>
Result<LqtController<Scalar, Nu>> design_lqt_controller(const BenchParameters<double>& p,
                                                        const LqtDesign& w = {}) {
  using Out = LqtController<Scalar, Nu>;
  if (w.tilting != (Nu == 4))
    return Result<Out>::failure(
        Status::InvalidArgument,
        "LQT: LqtDesign::tilting must match the controller's inputs (Nu = 4 "
        "for tilting rotors, 2 for fixed)");
  const auto m = lqt_design_model(p, w.tilting);
  const auto g = design_servo_lqt(m.A, m.B, m.C, detail::diag_of(w.Q),
                                  detail::diag_of(w.R, static_cast<std::size_t>(Nu)), w.Ts);
  if (!g.ok()) return detail::fail_as<Out>(g, "LQT");
  auto law = make_servo_law<6, Nu, 2, Scalar>(g.value());  // the designed integrator
  if (!law.ok()) return detail::fail_as<Out>(law, "LQT");
  law.value().u_trim.template head<2>().setConstant(static_cast<Scalar>(p.f_hover));
  return Out{law.value()};
}

/// \realtime One LQT step. A non-finite measurement holds the trim (and the integrator) and
/// returns InvalidArgument.
template <class Scalar, int Nu>
ControlReport<Scalar> lqt_step(const LqtController<Scalar, Nu>& c, LqtState<Scalar>& state,
                               const BenchMeasurement<Scalar>& m,
                               const BenchReference<Scalar>& r) noexcept {
  ControlReport<Scalar> rep;
  Vector<Scalar, Nu> u;
  rep.status = servo_step(c.law, state, m.y, Vector<Scalar, 2>(r.theta1, r.theta2), u);
  rep.u.setZero();
  rep.u.template head<Nu>() = u;
  return rep;
}

}  // namespace tiltctl::bench
