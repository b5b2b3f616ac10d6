#pragma once

/// \file
/// Parameter sets of the TRBC test bench (thesis ch. IV–VI): the coefficients of the linear
/// model (eqs 5.40–5.42, 8.1) as Table 6.1 gives them, "calculated" from the CAD model and
/// "identified" by experiment, with the table's friction/disbalance swap fixed; the mixed set
/// behind the printed LQT gains of §7.3.3; the tilt-servo dynamics (6.9/6.10 as 8.13 uses them);
/// the motor lags (6.4/6.5) and the static PWM fits (6.2/6.3, 6.7/6.8). All in SI units and
/// radians. Where each value comes from and what was corrected: docs/bench.md.

#include <array>

#include "tiltctl/dynamics/pwm_map.hpp"
#include "tiltctl/dynamics/servo_model.hpp"

namespace tiltctl::bench {

/// The TRBC bench: coefficients of eq 8.1 / 5.41–5.42 per unit of each input, in the thesis's
/// normalised form (each one already divided by its inertia term). Joint angles: θ1 lateral
/// (vertical axis), θ2 vertical (horizontal axis), θ4 attitude (about the arm). Inputs: thrusts
/// f1, f2 [N] and tilt angles α1, α2 [rad].
template <class Scalar = double>
struct BenchParameters {
  Scalar a41{0};  ///< l2 fx0/den1: θ4 → θ̈1 coupling; A(θ̈1, θ4) = −a41          [1/s²]
  Scalar a42{0};  ///< l2 fy0/den2: θ4 → θ̈2 coupling; A(θ̈2, θ4) = +a42 (0)       [1/s²]
  Scalar c{0};    ///< c/Izz4: joint-4 disbalance (pendulum stiffness)              [1/s²]
  Scalar mu4{0};  ///< μ4/Izz4: joint-4 friction                                   [1/s]
  Scalar mu1{0};  ///< μ1: joint-1 friction                                        [1/s]
  Scalar mu2{0};  ///< μ2: joint-2 friction                                        [1/s]
  std::array<Scalar, 2> e_tilt{};  ///< l2 f10/den1, l2 f20/den1: tilt effectiveness; B(θ̈1, α)
                                   ///< = [+e1, −e2]                           [rad/s² per rad]
  Scalar b2{0};  ///< l2/den2: thrust effectiveness in θ2; B(θ̈2, f) = [b2, b2]   [1/(N s²)]
  std::array<Scalar, 2> L{};  ///< L1/Izz4, L2/Izz4: thrust torque on θ4; B(θ̈4, f) = [L1, −L2]
                              ///<                                               [1/(N s²)]
  /// Tilt servos 1 and 2: second order, α̈ = ωn² (α_cmd − α) − 2ζωn α̇ (eq 8.13), the library's
  /// one servo model (built from the printed ωn², 2ζωn by `ServoModel::from_polynomial`).
  std::array<ServoModel<Scalar>, 2> servo{};
  std::array<Scalar, 2> motor_pole{};  ///< motor lags p (eqs 6.4, 6.5): ḟ = p (f_cmd − f) [1/s]
  Scalar f_hover{0};    ///< trim thrust of each motor (ch. IV: 1.7 N)                 [N]
  Scalar alpha_min{0};  ///< tilt mechanism excursion, lower (eq 8.34)                 [rad]
  Scalar alpha_max{0};  ///< tilt mechanism excursion, upper (eq 8.34: 20°)            [rad]
  std::array<Scalar, 2> f_min{};  ///< thrust at the 1000 µs pulse (fits 6.2, 6.3)     [N]
  std::array<Scalar, 2> f_max{};  ///< thrust at the 1700 µs pulse (fits 6.2, 6.3)     [N]
};

/// One element of the bench (Table 4.1): mass and principal inertias about its own CG.
struct BenchComponent {
  const char* name;      ///< Fig 4.2 numbering
  double mass;           ///< [kg]
  double Ixx, Iyy, Izz;  ///< [kg m²]; 0 for the elements modelled as point masses (4, 6)
};

/// Table 4.1 as printed (CAD estimates). The lengths l2, l3, l6 of Fig 4.2 that den1 and den2
/// also need are not printed, so these do not determine Table 6.1's calculated column on
/// their own; they are kept as the record of the mechanism (and for a future Lagrange model).
inline constexpr std::array<BenchComponent, 6> kTable41 = {{
    {"1", 0.3662, 0.003, 0.003, 1.1250e-07},
    {"2", 0.7413, 1.1250e-07, 0.0226, 0.0226},
    {"3", 0.115, 3.145e-07, 1.4341e-04, 1.4341e-04},
    {"4 (point mass)", 0.090, 0, 0, 0},
    {"5 (counter-weight)", 0.834, 0.0016, 0.0016, 0.0186},
    {"6 (point mass)", 1.7, 0, 0, 0},
}};

namespace detail {

// What Table 6.1 does not distinguish: the actuators, the trim and the mechanism's limits.
template <class Scalar>
void set_bench_actuators(BenchParameters<Scalar>& p) {
  // Eq 8.13 prints each servo as s² + 2ζωn s + ωn².
  p.servo = {ServoModel<Scalar>::from_polynomial(Scalar(28.695), Scalar(8.145)),
             ServoModel<Scalar>::from_polynomial(Scalar(28.228), Scalar(8.033))};
  p.motor_pole = {Scalar(9.072), Scalar(8.895)};
  p.f_hover = Scalar(1.7);
  p.alpha_min = Scalar(0);
  p.alpha_max = Scalar(0.3491);
  // The fits 6.2/6.3 at 30 % and 51 % of the 3333 µs ESC period (1000 and 1700 µs).
  p.f_min = {Scalar(0.000459 * 30 * 30 + 0.036316 * 30 - 0.944062),
             Scalar(0.000797 * 30 * 30 + 0.00904 * 30 - 0.285380)};
  p.f_max = {Scalar(0.000459 * 51 * 51 + 0.036316 * 51 - 0.944062),
             Scalar(0.000797 * 51 * 51 + 0.00904 * 51 - 0.285380)};
}

}  // namespace detail

/// Table 6.1, "identified" column, with the friction and disbalance entries of joint 4
/// swapped back (c/Izz4 = 37.0321, μ4/Izz4 = 2.6471: the only reading that gives the printed
/// open-loop poles 0.967 ± 0.115i). μ2 = 0.22: Table 6.1 prints 0.2219; 0.22 is what
/// reproduces the printed altitude gains of §8.5.2 (0.2219 misses by 9.2e-4).
template <class Scalar = double>
BenchParameters<Scalar> identified_parameters() {
  BenchParameters<Scalar> p;
  p.a41 = Scalar(11.009);
  p.a42 = Scalar(0);
  p.c = Scalar(37.0321);
  p.mu4 = Scalar(2.6471);
  p.mu1 = Scalar(0.862);
  p.mu2 = Scalar(0.22);
  p.e_tilt = {Scalar(3.7782), Scalar(4.9787)};
  p.b2 = Scalar(0.8918);
  p.L = {Scalar(12.0321), Scalar(12.0321)};
  detail::set_bench_actuators(p);
  return p;
}

/// Table 6.1, "calculated" column (from the CAD model of Table 4.1): no friction, equal tilt
/// effectiveness. Its disbalance c/Izz4 = 2.4492 (the table's swap concerns the identified
/// column only: friction cannot be calculated, so the calculated friction is 0).
template <class Scalar = double>
BenchParameters<Scalar> calculated_parameters() {
  BenchParameters<Scalar> p;
  p.a41 = Scalar(13.3862);
  p.a42 = Scalar(0);
  p.c = Scalar(2.4492);
  p.mu4 = Scalar(0);
  p.mu1 = Scalar(0);
  p.mu2 = Scalar(0);
  p.e_tilt = {Scalar(2.5543), Scalar(2.5543)};
  p.b2 = Scalar(0.7626);
  p.L = {Scalar(17.3077), Scalar(17.3077)};
  detail::set_bench_actuators(p);
  return p;
}

/// The mixed set behind the printed LQT gains of §7.3.3 (the text says "calculated"; the gains
/// reproduce only with this mix, see reference thesis-gains §2): identified joint-4 row
/// (37.0321, 2.6471, 12.0321), calculated θ2 effectiveness 0.7626, no friction, and the
/// calculated tilt effectiveness 2.5543 also as the θ4 → θ̈1 coupling.
template <class Scalar = double>
BenchParameters<Scalar> lqt_design_parameters() {
  BenchParameters<Scalar> p = identified_parameters<Scalar>();
  p.a41 = Scalar(2.5543);
  p.mu1 = Scalar(0);
  p.mu2 = Scalar(0);
  p.e_tilt = {Scalar(2.5543), Scalar(2.5543)};
  p.b2 = Scalar(0.7626);
  return p;
}

/// The same set with servos `speed` times faster: ωn ← s ωn, ζ kept (so ωn² scales by s²
/// and 2ζωn by s). For "what if the servo were faster/slower" studies.
template <class Scalar>
BenchParameters<Scalar> with_servo_speed(BenchParameters<Scalar> p, Scalar speed) {
  for (auto& s : p.servo) s.omega_n *= speed;
  return p;
}

/// Static ESC fit of motor i (0 or 1), second order (eqs 6.2, 6.3): thrust [N] of the pulse
/// in % of the 3333 µs ESC period, valid on the identified 1000–1700 µs (30–51 %).
template <class Scalar = double>
Result<PwmMap<Scalar>> esc_fit(int motor) {
  if (motor == 0)
    return make_pwm_map(Scalar(0.000459), Scalar(0.036316), Scalar(-0.944062), Scalar(30),
                        Scalar(51));
  if (motor == 1)
    return make_pwm_map(Scalar(0.000797), Scalar(0.00904), Scalar(-0.285380), Scalar(30),
                        Scalar(51));
  return Result<PwmMap<Scalar>>::failure(Status::InvalidArgument, "esc_fit: motor must be 0 or 1");
}

/// Static tilt fit of mechanism i (0 or 1), second order (eqs 6.7, 6.8): tilt angle of the
/// servo pulse in ms, valid on the tested 1.65–2.35 ms. The thesis does not state the angle's
/// unit; the map returns the printed polynomial's value as is (see docs/bench.md).
template <class Scalar = double>
Result<PwmMap<Scalar>> servo_fit(int tilt) {
  if (tilt == 0)
    return make_pwm_map(Scalar(1.0501), Scalar(-13.1415), Scalar(18.1260), Scalar(1.65),
                        Scalar(2.35));
  if (tilt == 1)
    return make_pwm_map(Scalar(1.8493), Scalar(-13.1415), Scalar(10.0463), Scalar(1.65),
                        Scalar(2.35));
  return Result<PwmMap<Scalar>>::failure(Status::InvalidArgument, "servo_fit: tilt must be 0 or 1");
}

}  // namespace tiltctl::bench
