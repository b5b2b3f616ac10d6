#pragma once

/// \file
/// The example vehicles, built from geometry (docs/model.md §3 table): the thesis tilt-rotor
/// bi-copter, the Ryll 2012 lateral-tilt quad, a dual-axis tilt quad, a tri-copter with a
/// tilting tail, a fixed hexa, a fixed quad-X, a fixed-tilt (canted) hexa, the FAST-Hex (one
/// actuator tilts all six rotors), and a fixed and a tilting flat octocopter. Design time; each
/// returns a validated `Vehicle`.

#include <array>
#include <limits>

#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/detail/rotation.hpp"
#include "tiltctl/dynamics/rotor.hpp"
#include "tiltctl/dynamics/tilt_joint.hpp"
#include "tiltctl/dynamics/vehicle.hpp"

namespace tiltctl {

/// Parameters shared by the example builders (SI, body FLU). Rotor i sits at azimuth γ_i,
/// arm length `arm_length`, height `z` above the CG (thesis form, eqs 3.1–3.8).
template <class Scalar = double>
struct ExampleVehicleParams {
  Scalar mass = Scalar(1.5);  ///< [kg]
  Vector<Scalar, 3> inertia_diag{Scalar(0.03), Scalar(0.03), Scalar(0.05)};  ///< [kg m^2]
  Scalar arm_length = Scalar(0.25);  ///< [m] L_i
  Scalar z = Scalar(0);              ///< [m] z_i, rotor height above the CG
  RotorCoefficients<Scalar> coefficients{};  ///< same for every rotor
  Scalar tilt_limit = Scalar(0.6);  ///< [rad] |q| <= tilt_limit (the bi-copter: 0 <= q <= limit)
  Scalar tilt_rate_limit = std::numeric_limits<Scalar>::infinity();  ///< [rad/s]
  ServoModel<Scalar> servo{};  ///< servo model of every tilt joint
  Scalar gravity = Scalar(9.81);  ///< [m/s^2]
};

/// Thesis bi-copter defaults: second-order servo of eq 8.13 (ω_n = 5.36 rad/s, ζ = 0.760),
/// motor pole −9.07 rad/s (τ = 1/9.07 s, §6), tilt range 0–35° (docs/model.md §3). The mass,
/// inertia and arm length are illustrative, not the bench's identified values.
template <class Scalar = double>
ExampleVehicleParams<Scalar> thesis_bicopter_params() {
  ExampleVehicleParams<Scalar> p;
  p.mass = Scalar(1.0);
  p.inertia_diag = Vector<Scalar, 3>(Scalar(0.02), Scalar(0.01), Scalar(0.02));
  p.arm_length = Scalar(0.25);
  p.coefficients.tau_up = p.coefficients.tau_down = Scalar(1) / Scalar(9.07);
  p.tilt_limit = detail::deg(Scalar(35));
  p.servo = ServoModel<Scalar>::second_order(Scalar(5.36), Scalar(0.760));
  return p;
}

namespace detail {

/// Rotors in the thesis form at azimuths `gamma`, with spin directions `sigma`.
template <class Scalar, std::size_t N>
Result<std::array<RotorSpec<Scalar>, N>> example_arm_rotors(
    const std::array<Scalar, N>& gamma, const std::array<int, N>& sigma,
    const ExampleVehicleParams<Scalar>& p) {
  std::array<RotorSpec<Scalar>, N> rotors{};
  for (std::size_t i = 0; i < rotors.size(); ++i) {
    auto r = rotor_from_arm(gamma[i], p.arm_length, p.z, sigma[i], p.coefficients);
    if (!r.ok()) return forward_failure<std::array<RotorSpec<Scalar>, N>>(r);
    rotors[i] = r.value();
  }
  return rotors;
}

/// N rotors on a flat ring: γ_k = π/N + k 2π/N (quad-X, hexa, X8), σ alternating +1, −1, ...
template <class Scalar, std::size_t N>
Result<std::array<RotorSpec<Scalar>, N>> example_ring_rotors(const ExampleVehicleParams<Scalar>& p) {
  const Scalar pi = detail::pi<Scalar>();
  std::array<Scalar, N> gamma{};
  std::array<int, N> sigma{};
  for (std::size_t k = 0; k < N; ++k) {
    gamma[k] = pi / Scalar(N) + static_cast<Scalar>(k) * (Scalar(2) * pi) / Scalar(N);
    sigma[k] = k % 2 == 0 ? 1 : -1;
  }
  return example_arm_rotors<Scalar, N>(gamma, sigma, p);
}

template <class Scalar>
TiltJoint<Scalar> example_joint(const Vector<Scalar, 3>& axis, Scalar lo, Scalar hi,
                                const ExampleVehicleParams<Scalar>& p) {
  return TiltJoint<Scalar>::about(axis, lo, hi, p.tilt_rate_limit, p.servo);
}

template <class Scalar, std::size_t N>
Result<Vehicle<Scalar, static_cast<int>(N)>> example_vehicle(
    const char* name, const Result<std::array<RotorSpec<Scalar>, N>>& rotors,
    const ExampleVehicleParams<Scalar>& p) {
  using Out = Vehicle<Scalar, static_cast<int>(N)>;
  if (!rotors.ok()) return relabel_failure<Out>(rotors, "rotor_from_arm", name);
  auto v = make_vehicle<Scalar, N>(p.mass, Matrix<Scalar, 3, 3>(p.inertia_diag.asDiagonal()),
                                   rotors.value(), p.gravity);
  if (!v.ok()) return relabel_failure<Out>(v, "make_vehicle", name);
  return v;
}

}  // namespace detail

/// Thesis tilt-rotor bi-copter (TRBC): γ = 90°, 270°, σ = +1, −1, one joint per rotor about the
/// mount y axis (α, longitudinal tilt: the thrust tilts along the arm), 0 <= α <= tilt_limit.
template <class Scalar = double>
Result<Vehicle<Scalar, 2>> make_thesis_bicopter(
    const ExampleVehicleParams<Scalar>& p = thesis_bicopter_params<Scalar>()) {
  const Scalar pi = detail::pi<Scalar>();
  auto rotors = detail::example_arm_rotors<Scalar, 2>({pi / 2, Scalar(3) * pi / 2}, {1, -1}, p);
  if (rotors.ok()) {
    for (auto& r : rotors.value()) {
      add_tilt_joint(r, detail::example_joint(Vector<Scalar, 3>::UnitY().eval(), Scalar(0),
                                              p.tilt_limit, p));
    }
  }
  return detail::example_vehicle<Scalar, 2>("make_thesis_bicopter", rotors, p);
}

/// Arm layouts of a quad.
enum class QuadLayout : std::uint8_t {
  Plus,  ///< γ_i = (i − 1) · 90°
  X,     ///< γ_i = π (2i − 1) / 4 (thesis form)
};

/// Ryll 2012 lateral-tilt quad: each rotor tilts about its arm (mount x, angle β),
/// |β| <= tilt_limit, σ alternating +1, −1, +1, −1. Fully actuated (rank 6).
template <class Scalar = double>
Result<Vehicle<Scalar, 4>> make_ryll_quad(const ExampleVehicleParams<Scalar>& p = {},
                                          QuadLayout layout = QuadLayout::Plus) {
  const Scalar pi = detail::pi<Scalar>();
  std::array<Scalar, 4> gamma{};
  for (std::size_t i = 0; i < 4; ++i) {
    const Scalar k = static_cast<Scalar>(i);
    gamma[i] = layout == QuadLayout::Plus ? k * pi / 2 : (Scalar(2) * k + Scalar(1)) * pi / 4;
  }
  auto rotors = detail::example_arm_rotors<Scalar, 4>(gamma, {1, -1, 1, -1}, p);
  if (rotors.ok()) {
    for (auto& r : rotors.value()) {
      add_tilt_joint(r, detail::example_joint(Vector<Scalar, 3>::UnitX().eval(), -p.tilt_limit,
                                              p.tilt_limit, p));
    }
  }
  return detail::example_vehicle<Scalar, 4>("make_ryll_quad", rotors, p);
}

/// Dual-axis tilt quad (X layout): per rotor a joint about the mount y axis (α) followed by one
/// about the tilted x axis (β), R_i = Rz(γ_i) Ry(α_i) Rx(β_i) (the thesis order, eq 3.7).
template <class Scalar = double>
Result<Vehicle<Scalar, 4>> make_dual_axis_quad(const ExampleVehicleParams<Scalar>& p = {}) {
  const Scalar pi = detail::pi<Scalar>();
  auto rotors = detail::example_arm_rotors<Scalar, 4>(
      {pi / 4, Scalar(3) * pi / 4, Scalar(5) * pi / 4, Scalar(7) * pi / 4}, {1, -1, 1, -1}, p);
  if (rotors.ok()) {
    for (auto& r : rotors.value()) {
      add_tilt_joint(r, detail::example_joint(Vector<Scalar, 3>::UnitY().eval(), -p.tilt_limit,
                                              p.tilt_limit, p));
      add_tilt_joint(r, detail::example_joint(Vector<Scalar, 3>::UnitX().eval(), -p.tilt_limit,
                                              p.tilt_limit, p));
    }
  }
  return detail::example_vehicle<Scalar, 4>("make_dual_axis_quad", rotors, p);
}

/// Tri-copter with a tilting tail: γ = 60°, 180° (tail), 300°, σ = +1, +1, −1; the tail tilts
/// about its arm (mount x, β_2), |β_2| <= tilt_limit. Its hover trim needs a roll angle.
template <class Scalar = double>
Result<Vehicle<Scalar, 3>> make_tail_tilt_tricopter(const ExampleVehicleParams<Scalar>& p = {}) {
  const Scalar pi = detail::pi<Scalar>();
  auto rotors = detail::example_arm_rotors<Scalar, 3>({pi / 3, pi, Scalar(5) * pi / 3},
                                                      {1, 1, -1}, p);
  if (rotors.ok()) {
    add_tilt_joint(rotors.value()[1],
                   detail::example_joint(Vector<Scalar, 3>::UnitX().eval(), -p.tilt_limit,
                                         p.tilt_limit, p));
  }
  return detail::example_vehicle<Scalar, 3>("make_tail_tilt_tricopter", rotors, p);
}

/// Fixed hexa: γ = 30° + k·60°, σ alternating +1, −1, ..., no tilt joints (rank 4).
template <class Scalar = double>
Result<Vehicle<Scalar, 6>> make_fixed_hexa(const ExampleVehicleParams<Scalar>& p = {}) {
  auto rotors = detail::example_ring_rotors<Scalar, 6>(p);
  return detail::example_vehicle<Scalar, 6>("make_fixed_hexa", rotors, p);
}

/// Fixed quad-X: γ = 45° + k·90°, σ alternating +1, −1, +1, −1, no tilt joints (rank 4: it
/// must tilt its body to accelerate sideways).
template <class Scalar = double>
Result<Vehicle<Scalar, 4>> make_quad_x(const ExampleVehicleParams<Scalar>& p = {}) {
  auto rotors = detail::example_ring_rotors<Scalar, 4>(p);
  return detail::example_vehicle<Scalar, 4>("make_quad_x", rotors, p);
}

/// Fixed-tilt (canted) hexa: the rotors of `make_fixed_hexa` with their thrust axes turned about
/// their arms by +cant, −cant, +cant, ... (R_mount · Rx(±cant)), no tilt joints. The alternating
/// cant adds lateral force without a net moment: fully actuated (rank 6) for 0 < cant < 90°,
/// so it hovers in place at a tilted attitude (Rajappa et al. 2015's layout). With the default
/// 30° it holds roll up to about 18° in place: beyond that a rotor would need negative thrust.
template <class Scalar = double>
Result<Vehicle<Scalar, 6>> make_canted_hexa(const ExampleVehicleParams<Scalar>& p = {},
                                            Scalar cant = detail::deg(Scalar(30))) {
  auto rotors = detail::example_ring_rotors<Scalar, 6>(p);
  if (rotors.ok()) {
    for (std::size_t i = 0; i < 6; ++i) {
      auto& r = rotors.value()[i];
      const Scalar c = i % 2 == 0 ? cant : -cant;
      r.R_mount = r.R_mount * detail::axis_rotation(Vector<Scalar, 3>::UnitX().eval(), c);
    }
  }
  return detail::example_vehicle<Scalar, 6>("make_canted_hexa", rotors, p);
}

/// FAST-Hex (Ryll et al., "FAST-Hex — a morphing hexarotor", ICRA 2017): the fixed hexa's
/// layout, each rotor tilting about its arm (mount x), all six joints driven by one shared
/// actuator (index 0) with alternating coupling sign, q_i = (-1)^i s (gain +1, -1, ...), so
/// the rotors tilt alternately inwards and outwards and the vehicle morphs from under-actuated
/// (s = 0) to fully actuated (s != 0). |q_i| <= tilt_limit.
template <class Scalar = double>
Result<Vehicle<Scalar, 6>> make_fast_hex(const ExampleVehicleParams<Scalar>& p = {}) {
  auto rotors = detail::example_ring_rotors<Scalar, 6>(p);
  if (rotors.ok()) {
    for (std::size_t i = 0; i < 6; ++i) {
      TiltJoint<Scalar> j = detail::example_joint(Vector<Scalar, 3>::UnitX().eval(), -p.tilt_limit,
                                                  p.tilt_limit, p);
      j.actuator = 0;
      j.gain = i % 2 == 0 ? Scalar(1) : Scalar(-1);
      add_tilt_joint(rotors.value()[i], j);
    }
  }
  return detail::example_vehicle<Scalar, 6>("make_fast_hex", rotors, p);
}

/// Fixed octocopter, flat X8 (all rotors in one plane): γ = 22.5° + k·45°, σ alternating
/// +1, −1, ..., no tilt joints (rank 4: roll, pitch, yaw, collective).
template <class Scalar = double>
Result<Vehicle<Scalar, 8>> make_fixed_octo(const ExampleVehicleParams<Scalar>& p = {}) {
  auto rotors = detail::example_ring_rotors<Scalar, 8>(p);
  return detail::example_vehicle<Scalar, 8>("make_fixed_octo", rotors, p);
}

/// Tilting octocopter: the flat X8 of `make_fixed_octo` with each rotor tilting about its arm
/// (mount x, angle β_i, the Ryll quad's joint), |β_i| <= tilt_limit. Tilting sends each thrust
/// partly along its rotor's tangent, which adds lateral force and yaw: fully actuated (rank 6).
template <class Scalar = double>
Result<Vehicle<Scalar, 8>> make_tilt_octo(const ExampleVehicleParams<Scalar>& p = {}) {
  auto rotors = detail::example_ring_rotors<Scalar, 8>(p);
  if (rotors.ok()) {
    for (auto& r : rotors.value()) {
      add_tilt_joint(r, detail::example_joint(Vector<Scalar, 3>::UnitX().eval(), -p.tilt_limit,
                                              p.tilt_limit, p));
    }
  }
  return detail::example_vehicle<Scalar, 8>("make_tilt_octo", rotors, p);
}

}  // namespace tiltctl
