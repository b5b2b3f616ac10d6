#pragma once

/// \file
/// Vehicle files (TOML; every key in docs/dynamics.md "Vehicle files"):
/// read into a `VehicleDescription` (any number of rotors), turned into a validated
/// `Vehicle<Scalar, Nr>` by `to_vehicle<Nr>` or `visit_vehicle`, and written back by
/// `format_vehicle` (round trips are exact up to the normalisation of axes).
///
/// ```toml
/// [vehicle]
/// name = "quad"                                 # optional, one line of printable UTF-8
/// mass = 1.5                                    # kg, 1e-3..1e4 (required)
/// inertia = [[0.03,0,0],[0,0.03,0],[0,0,0.05]]  # kg m^2 about the CG (required)
/// frame = "flu"                                 # or "frd": how the vectors below are written
/// [[rotor]]
/// position = [0.25, 0.0, 0.0]                   # m, CG to rotor (required)
/// spin = 1                                      # +1 / -1 (required)
/// kf = 1.0e-5                                   # N s^2, > 0 (required)
/// km = 1.6e-7                                   # N m s^2, > 0 (required)
///   [[rotor.tilt]]
///   axis = [1.0, 0.0, 0.0]                      # mount frame (required)
///   min = -0.6                                  # rad (required)
///   max = 0.6                                   # rad (required), -pi <= min < max <= pi
/// ```
///
/// Files are untrusted: `read_vehicle_file` reads only regular files of at most
/// `kVehicleFileLimit` (1 MiB); `vehicle.name` follows the rule of detail/display_text.hpp
/// (it reaches terminals and plot titles); and physically meaningless values are refused with
/// the range in the message, by the model's own checks (dynamics/vehicle.hpp: mass, gravity,
/// inertia symmetric positive definite and meeting the triangle inequality, rotors distinct and
/// within 100 m, kf, km > 0, tilt limits) reported at the key.
///
/// Every error is one line naming the file, the line, the column and the dotted key (rotors
/// and tilt joints numbered from 1 in file order), and says what to fix:
/// ```
/// quad.toml:3:8: key "vehicle.mass": mass = 1e-300 kg is outside [0.001, 10000] kg
/// quad.toml:14:1: key "rotor[2].kf": missing; give a number (required)
/// quad.toml:9:1: key "rotor[1].tilt[1].maxx": unknown key; the keys allowed here are ...
/// quad.toml:5:11: TOML syntax error: expected '=' ...
/// ```
/// Requires toml++ (CMake target `tiltctl::vehicle_io`); not part of `tiltctl.hpp`.
/// Design-time code: allocates, never throws, never prints.

#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>

#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/dynamics/frames.hpp"
#include "tiltctl/dynamics/rotor.hpp"
#include "tiltctl/dynamics/tilt_joint.hpp"
#include "tiltctl/dynamics/vehicle.hpp"
#include "tiltctl/io/detail/display_text.hpp"
#include "tiltctl/io/detail/quoted_string.hpp"
#include "tiltctl/io/detail/text_reader.hpp"
#include "tiltctl/io/detail/toml_reader.hpp"

namespace tiltctl::io {

/// How a vehicle file writes its body vectors and inertia (key `vehicle.frame`).
enum class VehicleFrame : std::uint8_t {
  Flu,  ///< x forward, y left, z up (tiltctl's own body frame)
  Frd,  ///< x forward, y right, z down (PX4, ArduPilot); converted by S = diag(1, -1, -1)
};

/// "flu" or "frd", as written in files.
inline const char* to_string(VehicleFrame frame) noexcept {
  return frame == VehicleFrame::Frd ? "frd" : "flu";
}

/// A vehicle as a file describes it, with the rotor count known only at run time. All fields
/// are in tiltctl's body frame (FLU), whatever `frame` the file used.
template <class Scalar = double>
struct VehicleDescription {
  std::string name;                                            ///< `vehicle.name` ("" if none)
  Scalar mass = Scalar(1);                                     ///< [kg]
  Matrix<Scalar, 3, 3> J = Matrix<Scalar, 3, 3>::Identity();   ///< [kg m^2] about the CG, FLU
  Scalar gravity = Scalar(9.81);                               ///< [m/s^2]
  VehicleFrame frame = VehicleFrame::Flu;                      ///< frame the file was written in
  std::vector<RotorSpec<Scalar>> rotors;                       ///< in file order, FLU

  /// Total number of tilt joints (the length of `--tilt` and of the hover "tilt" list).
  int num_tilt_joints() const noexcept {
    int n = 0;
    for (const auto& r : rotors) n += r.num_joints;
    return n;
  }
};

/// Parses vehicle-file text. `source` names the text in messages (usually its path).
/// \return the description (validated as `make_vehicle` would), or `InvalidArgument` with
///         one located line (see the file comment). Design time.
template <class Scalar = double>
Result<VehicleDescription<Scalar>> parse_vehicle(std::string_view text,
                                                 const std::string& source = "vehicle.toml");

/// Reads and parses the vehicle file at `path` (messages start with `path`).
template <class Scalar = double>
Result<VehicleDescription<Scalar>> read_vehicle_file(const std::string& path);

/// The `Vehicle<Scalar, Nr>` of a description with exactly Nr rotors (through `make_vehicle`).
template <int Nr, class Scalar>
Result<Vehicle<Scalar, Nr>> to_vehicle(const VehicleDescription<Scalar>& description);

/// Reads the file at `path` into a `Vehicle<Scalar, Nr>`; fails when it has another count.
template <int Nr, class Scalar = double>
Result<Vehicle<Scalar, Nr>> read_vehicle(const std::string& path);

/// Calls `f(const Vehicle<Scalar, n>&)` with n = the description's rotor count, for
/// 1 <= n <= MaxNr (each n instantiates f once), and returns what f returns.
/// \return f's value, or a failure when n > MaxNr or the vehicle does not validate.
template <int MaxNr = 8, class Scalar, class F>
auto visit_vehicle(const VehicleDescription<Scalar>& description, F&& f)
    -> Result<decltype(f(std::declval<const Vehicle<Scalar, 1>&>()))>;

/// The description of a vehicle (frame FLU), e.g. to write it with `format_vehicle`.
template <class Scalar, int Nr>
VehicleDescription<Scalar> describe_vehicle(const Vehicle<Scalar, Nr>& vehicle,
                                            std::string name = {});

/// The vehicle file of a description, with its vectors and inertia written in `frame`.
/// Optional keys are written only when they differ from their defaults; numbers use the
/// shortest form that reads back to the same value.
template <class Scalar>
std::string format_vehicle(const VehicleDescription<Scalar>& description,
                           VehicleFrame frame = VehicleFrame::Flu);

// ---------------------------------------------------------------------------------------------

namespace detail {

/// Defaults of the optional rotor keys (RotorCoefficients; rotor_inertia 0; docs/dynamics.md).
template <class Scalar>
RotorCoefficients<Scalar> file_rotor_defaults() {
  RotorCoefficients<Scalar> c;
  c.I_rotor = Scalar(0);
  return c;
}

template <class Scalar>
Vector<Scalar, 3> vec3(const Scalar (&v)[3]) {
  return Vector<Scalar, 3>(v[0], v[1], v[2]);
}

/// The [vehicle] table: name, mass, inertia, frame, gravity.
template <class Scalar>
bool read_vehicle_table(TomlFieldReader& rd, const toml::table& t, VehicleDescription<Scalar>& out) {
  const std::string p = "vehicle";
  if (!rd.only_keys(t, p, {"name", "mass", "inertia", "frame", "gravity"})) return false;
  if (!rd.string(t, "name", p, out.name, false)) return false;
  // The name reaches terminals and gnuplot titles: the rule of detail/display_text.hpp.
  const std::string name_problem = display_text_problem(out.name);
  if (!name_problem.empty()) return rd.fail(t.get("name")->source(), "vehicle.name", name_problem);
  if (!rd.number(t, "mass", p, out.mass, true)) return false;
  // The model's own checks (dynamics/vehicle.hpp), reported at the key.
  const std::string mass_problem =
      tiltctl::detail::check_vehicle_mass(static_cast<double>(out.mass));
  if (!mass_problem.empty()) return rd.fail(t.get("mass")->source(), "vehicle.mass", mass_problem);
  const toml::node* in = t.get("inertia");
  if (in == nullptr) return rd.fail(t.source(), "vehicle.inertia", "missing; give the 3x3 inertia "
                                    "[kg m^2] about the CG, or its diagonal [Ixx, Iyy, Izz] (required)");
  const toml::array* ia = in->as_array();
  Matrix<Scalar, 3, 3> J = Matrix<Scalar, 3, 3>::Zero();
  if (ia != nullptr && ia->size() == 3 && (*ia)[0].is_array()) {
    for (std::size_t i = 0; i < 3; ++i) {
      Scalar row[3] = {};
      if (!rd.numbers_node((*ia)[i], "vehicle.inertia[" + std::to_string(i + 1) + "]", row)) {
        return false;
      }
      for (int j = 0; j < 3; ++j) J(static_cast<Eigen::Index>(i), j) = row[j];
    }
  } else if (ia != nullptr && ia->size() == 3) {
    Scalar d[3] = {};
    if (!rd.numbers_node(*in, "vehicle.inertia", d)) return false;
    J.diagonal() = vec3(d);
  } else {
    return rd.fail(in->source(), "vehicle.inertia",
                   std::string("expected a 3x3 array [[Ixx,Ixy,Ixz],[Ixy,Iyy,Iyz],[Ixz,Iyz,Izz]] "
                               "or the diagonal [Ixx, Iyy, Izz], found ") +
                       (ia == nullptr ? std::string(toml_kind(*in))
                                      : std::to_string(ia->size()) + " entries"));
  }
  const std::string inertia_problem = tiltctl::detail::check_vehicle_inertia(J);
  if (!inertia_problem.empty()) return rd.fail(in->source(), "vehicle.inertia", inertia_problem);
  // make_vehicle factors J in Scalar: a description that reads must build (float included).
  const Matrix<Scalar, 3, 3> Js = Scalar(0.5) * (J + J.transpose());
  if (Eigen::LLT<Matrix<Scalar, 3, 3>>(Js).info() != Eigen::Success) {
    return rd.fail(in->source(), "vehicle.inertia",
                   std::string("is not positive definite in ") + scalar_name<Scalar>() +
                       "; give the 3x3 inertia about the CG [kg m^2]");
  }
  std::string frame = "flu";
  if (!rd.string(t, "frame", p, frame, false)) return false;
  if (frame == "frd") {
    out.frame = VehicleFrame::Frd;
  } else if (frame == "flu") {
    out.frame = VehicleFrame::Flu;
  } else {
    return rd.fail(t.get("frame")->source(), "vehicle.frame",
                   "must be \"flu\" (x forward, y left, z up) or \"frd\" (x forward, y right, "
                   "z down), found " + quote(frame));
  }
  if (out.frame == VehicleFrame::Frd) {
    const Matrix<Scalar, 3, 3> S = flu_from_frd_matrix<Scalar>();
    J = S * J * S;
  }
  out.J = J;
  if (!rd.number(t, "gravity", p, out.gravity, false)) return false;
  const std::string gravity_problem =
      tiltctl::detail::check_vehicle_gravity(static_cast<double>(out.gravity));
  if (!gravity_problem.empty()) {
    return rd.fail(t.get("gravity")->source(), "vehicle.gravity", gravity_problem);
  }
  return true;
}

/// A positive (strict) or non-negative number key that is present; fails at its value.
template <class Scalar>
bool check_sign(TomlFieldReader& rd, const toml::table& t, std::string_view name,
                const std::string& p, Scalar v, bool strict, const char* unit) {
  const toml::node* n = t.get(name);
  if (n == nullptr) return true;
  if (strict ? v > Scalar(0) : v >= Scalar(0)) return true;
  return rd.fail(n->source(), TomlFieldReader::join(p, name),
                 tiltctl::detail::format("value %g must be %s 0 [%s]", static_cast<double>(v),
                                         strict ? ">" : ">=", unit));
}

/// One [[rotor.tilt]] table.
template <class Scalar>
bool read_tilt_table(TomlFieldReader& rd, const toml::table& t, const std::string& p,
                     TiltJoint<Scalar>& joint) {
  if (!rd.only_keys(t, p, {"axis", "min", "max", "rate_limit", "servo", "servo_tau",
                           "servo_omega_n", "servo_zeta", "pivot_offset", "actuator", "gain",
                           "bias"})) {
    return false;
  }
  Scalar axis[3] = {};
  if (!rd.numbers(t, "axis", p, axis, true)) return false;
  if (!(vec3(axis).norm() > Scalar(1e-9))) {
    return rd.fail(t.get("axis")->source(), p + ".axis",
                   "has zero length; give the joint axis in the rotor's mount frame (z: thrust "
                   "axis, x: arm)");
  }
  joint.axis = vec3(axis).normalized();
  if (!rd.number(t, "min", p, joint.q_min, true) || !rd.number(t, "max", p, joint.q_max, true)) {
    return false;
  }
  if (joint.q_min > joint.q_max) {
    return rd.fail(t.get("min")->source(), p + ".min",
                   tiltctl::detail::format("min = %g > max = %g [rad]; swap them",
                                           static_cast<double>(joint.q_min),
                                           static_cast<double>(joint.q_max)));
  }
  const double lo = static_cast<double>(joint.q_min), hi = static_cast<double>(joint.q_max);
  if (!(lo < hi) || lo < -kTiltLimitMax || hi > kTiltLimitMax) {
    const bool at_max = lo < hi && lo >= -kTiltLimitMax;
    return rd.fail(t.get(at_max ? "max" : "min")->source(), p + (at_max ? ".max" : ".min"),
                   tiltctl::detail::format("limits [%g, %g] rad must satisfy -pi <= min < max "
                                           "<= pi (-3.14159 to 3.14159)",
                                           lo, hi));
  }
  if (!rd.number(t, "rate_limit", p, joint.qdot_max, false) ||
      !check_sign(rd, t, "rate_limit", p, joint.qdot_max, true, "rad/s")) {
    return false;
  }
  std::string servo = "none";
  if (!rd.string(t, "servo", p, servo, false)) return false;
  const bool first = servo == "first_order", second = servo == "second_order";
  if (!first && !second && servo != "none") {
    return rd.fail(t.get("servo")->source(), p + ".servo",
                   "must be \"none\", \"first_order\" or \"second_order\", found " + quote(servo));
  }
  struct ServoKey {
    const char* name;
    bool used;
    const char* kind;
  };
  for (const ServoKey k : {ServoKey{"servo_tau", first, "first_order"},
                           ServoKey{"servo_omega_n", second, "second_order"},
                           ServoKey{"servo_zeta", second, "second_order"}}) {
    const toml::node* n = t.get(k.name);
    if (n != nullptr && !k.used) {
      return rd.fail(n->source(), TomlFieldReader::join(p, k.name),
                     std::string("applies only to servo = \"") + k.kind + "\" (servo is " +
                         quote(servo) + ")");
    }
  }
  if (first) {
    Scalar tau = 0;
    if (!rd.number(t, "servo_tau", p, tau, true) ||
        !check_sign(rd, t, "servo_tau", p, tau, true, "s")) {
      return false;
    }
    joint.servo = ServoModel<Scalar>::first_order(tau);
  } else if (second) {
    Scalar wn = 0, zeta = 0;
    if (!rd.number(t, "servo_omega_n", p, wn, true) ||
        !check_sign(rd, t, "servo_omega_n", p, wn, true, "rad/s") ||
        !rd.number(t, "servo_zeta", p, zeta, true) ||
        !check_sign(rd, t, "servo_zeta", p, zeta, true, "-")) {
      return false;
    }
    joint.servo = ServoModel<Scalar>::second_order(wn, zeta);
  }
  Scalar offset[3] = {};
  if (!rd.numbers(t, "pivot_offset", p, offset, false)) return false;
  joint.origin_offset = vec3(offset);
  std::int64_t actuator = -1;
  if (!rd.integer(t, "actuator", p, actuator, false)) return false;
  if (actuator < -1 || actuator > 1000000) {
    return rd.fail(t.get("actuator")->source(), p + ".actuator",
                   tiltctl::detail::format("value %lld; use -1 (own actuator) or a shared index >= 0",
                                           static_cast<long long>(actuator)));
  }
  joint.actuator = static_cast<int>(actuator);
  if (!rd.number(t, "gain", p, joint.gain, false) || !rd.number(t, "bias", p, joint.bias, false)) {
    return false;
  }
  if (joint.gain == Scalar(0)) {
    return rd.fail(t.get("gain")->source(), p + ".gain",
                   "must be non-zero (q = gain * actuator + bias)");
  }
  return true;
}

/// One [[rotor]] table (index i from 1), converted from the file's frame to FLU.
template <class Scalar>
bool read_rotor_table(TomlFieldReader& rd, const toml::table& t, int i, VehicleFrame frame,
                      RotorSpec<Scalar>& rotor) {
  using V3 = Vector<Scalar, 3>;
  const std::string p = "rotor[" + std::to_string(i) + "]";
  if (!rd.only_keys(t, p, {"position", "axis", "mount_x", "spin", "kf", "km", "rotor_inertia",
                           "omega_min", "omega_max", "motor_tau", "motor_tau_up",
                           "motor_tau_down", "tilt"})) {
    return false;
  }
  auto to_flu = [frame](const V3& v) { return frame == VehicleFrame::Frd ? flu_from_frd(v) : v; };
  Scalar pos[3] = {}, axis[3] = {}, mx[3] = {};
  if (!rd.numbers(t, "position", p, pos, true)) return false;
  const bool has_axis = t.get("axis") != nullptr;
  if (!rd.numbers(t, "axis", p, axis, false)) return false;
  if (has_axis && !(vec3(axis).norm() > Scalar(1e-9))) {
    return rd.fail(t.get("axis")->source(), p + ".axis",
                   "has zero length; give the thrust direction at zero tilt");
  }
  const V3 position = to_flu(vec3(pos));
  if (static_cast<double>(position.norm()) > kRotorDistanceMax) {
    return rd.fail(t.get("position")->source(), p + ".position",
                   tiltctl::detail::format("is %g m from the CG; at most %g m",
                                           static_cast<double>(position.norm()),
                                           kRotorDistanceMax));
  }
  const V3 a = has_axis ? to_flu(vec3(axis)) : V3::UnitZ();
  std::int64_t spin = 0;
  if (!rd.integer(t, "spin", p, spin, true)) return false;
  if (spin != 1 && spin != -1) {
    return rd.fail(t.get("spin")->source(), p + ".spin",
                   tiltctl::detail::format("value %lld; use +1 (spin vector along the thrust axis, CCW "
                                           "seen from where the thrust points) or -1",
                                           static_cast<long long>(spin)));
  }
  RotorCoefficients<Scalar> c = file_rotor_defaults<Scalar>();
  if (!rd.number(t, "kf", p, c.k_f, true) || !check_sign(rd, t, "kf", p, c.k_f, true, "N s^2") ||
      !rd.number(t, "km", p, c.k_m, true) || !check_sign(rd, t, "km", p, c.k_m, true, "N m s^2") ||
      !rd.number(t, "rotor_inertia", p, c.I_rotor, false) ||
      !check_sign(rd, t, "rotor_inertia", p, c.I_rotor, false, "kg m^2") ||
      !rd.number(t, "omega_min", p, c.omega_min, false) ||
      !check_sign(rd, t, "omega_min", p, c.omega_min, false, "rad/s") ||
      !rd.number(t, "omega_max", p, c.omega_max, false)) {
    return false;
  }
  if (!(c.omega_max > c.omega_min)) {
    const char* key = t.get("omega_max") != nullptr ? "omega_max" : "omega_min";
    return rd.fail(t.get(key)->source(), TomlFieldReader::join(p, key),
                   tiltctl::detail::format("speed limits [%g, %g] rad/s need omega_min < omega_max",
                                           static_cast<double>(c.omega_min),
                                           static_cast<double>(c.omega_max)));
  }
  Scalar tau = c.tau_up;
  if (!rd.number(t, "motor_tau", p, tau, false) ||
      !check_sign(rd, t, "motor_tau", p, tau, true, "s")) {
    return false;
  }
  c.tau_up = c.tau_down = tau;
  if (!rd.number(t, "motor_tau_up", p, c.tau_up, false) ||
      !check_sign(rd, t, "motor_tau_up", p, c.tau_up, true, "s") ||
      !rd.number(t, "motor_tau_down", p, c.tau_down, false) ||
      !check_sign(rd, t, "motor_tau_down", p, c.tau_down, true, "s")) {
    return false;
  }
  const int sigma = spin > 0 ? 1 : -1;
  const auto built = rotor_from_axis(position, a, sigma, c);
  if (!built.ok()) return rd.fail(t.source(), p, built.message());
  rotor = built.value();
  if (rd.numbers(t, "mount_x", p, mx, false) && t.get("mount_x") != nullptr) {
    const V3 z = rotor.R_mount.col(2);
    V3 x = to_flu(vec3(mx));
    x -= z * z.dot(x);
    if (!(x.norm() > Scalar(1e-9))) {
      return rd.fail(t.get("mount_x")->source(), p + ".mount_x",
                     "is parallel to the thrust axis (or zero); give the direction of the mount "
                     "x axis, e.g. along the arm");
    }
    x.normalize();
    rotor.R_mount.col(0) = x;
    rotor.R_mount.col(1) = z.cross(x);
  }
  if (!rd.ok()) return false;
  if (const toml::node* tn = t.get("tilt")) {
    const toml::array* ta = tn->as_array();
    if (ta == nullptr || !ta->is_array_of_tables()) {
      return rd.fail(tn->source(), p + ".tilt",
                     std::string("expected [[rotor.tilt]] tables (0, 1 or 2 per rotor), found ") +
                         toml_kind(*tn));
    }
    for (std::size_t j = 0; j < ta->size(); ++j) {
      const toml::table& jt = *(*ta)[j].as_table();
      const std::string jp = p + ".tilt[" + std::to_string(j + 1) + "]";
      if (j >= 2) return rd.fail(jt.source(), jp, "a rotor has at most 2 tilt joints");
      TiltJoint<Scalar> joint;
      if (!read_tilt_table(rd, jt, jp, joint)) return false;
      add_tilt_joint(rotor, joint);
    }
  }
  // The same checks as make_vehicle, so that a description that reads always builds.
  const std::string e = tiltctl::detail::check_rotor(rotor, i);
  if (!e.empty()) return rd.fail(t.source(), p, e);
  return true;
}

/// Shortest text that reads back to the same Scalar; integers get ".0" (a TOML float).
template <class Scalar>
void append_toml_number(std::string& out, Scalar v) {
  char buf[64];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v);
  const std::string_view s(buf, static_cast<std::size_t>(r.ptr - buf));
  out += s;
  if (s.find_first_of(".eEn") == std::string_view::npos) out += ".0";
}

template <class Scalar>
void append_toml_vector(std::string& out, const Vector<Scalar, 3>& v) {
  out += '[';
  for (int i = 0; i < 3; ++i) {
    if (i > 0) out += ", ";
    append_toml_number(out, v(i));
  }
  out += ']';
}

template <class Scalar>
void append_key(std::string& out, const char* indent, const char* key, Scalar v) {
  out += indent;
  out += key;
  out += " = ";
  append_toml_number(out, v);
  out += '\n';
}


template <int N, int MaxNr, class Scalar, class F, class R>
Result<R> visit_vehicle_from(const VehicleDescription<Scalar>& d, F& f) {
  if constexpr (N > MaxNr) {
    return Result<R>::failure(
        Status::InvalidArgument,
        tiltctl::detail::format("visit_vehicle: the vehicle has %zu rotors; 1 to %d are supported",
                                d.rotors.size(), MaxNr));
  } else {
    if (d.rotors.size() != static_cast<std::size_t>(N)) {
      return visit_vehicle_from<N + 1, MaxNr, Scalar, F, R>(d, f);
    }
    const auto v = to_vehicle<N>(d);
    if (!v.ok()) return tiltctl::detail::forward_failure<R>(v);
    return Result<R>(f(v.value()));
  }
}

}  // namespace detail

// ---------------------------------------------------------------------------------------------

template <class Scalar>
Result<VehicleDescription<Scalar>> parse_vehicle(std::string_view text, const std::string& source) {
  using Out = VehicleDescription<Scalar>;
  auto bad = [](const std::string& m) { return Result<Out>::failure(Status::InvalidArgument, m); };
  const detail::TomlDocument doc = detail::parse_toml(text, source);
  if (!doc.error.empty()) return bad(doc.error);
  const toml::table& root = doc.root;
  detail::TomlFieldReader rd(source);
  Out out;
  if (!rd.only_keys(root, "", {"vehicle", "rotor"})) return bad(rd.error());
  const toml::node* vn = root.get("vehicle");
  if (vn == nullptr) {
    return bad(source + ":1:1: key \"vehicle\": missing; the file needs a [vehicle] table with "
               "mass and inertia");
  }
  const toml::table* vt = vn->as_table();
  if (vt == nullptr) {
    rd.fail(vn->source(), "vehicle",
            std::string("expected a [vehicle] table, found ") + detail::toml_kind(*vn));
    return bad(rd.error());
  }
  if (!detail::read_vehicle_table(rd, *vt, out)) return bad(rd.error());
  const toml::node* rn = root.get("rotor");
  const toml::array* ra = rn == nullptr ? nullptr : rn->as_array();
  if (rn != nullptr && (ra == nullptr || (!ra->empty() && !ra->is_array_of_tables()))) {
    rd.fail(rn->source(), "rotor",
            std::string("expected [[rotor]] tables (an array of tables), found ") +
                detail::toml_kind(*rn));
    return bad(rd.error());
  }
  if (ra == nullptr || ra->empty()) {
    rd.fail(vt->source(), "rotor", "no [[rotor]] tables; a vehicle needs at least one rotor");
    return bad(rd.error());
  }
  out.rotors.resize(ra->size());
  for (std::size_t i = 0; i < ra->size(); ++i) {
    if (!detail::read_rotor_table(rd, *(*ra)[i].as_table(), static_cast<int>(i) + 1, out.frame,
                                  out.rotors[i])) {
      return bad(rd.error());
    }
  }
  std::size_t second = 0;
  const std::string spacing =
      tiltctl::detail::check_rotor_spacing(out.rotors.data(), out.rotors.size(), second);
  if (!spacing.empty()) {
    const toml::table& rt = *(*ra)[second].as_table();
    const toml::node* pos = rt.get("position");
    rd.fail(pos != nullptr ? pos->source() : rt.source(),
            "rotor[" + std::to_string(second + 1) + "].position", spacing);
    return bad(rd.error());
  }
  return out;
}

template <class Scalar>
Result<VehicleDescription<Scalar>> read_vehicle_file(const std::string& path) {
  const Result<std::string> text = detail::read_text_file(path, kVehicleFileLimit);
  if (!text.ok()) return tiltctl::detail::forward_failure<VehicleDescription<Scalar>>(text);
  return parse_vehicle<Scalar>(text.value(), detail::escape_unsafe(path));
}

template <int Nr, class Scalar>
Result<Vehicle<Scalar, Nr>> to_vehicle(const VehicleDescription<Scalar>& description) {
  using Out = Vehicle<Scalar, Nr>;
  if (description.rotors.size() != static_cast<std::size_t>(Nr)) {
    return Result<Out>::failure(
        Status::InvalidArgument,
        tiltctl::detail::format("to_vehicle: the description has %zu rotors, but Nr = %d",
                                description.rotors.size(), Nr));
  }
  std::array<RotorSpec<Scalar>, static_cast<std::size_t>(Nr)> rotors{};
  for (std::size_t i = 0; i < rotors.size(); ++i) rotors[i] = description.rotors[i];
  auto v = make_vehicle<Scalar, static_cast<std::size_t>(Nr)>(description.mass, description.J,
                                                              rotors, description.gravity);
  if (!v.ok()) return tiltctl::detail::relabel_failure<Out>(v, "make_vehicle", "to_vehicle");
  return v;
}

template <int Nr, class Scalar>
Result<Vehicle<Scalar, Nr>> read_vehicle(const std::string& path) {
  const auto d = read_vehicle_file<Scalar>(path);
  if (!d.ok()) return tiltctl::detail::forward_failure<Vehicle<Scalar, Nr>>(d);
  if (d.value().rotors.size() != static_cast<std::size_t>(Nr)) {
    return Result<Vehicle<Scalar, Nr>>::failure(
        Status::InvalidArgument,
        tiltctl::detail::format("%s: key \"rotor\": the file has %zu [[rotor]] tables, %d expected",
                                detail::escape_unsafe(path).c_str(), d.value().rotors.size(), Nr));
  }
  return to_vehicle<Nr>(d.value());
}

template <int MaxNr, class Scalar, class F>
auto visit_vehicle(const VehicleDescription<Scalar>& description, F&& f)
    -> Result<decltype(f(std::declval<const Vehicle<Scalar, 1>&>()))> {
  using R = decltype(f(std::declval<const Vehicle<Scalar, 1>&>()));
  static_assert(MaxNr >= 1, "visit_vehicle: MaxNr >= 1");
  return detail::visit_vehicle_from<1, MaxNr, Scalar, F, R>(description, f);
}

template <class Scalar, int Nr>
VehicleDescription<Scalar> describe_vehicle(const Vehicle<Scalar, Nr>& vehicle, std::string name) {
  VehicleDescription<Scalar> d;
  d.name = std::move(name);
  d.mass = vehicle.mass;
  d.J = vehicle.J;
  d.gravity = vehicle.gravity;
  d.rotors.assign(vehicle.rotors.begin(), vehicle.rotors.end());
  return d;
}

template <class Scalar>
std::string format_vehicle(const VehicleDescription<Scalar>& d, VehicleFrame frame) {
  using V3 = Vector<Scalar, 3>;
  const bool frd = frame == VehicleFrame::Frd;
  auto out_vec = [frd](const V3& v) { return frd ? frd_from_flu(v) : v; };
  std::string s = "[vehicle]\n";
  if (!d.name.empty()) s += "name = " + detail::quoted_string(d.name) + "\n";
  detail::append_key(s, "", "mass", d.mass);
  const Matrix<Scalar, 3, 3> S = flu_from_frd_matrix<Scalar>();
  const Matrix<Scalar, 3, 3> J = frd ? Matrix<Scalar, 3, 3>(S * d.J * S) : d.J;
  s += "inertia = [";
  for (int i = 0; i < 3; ++i) {
    if (i > 0) s += ", ";
    detail::append_toml_vector(s, V3(J.row(i).transpose()));
  }
  s += "]\nframe = \"";
  s += to_string(frame);
  s += "\"\n";
  detail::append_key(s, "", "gravity", d.gravity);
  const RotorCoefficients<Scalar> def = detail::file_rotor_defaults<Scalar>();
  for (const RotorSpec<Scalar>& r : d.rotors) {
    s += "\n[[rotor]]\nposition = ";
    detail::append_toml_vector(s, out_vec(r.position));
    s += "\naxis = ";
    detail::append_toml_vector(s, out_vec(r.axis0()));
    s += '\n';
    const auto derived = rotor_from_axis(r.position, r.axis0(), r.sigma, r.coefficients);
    if (!derived.ok() ||
        (derived.value().R_mount.col(0) - r.R_mount.col(0)).norm() > Scalar(1e-12)) {
      s += "mount_x = ";
      detail::append_toml_vector(s, out_vec(r.R_mount.col(0)));
      s += '\n';
    }
    s += r.sigma > 0 ? "spin = 1\n" : "spin = -1\n";
    const RotorCoefficients<Scalar>& c = r.coefficients;
    detail::append_key(s, "", "kf", c.k_f);
    detail::append_key(s, "", "km", c.k_m);
    detail::append_key(s, "", "rotor_inertia", c.I_rotor);
    if (c.omega_min != def.omega_min) detail::append_key(s, "", "omega_min", c.omega_min);
    if (c.omega_max != def.omega_max) detail::append_key(s, "", "omega_max", c.omega_max);
    if (c.tau_up == c.tau_down) {
      if (c.tau_up != def.tau_up) detail::append_key(s, "", "motor_tau", c.tau_up);
    } else {
      detail::append_key(s, "", "motor_tau_up", c.tau_up);
      detail::append_key(s, "", "motor_tau_down", c.tau_down);
    }
    for (int j = 0; j < r.num_joints; ++j) {
      const TiltJoint<Scalar>& t = r.joints[static_cast<std::size_t>(j)];
      s += "  [[rotor.tilt]]\n  axis = ";
      detail::append_toml_vector(s, t.axis);
      s += '\n';
      detail::append_key(s, "  ", "min", t.q_min);
      detail::append_key(s, "  ", "max", t.q_max);
      if (std::isfinite(static_cast<double>(t.qdot_max))) {
        detail::append_key(s, "  ", "rate_limit", t.qdot_max);
      }
      if (t.servo.kind == ServoKind::FirstOrder) {
        s += "  servo = \"first_order\"\n";
        detail::append_key(s, "  ", "servo_tau", t.servo.tau);
      } else if (t.servo.kind == ServoKind::SecondOrder) {
        s += "  servo = \"second_order\"\n";
        detail::append_key(s, "  ", "servo_omega_n", t.servo.omega_n);
        detail::append_key(s, "  ", "servo_zeta", t.servo.zeta);
      }
      if (!t.origin_offset.isZero(Scalar(0))) {
        s += "  pivot_offset = ";
        detail::append_toml_vector(s, t.origin_offset);
        s += '\n';
      }
      if (t.actuator != -1) s += "  actuator = " + std::to_string(t.actuator) + "\n";
      if (t.gain != Scalar(1)) detail::append_key(s, "  ", "gain", t.gain);
      if (t.bias != Scalar(0)) detail::append_key(s, "  ", "bias", t.bias);
    }
  }
  return s;
}

}  // namespace tiltctl::io
