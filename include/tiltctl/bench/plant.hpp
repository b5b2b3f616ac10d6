#pragma once

/// \file
/// The nonlinear plant of the TRBC bench: the three joints θ1 (lateral), θ2 (vertical) and θ4
/// (attitude) driven by two thrusts and two tilts, with the actuators' dynamics and excursion
/// limits. Its linearisation at hover is eq 5.40 (ideal actuators) or eq 8.16 (tilt servos),
/// term by term, for any parameter set; the nonlinear terms are the trigonometry of the thrust
/// directions and lever arms. What the thesis leaves open and what was chosen: docs/bench.md.
///
///   θ̈1 = cos θ2 (a_lat cos θ4 − a41 sin θ4 F_up/F_up0) − μ1 θ̇1
///   θ̈2 = b2 cos θ2 (F_up cos θ4 + F_lat sin θ4 − F_up0) + a42 sin θ4 − μ2 θ̇2
///   θ̈4 = −c sin θ4 − μ4 θ̇4 + L1 f1 cos α1 − L2 f2 cos α2 − (L1 − L2) f_h
///   F_up = f1 cos α1 + f2 cos α2,  F_lat = f1 sin α1 − f2 sin α2,  F_up0 = 2 f_h,
///   a_lat = (e1 f1 sin α1 − e2 f2 sin α2) / f_h
///
/// Run time (the right-hand side): noexcept, fixed size, no allocation.

#include <algorithm>
#include <cmath>

#include "tiltctl/bench/parameters.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/servo_model.hpp"

namespace tiltctl::bench {

/// How the tilt command reaches the mechanism.
enum class TiltActuator {
  Ideal,  ///< α = the command (clamped to the excursion): the plant of §7.3.3 and §8.5.1 case 1
  Servo,  ///< the second-order servos of eq 8.13 on the clamped command (§8.5.1 case 3, §8.5.2)
};

/// How the tilt acts on θ1.
enum class LateralResponse {
  Physical,       ///< through the tilted thrust (eq 8.1)
  ThirdOrderFit,  ///< the identified third-order α1 → θ̇1 fit of eq 6.11 (§8.5.1 case 2),
                  ///< α2 mirrored as −(e2/e1)·α2 (the thesis gives no α2 counterpart)
};

/// What the plant includes besides the joints.
struct PlantOptions {
  TiltActuator tilt = TiltActuator::Servo;
  LateralResponse lateral = LateralResponse::Physical;
  bool motor_lag = false;    ///< first-order thrust lags of eqs 6.4/6.5 (off: f = the command)
  bool clamp_tilt = true;    ///< limit the tilt command to [alpha_min, alpha_max]
  bool clamp_thrust = true;  ///< limit the thrust command to [f_min, f_max]
};

/// Plant state (15): the joints in eq 5.38's order, the servo states, the motor thrusts and the
/// three states of the eq 6.11 fit. States a configuration does not use keep their value.
enum PlantState : int {
  kPlantTheta1 = 0,
  kPlantTheta2,
  kPlantTheta4,
  kPlantTheta1Dot,
  kPlantTheta2Dot,
  kPlantTheta4Dot,
  kPlantAlpha1,
  kPlantAlpha1Dot,
  kPlantAlpha2,
  kPlantAlpha2Dot,
  kPlantF1,
  kPlantF2,
  kPlantFit0,
  kPlantFit1,
  kPlantFit2,
  kPlantStates
};

template <class Scalar>
using PlantVector = Vector<Scalar, kPlantStates>;
/// Absolute commands [f1 f2 α1 α2] (N, N, rad, rad).
template <class Scalar>
using BenchCommand = Vector<Scalar, 4>;

/// A plant: a parameter set and what it includes. Immutable once built.
template <class Scalar = double>
struct BenchPlant {
  BenchParameters<Scalar> p;
  PlantOptions options;
};

/// Eq 6.11, third order: θ̇1/α1 = 9.936 / (s³ + 8.66 s² + 0.8724 s + 3.986).
namespace fit611 {
inline constexpr double kGain = 9.936;
inline constexpr double kDen[3] = {3.986, 0.8724, 8.66};  // s⁰, s¹, s² coefficients
}  // namespace fit611

/// The hover state: joints at rest at zero, tilts at zero, thrusts at f_h.
template <class Scalar>
PlantVector<Scalar> hover_state(const BenchPlant<Scalar>& plant) noexcept {
  PlantVector<Scalar> x = PlantVector<Scalar>::Zero();
  x(kPlantF1) = x(kPlantF2) = plant.p.f_hover;
  return x;
}

/// The hover command [f_h f_h 0 0].
template <class Scalar>
BenchCommand<Scalar> hover_command(const BenchPlant<Scalar>& plant) noexcept {
  BenchCommand<Scalar> u;
  u << plant.p.f_hover, plant.p.f_hover, Scalar(0), Scalar(0);
  return u;
}

/// The command as the actuators take it: clamped to the thrust range and the tilt excursion
/// when the options say so. Run time.
template <class Scalar>
BenchCommand<Scalar> limited_command(const BenchPlant<Scalar>& plant,
                                     const BenchCommand<Scalar>& u) noexcept {
  BenchCommand<Scalar> v = u;
  for (int i = 0; i < 2; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (plant.options.clamp_thrust) v(i) = std::clamp(v(i), plant.p.f_min[k], plant.p.f_max[k]);
    if (plant.options.clamp_tilt)
      v(2 + i) = std::clamp(v(2 + i), plant.p.alpha_min, plant.p.alpha_max);
  }
  return v;
}

/// ẋ = f(x, u) with u the absolute commands [f1 f2 α1 α2], held over the sample. Run time:
/// noexcept, no allocation. A non-finite u or x gives a non-finite ẋ (the integrator stops).
template <class Scalar>
void plant_rhs(const BenchPlant<Scalar>& plant, const PlantVector<Scalar>& x,
               const BenchCommand<Scalar>& u, PlantVector<Scalar>& x_dot) noexcept {
  using std::cos;
  using std::sin;
  const BenchParameters<Scalar>& p = plant.p;
  const PlantOptions& o = plant.options;
  const BenchCommand<Scalar> v = limited_command(plant, u);
  x_dot.setZero();

  // Actuators.
  const bool servo = o.tilt == TiltActuator::Servo;
  const Scalar a1 = servo ? x(kPlantAlpha1) : v(2), a2 = servo ? x(kPlantAlpha2) : v(3);
  const Scalar f1 = o.motor_lag ? x(kPlantF1) : v(0), f2 = o.motor_lag ? x(kPlantF2) : v(1);
  if (servo) {
    // The shared servo model on the command limited above. The excursion limit acts on the
    // command only (as in the thesis), so the servo itself runs without limits.
    const ServoLimits<Scalar> none{};
    for (int i = 0; i < 2; ++i) {
      const int a = kPlantAlpha1 + 2 * i;  // α_i, α̇_i
      TiltServoState<Scalar> s;
      s.q = x(a);
      s.q_dot = x(a + 1);
      const Vector<Scalar, 2> r =
          servo_rate(p.servo[static_cast<std::size_t>(i)], none, s, v(2 + i));
      x_dot(a) = r(0);
      x_dot(a + 1) = r(1);
    }
  }
  if (o.motor_lag) {
    x_dot(kPlantF1) = p.motor_pole[0] * (v(0) - x(kPlantF1));
    x_dot(kPlantF2) = p.motor_pole[1] * (v(1) - x(kPlantF2));
  }

  // Thrust directions in the TRBC frame (eq 5.35 with the corrected frame P).
  const Scalar th2 = x(kPlantTheta2), th4 = x(kPlantTheta4);
  const Scalar F_up = f1 * cos(a1) + f2 * cos(a2);
  const Scalar F_lat = f1 * sin(a1) - f2 * sin(a2);
  const Scalar F_up0 = Scalar(2) * p.f_hover;
  const Scalar a_lat = (p.e_tilt[0] * f1 * sin(a1) - p.e_tilt[1] * f2 * sin(a2)) / p.f_hover;

  x_dot(kPlantTheta1) = x(kPlantTheta1Dot);
  x_dot(kPlantTheta2) = x(kPlantTheta2Dot);
  x_dot(kPlantTheta4) = x(kPlantTheta4Dot);
  const Scalar coupling = -p.a41 * sin(th4) * F_up / F_up0;
  if (o.lateral == LateralResponse::Physical) {
    x_dot(kPlantTheta1Dot) = cos(th2) * (a_lat * cos(th4) + coupling) - p.mu1 * x(kPlantTheta1Dot);
  } else {
    // θ̇1 = v + g z0, where v̇ = −μ1 v + coupling and z is the fit's controllable realisation
    // driven by w = α1 − (e2/e1) α2; so θ̈1 = −μ1 (θ̇1 − g z0) + coupling + g z1.
    const Scalar g = Scalar(fit611::kGain);
    const Scalar w = a1 - p.e_tilt[1] / p.e_tilt[0] * a2;
    x_dot(kPlantFit0) = x(kPlantFit1);
    x_dot(kPlantFit1) = x(kPlantFit2);
    x_dot(kPlantFit2) = w - Scalar(fit611::kDen[0]) * x(kPlantFit0) -
                        Scalar(fit611::kDen[1]) * x(kPlantFit1) -
                        Scalar(fit611::kDen[2]) * x(kPlantFit2);
    x_dot(kPlantTheta1Dot) =
        -p.mu1 * (x(kPlantTheta1Dot) - g * x(kPlantFit0)) + cos(th2) * coupling + g * x(kPlantFit1);
  }
  x_dot(kPlantTheta2Dot) = p.b2 * cos(th2) * (F_up * cos(th4) + F_lat * sin(th4) - F_up0) +
                           p.a42 * sin(th4) - p.mu2 * x(kPlantTheta2Dot);
  x_dot(kPlantTheta4Dot) = -p.c * sin(th4) - p.mu4 * x(kPlantTheta4Dot) + p.L[0] * f1 * cos(a1) -
                           p.L[1] * f2 * cos(a2) - (p.L[0] - p.L[1]) * p.f_hover;
}

}  // namespace tiltctl::bench
