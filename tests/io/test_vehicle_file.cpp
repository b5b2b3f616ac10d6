// Vehicle files (TOML): the example files equal the builders, round trips, FRD conversion,
// defaults, and every error names the file, line, column and key.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <type_traits>

#include <unistd.h>

#include <tiltctl/dynamics/example_vehicles.hpp>
#include <tiltctl/dynamics/wrench.hpp>
#include <tiltctl/io/vehicle_file.hpp>

namespace {

using tiltctl::Status;
using tiltctl::io::VehicleDescription;
using tiltctl::io::VehicleFrame;

std::string veh_data(const char* name) {
  return std::string(TILTCTL_TEST_DATA_DIR) + "/vehicles/" + name;
}

/// Largest difference between two rotors over every field the file can hold.
double veh_rotor_difference(const tiltctl::RotorSpec<double>& a, const tiltctl::RotorSpec<double>& b) {
  if (a.sigma != b.sigma || a.num_joints != b.num_joints) return 1e300;
  double d = (a.position - b.position).cwiseAbs().maxCoeff();
  d = std::max(d, (a.R_mount - b.R_mount).cwiseAbs().maxCoeff());
  const auto &ca = a.coefficients, &cb = b.coefficients;
  for (const double x : {ca.k_f - cb.k_f, ca.k_m - cb.k_m, ca.I_rotor - cb.I_rotor,
                         ca.omega_min - cb.omega_min, ca.omega_max - cb.omega_max,
                         ca.tau_up - cb.tau_up, ca.tau_down - cb.tau_down}) {
    d = std::max(d, std::abs(x));
  }
  for (int j = 0; j < a.num_joints; ++j) {
    const auto& ja = a.joints[static_cast<std::size_t>(j)];
    const auto& jb = b.joints[static_cast<std::size_t>(j)];
    if (ja.servo.kind != jb.servo.kind || ja.actuator != jb.actuator) return 1e300;
    if (std::isinf(ja.qdot_max) != std::isinf(jb.qdot_max)) return 1e300;
    d = std::max(d, (ja.axis - jb.axis).cwiseAbs().maxCoeff());
    d = std::max(d, (ja.origin_offset - jb.origin_offset).cwiseAbs().maxCoeff());
    for (const double x : {ja.q_min - jb.q_min, ja.q_max - jb.q_max, ja.servo.tau - jb.servo.tau,
                           ja.servo.omega_n - jb.servo.omega_n, ja.servo.zeta - jb.servo.zeta,
                           ja.gain - jb.gain, ja.bias - jb.bias}) {
      d = std::max(d, std::abs(x));
    }
    if (std::isfinite(ja.qdot_max)) d = std::max(d, std::abs(ja.qdot_max - jb.qdot_max));
  }
  return d;
}

double veh_description_difference(const VehicleDescription<double>& a,
                                  const VehicleDescription<double>& b) {
  if (a.rotors.size() != b.rotors.size()) return 1e300;
  double d = std::max(std::abs(a.mass - b.mass), std::abs(a.gravity - b.gravity));
  d = std::max(d, (a.J - b.J).cwiseAbs().maxCoeff());
  for (std::size_t i = 0; i < a.rotors.size(); ++i) {
    d = std::max(d, veh_rotor_difference(a.rotors[i], b.rotors[i]));
  }
  return d;
}

/// Random tilt angles within each joint's limits.
template <int Nr>
tiltctl::Matrix<double, Nr, 2> veh_random_tilt(const tiltctl::Vehicle<double, Nr>& v,
                                               std::mt19937& gen) {
  tiltctl::Matrix<double, Nr, 2> q = tiltctl::Matrix<double, Nr, 2>::Zero();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < Nr; ++i) {
    const auto& r = v.rotors[static_cast<std::size_t>(i)];
    for (int j = 0; j < r.num_joints; ++j) {
      const auto& t = r.joints[static_cast<std::size_t>(j)];
      q(i, j) = t.q_min + (t.q_max - t.q_min) * u(gen);
    }
  }
  return q;
}

/// max |B_a(q) - B_b(q)| over q = 0 and 20 random tilts within the limits.
template <int Nr>
double veh_effectiveness_difference(const tiltctl::Vehicle<double, Nr>& a,
                                    const tiltctl::Vehicle<double, Nr>& b) {
  std::mt19937 gen(42);
  double worst = 0.0;
  for (int k = 0; k <= 20; ++k) {
    const tiltctl::Matrix<double, Nr, 2> q =
        k == 0 ? tiltctl::Matrix<double, Nr, 2>::Zero().eval() : veh_random_tilt(a, gen);
    tiltctl::Matrix<double, 6, Nr> Ba, Bb;
    tiltctl::effectiveness(a, q, Ba);
    tiltctl::effectiveness(b, q, Bb);
    worst = std::max(worst, (Ba - Bb).cwiseAbs().maxCoeff());
  }
  return worst;
}

template <int Nr>
void veh_check_example(const char* file, const tiltctl::Result<tiltctl::Vehicle<double, Nr>>& built) {
  INFO(file);
  REQUIRE(built.ok());
  const auto read = tiltctl::io::read_vehicle<Nr>(veh_data(file));
  INFO(read.message());
  REQUIRE(read.ok());
  const auto& v = read.value();
  const auto& b = built.value();
  CHECK(v.mass == b.mass);
  CHECK(v.gravity == b.gravity);
  CHECK((v.J - b.J).cwiseAbs().maxCoeff() == 0.0);
  for (std::size_t i = 0; i < v.rotors.size(); ++i) {
    INFO("rotor " << i + 1);
    CHECK(veh_rotor_difference(v.rotors[i], b.rotors[i]) < 1e-15);
  }
  CHECK(veh_effectiveness_difference(v, b) < 1e-12);
}

}  // namespace

TEST_CASE("vehicle files: the example files are the example builders", "[io][vehicle_file]") {
  veh_check_example<2>("thesis_bicopter.toml", tiltctl::make_thesis_bicopter());
  veh_check_example<4>("ryll_quad.toml", tiltctl::make_ryll_quad());
  veh_check_example<4>("dual_axis_quad.toml", tiltctl::make_dual_axis_quad());
  veh_check_example<3>("tail_tilt_tricopter.toml", tiltctl::make_tail_tilt_tricopter());
  veh_check_example<6>("fixed_hexa.toml", tiltctl::make_fixed_hexa());
  veh_check_example<4>("quad_x.toml", tiltctl::make_quad_x());
  veh_check_example<6>("canted_hexa.toml", tiltctl::make_canted_hexa());
  veh_check_example<8>("fixed_octo.toml", tiltctl::make_fixed_octo());
  veh_check_example<8>("tilt_octo.toml", tiltctl::make_tilt_octo());
}

TEST_CASE("vehicle files: an FRD file is its FLU file converted", "[io][vehicle_file]") {
  const auto flu = tiltctl::io::read_vehicle_file(veh_data("canted_flu.toml"));
  const auto frd = tiltctl::io::read_vehicle_file(veh_data("canted_frd.toml"));
  INFO(flu.message() << frd.message());
  REQUIRE(flu.ok());
  REQUIRE(frd.ok());
  CHECK(flu.value().frame == VehicleFrame::Flu);
  CHECK(frd.value().frame == VehicleFrame::Frd);
  // The FRD file has the y and z of every vector and the xy, xz inertia products negated.
  CHECK(frd.value().J(0, 1) == flu.value().J(0, 1));
  CHECK(flu.value().J(0, 1) == Approx(0.001));
  CHECK(frd.value().rotors[0].position.y() == Approx(0.15));
  CHECK(veh_description_difference(flu.value(), frd.value()) < 1e-15);
  const auto a = tiltctl::io::to_vehicle<3>(flu.value());
  const auto b = tiltctl::io::to_vehicle<3>(frd.value());
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  CHECK(veh_effectiveness_difference(a.value(), b.value()) < 1e-15);
  // Every optional key arrived: mount_x, pivot offset, servos, coupling, motor, speed limits.
  const auto& r1 = flu.value().rotors[0];
  // mount_x, projected onto the rotor plane, is the mount x axis.
  const tiltctl::Vector<double, 3> z1 = r1.axis0();
  const tiltctl::Vector<double, 3> mx(0.0, 1.0, 0.2);
  CHECK((r1.R_mount.col(0) - (mx - z1 * z1.dot(mx)).normalized()).norm() < 1e-15);
  CHECK((z1 - tiltctl::Vector<double, 3>(0.1, -0.05, 1.0).normalized()).norm() < 1e-15);
  CHECK(std::abs(r1.R_mount.col(0).dot(r1.R_mount.col(2))) < 1e-15);
  CHECK(r1.num_joints == 2);
  CHECK(r1.joints[0].servo.kind == tiltctl::ServoKind::FirstOrder);
  CHECK(r1.joints[0].servo.tau == 0.05);
  CHECK(r1.joints[0].qdot_max == 3.0);
  CHECK(r1.joints[0].origin_offset == tiltctl::Vector<double, 3>(0.01, 0.0, 0.02));
  CHECK(r1.joints[0].actuator == 0);
  CHECK(r1.joints[0].gain == 0.5);
  CHECK(r1.joints[0].bias == 0.01);
  CHECK(r1.joints[1].servo.kind == tiltctl::ServoKind::SecondOrder);
  CHECK(r1.joints[1].servo.omega_n == 5.36);
  CHECK(std::abs(r1.joints[1].axis.norm() - 1.0) < 1e-15);
  CHECK(r1.coefficients.tau_up == 0.04);
  CHECK(r1.coefficients.tau_down == 0.06);
  CHECK(r1.coefficients.omega_min == 50.0);
  CHECK(r1.coefficients.omega_max == 1200.0);
  CHECK(flu.value().name == "canted");
  CHECK(flu.value().gravity == 9.80665);
}

TEST_CASE("vehicle files: format_vehicle round trips in both frames", "[io][vehicle_file]") {
  for (const char* file : {"canted_flu.toml", "thesis_bicopter.toml", "dual_axis_quad.toml",
                           "fixed_hexa.toml"}) {
    const auto d = tiltctl::io::read_vehicle_file(veh_data(file));
    REQUIRE(d.ok());
    for (const VehicleFrame frame : {VehicleFrame::Flu, VehicleFrame::Frd}) {
      INFO(file << " written in " << tiltctl::io::to_string(frame));
      const std::string text = tiltctl::io::format_vehicle(d.value(), frame);
      INFO(text);
      CHECK(text.find(std::string("frame = \"") + tiltctl::io::to_string(frame) + "\"") !=
            std::string::npos);
      const auto back = tiltctl::io::parse_vehicle(text, "written.toml");
      INFO(back.message());
      REQUIRE(back.ok());
      CHECK(back.value().frame == frame);
      CHECK(back.value().name == d.value().name);
      CHECK(veh_description_difference(d.value(), back.value()) < 1e-15);
    }
  }
  // A vehicle from a builder: describe, write, read, build: the same effectiveness.
  const auto tri = tiltctl::make_tail_tilt_tricopter().value();
  const auto text = tiltctl::io::format_vehicle(tiltctl::io::describe_vehicle(tri, "tri"));
  const auto back = tiltctl::io::parse_vehicle(text);
  REQUIRE(back.ok());
  const auto v = tiltctl::io::to_vehicle<3>(back.value());
  REQUIRE(v.ok());
  CHECK(veh_effectiveness_difference(tri, v.value()) < 1e-15);
}

TEST_CASE("vehicle files: defaults of the optional keys", "[io][vehicle_file]") {
  const char* text = R"(
[vehicle]
mass = 2                      # an integer is a number
inertia = [0.01, 0.02, 0.03]  # the diagonal
[[rotor]]
position = [0.1, 0.0, 0.0]
spin = -1
kf = 1e-5
km = 1.6e-7
  [[rotor.tilt]]
  axis = [0, 2, 0]
  min = -1
  max = 1
)";
  const auto d = tiltctl::io::parse_vehicle(text, "defaults.toml");
  INFO(d.message());
  REQUIRE(d.ok());
  const auto& v = d.value();
  CHECK(v.mass == 2.0);
  CHECK(v.J == tiltctl::Vector<double, 3>(0.01, 0.02, 0.03).asDiagonal().toDenseMatrix());
  CHECK(v.gravity == 9.81);
  CHECK(v.frame == VehicleFrame::Flu);
  CHECK(v.name.empty());
  REQUIRE(v.rotors.size() == 1);
  const auto& r = v.rotors[0];
  CHECK(r.axis0() == tiltctl::Vector<double, 3>::UnitZ());
  CHECK(r.R_mount.col(0) == tiltctl::Vector<double, 3>::UnitX());  // the arm
  CHECK(r.sigma == -1);
  CHECK(r.coefficients.I_rotor == 0.0);  // docs/dynamics.md: rotor_inertia defaults to 0
  CHECK(r.coefficients.omega_min == 0.0);
  CHECK(r.coefficients.omega_max == 1500.0);
  CHECK(r.coefficients.tau_up == 0.05);
  CHECK(r.coefficients.tau_down == 0.05);
  REQUIRE(r.num_joints == 1);
  const auto& t = r.joints[0];
  CHECK(t.axis == tiltctl::Vector<double, 3>::UnitY());  // normalised
  CHECK(std::isinf(t.qdot_max));
  CHECK(t.servo.kind == tiltctl::ServoKind::None);
  CHECK(t.origin_offset.isZero(0.0));
  CHECK(t.actuator == -1);
  CHECK(t.gain == 1.0);
  CHECK(t.bias == 0.0);
  // In an FRD file "up" is still the default thrust axis, whatever the frame.
  const std::string frd = std::string(text).replace(std::string(text).find("inertia"), 0,
                                                    "frame = \"frd\"\n");
  const auto f = tiltctl::io::parse_vehicle(frd, "frd.toml");
  REQUIRE(f.ok());
  CHECK(f.value().rotors[0].axis0() == tiltctl::Vector<double, 3>::UnitZ());
  CHECK(f.value().rotors[0].position == tiltctl::Vector<double, 3>(0.1, 0.0, 0.0));
}

TEST_CASE("vehicle files: bad files name file, line, column and key", "[io][vehicle_file]") {
  struct Case {
    const char* file;
    const char* expected;  // after the data directory
  };
  const Case cases[] = {
      {"bad_missing_mass.toml", "bad_missing_mass.toml:2:1: key \"vehicle.mass\": missing"},
      {"bad_mass.toml", "bad_mass.toml:3:8: key \"vehicle.mass\": mass = -1.5 kg is outside [0.001, 10000] kg"},
      {"bad_inertia.toml", "bad_inertia.toml:4:11: key \"vehicle.inertia\": inertia J is not positive definite"},
      {"bad_axis.toml", "bad_axis.toml:12:10: key \"rotor[1].tilt[1].axis\": has zero length"},
      {"bad_limits.toml", "bad_limits.toml:13:9: key \"rotor[1].tilt[1].min\": min = 0.6 > max = -0.6"},
      {"bad_unknown_key.toml", "bad_unknown_key.toml:14:3: key \"rotor[1].tilt[1].maxx\": unknown key"},
      {"bad_type.toml", "bad_type.toml:9:6: key \"rotor[1].kf\": expected a number, found a string"},
      {"bad_length.toml",
       "bad_length.toml:17:12: key \"rotor[2].position\": expected an array of 3 numbers, found 2"},
      {"bad_frame.toml", "bad_frame.toml:4:9: key \"vehicle.frame\": must be \"flu\""},
      {"bad_no_rotors.toml", "bad_no_rotors.toml:2:1: key \"rotor\": no [[rotor]] tables"},
      {"bad_syntax.toml", "bad_syntax.toml:18:8: TOML syntax error: "},
      {"bad_spin.toml", "bad_spin.toml:18:8: key \"rotor[2].spin\": value 2; use +1"},
  };
  const auto good = tiltctl::io::read_vehicle_file(veh_data("bad_base_ok.toml"));
  INFO(good.message());
  REQUIRE(good.ok());  // the fixtures are one-change variants of this valid file
  for (const Case& c : cases) {
    const auto r = tiltctl::io::read_vehicle_file(veh_data(c.file));
    const std::string msg = r.message();
    INFO(msg);
    CHECK(r.status() == Status::InvalidArgument);
    CHECK(msg.rfind(veh_data(c.expected).c_str(), 0) == 0);
    CHECK(msg.find('\n') == std::string::npos);
  }
  const auto missing = tiltctl::io::read_vehicle_file(veh_data("no_such_file.toml"));
  CHECK(std::string(missing.message()).find("no_such_file.toml: cannot open file") !=
        std::string::npos);
}

TEST_CASE("vehicle files: every check of the reader, located", "[io][vehicle_file]") {
  const std::string head = "[vehicle]\nmass = 1\ninertia = [1, 1, 1]\n";
  const std::string rotor = "[[rotor]]\nposition = [1, 0, 0]\nspin = 1\nkf = 1\nkm = 0.02\n";
  struct Case {
    std::string text;
    const char* expected;
  };
  const Case cases[] = {
      {"", "t.toml:1:1: key \"vehicle\": missing"},
      {"vehicle = 3\n" + rotor, "t.toml:1:11: key \"vehicle\": expected a [vehicle] table, found an integer"},
      {head + "[rotor]\nposition = [1, 0, 0]\n", "t.toml:4:1: key \"rotor\": expected [[rotor]] tables"},
      {head + "[rotors]\n", "t.toml:4:2: key \"rotors\": unknown key"},
      {head + "masss = 2\n" + rotor, "t.toml:4:1: key \"vehicle.masss\": unknown key"},
      {"[vehicle]\nmass = true\n", "t.toml:2:8: key \"vehicle.mass\": expected a number, found a boolean"},
      {"[vehicle]\nmass = nan\n", "t.toml:2:8: key \"vehicle.mass\": must be finite"},
      {"[vehicle]\nmass = 1\n" + rotor, "t.toml:1:1: key \"vehicle.inertia\": missing"},
      {"[vehicle]\nmass = 1\ninertia = [1, 1]\n", "t.toml:3:11: key \"vehicle.inertia\": expected a 3x3 array"},
      {"[vehicle]\nmass = 1\ninertia = [[1,0,0],[0,1],[0,0,1]]\n",
       "t.toml:3:20: key \"vehicle.inertia[2]\": expected an array of 3 numbers, found 2 entries"},
      {"[vehicle]\nmass = 1\ninertia = [[1,0.5,0],[0,1,0],[0,0,1]]\n",
       "t.toml:3:11: key \"vehicle.inertia\": inertia J is not symmetric (|J - J'| = 0.5)"},
      {"[vehicle]\nmass = 1\ninertia = [1, \"a\", 1]\n",
       "t.toml:3:15: key \"vehicle.inertia[2]\": expected a number, found a string"},
      {head + "gravity = -9.81\n" + rotor, "t.toml:4:11: key \"vehicle.gravity\": gravity = -9.81 m/s^2 is outside [0, 100] m/s^2"},
      {head + "frame = 1\n" + rotor, "t.toml:4:9: key \"vehicle.frame\": expected a string, found an integer"},
      {"rotor = []\n" + head, "t.toml:2:1: key \"rotor\": no [[rotor]] tables"},
      {head + "[[rotor]]\nspin = 1\nkf = 1\nkm = 0.02\n", "t.toml:4:1: key \"rotor[1].position\": missing"},
      {head + rotor + "axis = [0, 0, 0]\n", "t.toml:9:8: key \"rotor[1].axis\": has zero length"},
      {head + rotor + "mount_x = [0, 0, 3]\n", "t.toml:9:11: key \"rotor[1].mount_x\": is parallel"},
      {head + rotor + "spin = 1.0\n", "TOML syntax error"},  // duplicate key
      {head + "[[rotor]]\nposition = [1, 0, 0]\nspin = 1.0\nkf = 1\nkm = 0.02\n",
       "t.toml:6:8: key \"rotor[1].spin\": expected an integer, found a float"},
      {head + "[[rotor]]\nposition = [1, 0, 0]\nspin = 1\nkm = 0.02\n", "t.toml:4:1: key \"rotor[1].kf\": missing"},
      {head + "[[rotor]]\nposition = [1, 0, 0]\nspin = 1\nkf = 0\nkm = 0.02\n",
       "t.toml:7:6: key \"rotor[1].kf\": value 0 must be > 0 [N s^2]"},
      {head + "[[rotor]]\nposition = [1, 0, 0]\nspin = 1\nkf = 1\nkm = -1\n",
       "t.toml:8:6: key \"rotor[1].km\": value -1 must be > 0 [N m s^2]"},
      {head + rotor + "rotor_inertia = -1\n", "t.toml:9:17: key \"rotor[1].rotor_inertia\": value -1 must be >= 0"},
      {head + rotor + "omega_max = 10\nomega_min = 20\n", "t.toml:9:13: key \"rotor[1].omega_max\": speed limits [20, 10]"},
      {head + rotor + "motor_tau = 0\n", "t.toml:9:13: key \"rotor[1].motor_tau\": value 0 must be > 0 [s]"},
      {head + rotor + "tilt = 1\n", "t.toml:9:8: key \"rotor[1].tilt\": expected [[rotor.tilt]] tables"},
      {head + rotor + "[[rotor.tilt]]\nmin = 0\nmax = 1\n", "t.toml:9:1: key \"rotor[1].tilt[1].axis\": missing"},
      {head + rotor + "[[rotor.tilt]]\naxis = [1,0,0]\nmax = 1\n", "t.toml:9:1: key \"rotor[1].tilt[1].min\": missing"},
      {head + rotor + "[[rotor.tilt]]\naxis = [1,0,0]\nmin = 0\nmax = 1\nrate_limit = 0\n",
       "t.toml:13:14: key \"rotor[1].tilt[1].rate_limit\": value 0 must be > 0 [rad/s]"},
      {head + rotor + "[[rotor.tilt]]\naxis = [1,0,0]\nmin = 0\nmax = 1\nservo = \"third\"\n",
       "t.toml:13:9: key \"rotor[1].tilt[1].servo\": must be \"none\", \"first_order\" or \"second_order\""},
      {head + rotor + "[[rotor.tilt]]\naxis = [1,0,0]\nmin = 0\nmax = 1\nservo_tau = 0.1\n",
       "t.toml:13:13: key \"rotor[1].tilt[1].servo_tau\": applies only to servo = \"first_order\""},
      {head + rotor + "[[rotor.tilt]]\naxis = [1,0,0]\nmin = 0\nmax = 1\nservo = \"second_order\"\nservo_zeta = 1\n",
       "t.toml:9:1: key \"rotor[1].tilt[1].servo_omega_n\": missing"},
      {head + rotor + "[[rotor.tilt]]\naxis = [1,0,0]\nmin = 0\nmax = 1\ngain = 0\n",
       "t.toml:13:8: key \"rotor[1].tilt[1].gain\": must be non-zero"},
      {head + rotor + "[[rotor.tilt]]\naxis = [1,0,0]\nmin = 0\nmax = 1\nactuator = -2\n",
       "t.toml:13:12: key \"rotor[1].tilt[1].actuator\": value -2; use -1"},
      {head + rotor + "[[rotor.tilt]]\naxis = [1,0,0]\nmin = 0\nmax = 1\npivot_offset = [0, 0]\n",
       "t.toml:13:16: key \"rotor[1].tilt[1].pivot_offset\": expected an array of 3 numbers"},
      {head + rotor + "[[rotor.tilt]]\naxis=[1,0,0]\nmin=0\nmax=1\n[[rotor.tilt]]\naxis=[1,0,0]\nmin=0\nmax=1\n"
                      "[[rotor.tilt]]\naxis=[1,0,0]\nmin=0\nmax=1\n",
       "t.toml:17:1: key \"rotor[1].tilt[3]\": a rotor has at most 2 tilt joints"},
      {head + rotor + rotor + "kff = 1\n", "t.toml:14:1: key \"rotor[2].kff\": unknown key"},
      {"[vehicle]\nmass = 1\xc3\xa9\n", "t.toml:2:9: TOML syntax error: non-ASCII character"},
  };
  for (const Case& c : cases) {
    const auto r = tiltctl::io::parse_vehicle(c.text, "t.toml");
    const std::string msg = r.message();
    INFO(c.text << "\n--> " << msg);
    CHECK(r.status() == Status::InvalidArgument);
    CHECK(msg.find(c.expected) != std::string::npos);
    CHECK(msg.find('\n') == std::string::npos);
  }
  // float: a value beyond its range is refused where it stands.
  const auto f = tiltctl::io::parse_vehicle<float>(head + rotor + "omega_max = 1e39\n", "t.toml");
  CHECK(std::string(f.message()).find("t.toml:9:13: key \"rotor[1].omega_max\": number is out of "
                                      "range for float") != std::string::npos);
  const auto ok = tiltctl::io::parse_vehicle<float>(head + rotor, "t.toml");
  CHECK(ok.ok());
  // Non-ASCII text is fine in comments and strings.
  const auto utf8 = tiltctl::io::parse_vehicle(
      "# \xc2\xb0 degrees\n[vehicle]\nname = \"quadric\xc3\xb3ptero\"\nmass = 1\ninertia = [1, 1, 1]\n" +
          rotor,
      "t.toml");
  INFO(utf8.message());
  CHECK(utf8.ok());
  CHECK(utf8.value().name == "quadric\xc3\xb3ptero");
}

TEST_CASE("vehicle files: to_vehicle, read_vehicle and visit_vehicle check the rotor count",
          "[io][vehicle_file]") {
  const auto d = tiltctl::io::read_vehicle_file(veh_data("tail_tilt_tricopter.toml"));
  REQUIRE(d.ok());
  CHECK(d.value().num_tilt_joints() == 1);
  CHECK_FALSE(tiltctl::io::to_vehicle<4>(d.value()).ok());
  const auto wrong = tiltctl::io::read_vehicle<4>(veh_data("tail_tilt_tricopter.toml"));
  CHECK(std::string(wrong.message()).find("key \"rotor\": the file has 3 [[rotor]] tables, 4 "
                                          "expected") != std::string::npos);
  const auto n = tiltctl::io::visit_vehicle<8>(d.value(), [](const auto& v) {
    return std::decay_t<decltype(v)>::num_rotors;
  });
  REQUIRE(n.ok());
  CHECK(n.value() == 3);
  const auto too_many = tiltctl::io::visit_vehicle<2>(d.value(), [](const auto& v) {
    return v.num_tilt_joints();
  });
  CHECK_FALSE(too_many.ok());
  CHECK(std::string(too_many.message()).find("3 rotors; 1 to 2 are supported") != std::string::npos);
}

TEST_CASE("vehicle files: physically meaningless values are refused with the range",
          "[io][vehicle_file]") {
  // A valid bi-copter; each case changes one value.
  const std::string base =
      "[vehicle]\n"                                   // 1
      "name = \"bi\"\n"                               // 2
      "mass = 1.5\n"                                  // 3
      "inertia = [0.03, 0.04, 0.05]\n"                // 4
      "gravity = 9.81\n"                              // 5
      "[[rotor]]\n"                                   // 6
      "position = [0.0, 0.25, 0.0]\n"                 // 7
      "spin = 1\n"                                    // 8
      "kf = 1e-5\n"                                   // 9
      "km = 1.6e-7\n"                                 // 10
      "  [[rotor.tilt]]\n"                            // 11
      "  axis = [1, 0, 0]\n"                          // 12
      "  min = -0.6\n"                                // 13
      "  max = 0.6\n"                                 // 14
      "[[rotor]]\n"                                   // 15
      "position = [0.0, -0.25, 0.0]\n"                // 16
      "spin = -1\n"                                   // 17
      "kf = 1e-5\n"                                   // 18
      "km = 1.6e-7\n";                                // 19
  const auto with = [&base](const std::string& old, const std::string& line) {
    std::string t = base;
    const std::size_t at = t.find(old);
    REQUIRE(at != std::string::npos);
    t.replace(at, old.size(), line);
    return t;
  };
  REQUIRE(tiltctl::io::parse_vehicle(base, "v.toml").ok());
  struct Case {
    std::string text;
    const char* expected;
  };
  const Case cases[] = {
      {with("mass = 1.5", "mass = 1e-300"),
       "v.toml:3:8: key \"vehicle.mass\": mass = 1e-300 kg is outside [0.001, 10000] kg"},
      {with("mass = 1.5", "mass = 1e308"),
       "v.toml:3:8: key \"vehicle.mass\": mass = 1e+308 kg is outside [0.001, 10000] kg"},
      {with("mass = 1.5", "mass = 0"), "v.toml:3:8: key \"vehicle.mass\": mass = 0 kg is outside"},
      {with("gravity = 9.81", "gravity = 1000"),
       "v.toml:5:11: key \"vehicle.gravity\": gravity = 1000 m/s^2 is outside [0, 100] m/s^2"},
      // Principal moments 0.01, 0.01, 0.05: 0.01 + 0.01 < 0.05, no rigid body.
      {with("[0.03, 0.04, 0.05]", "[0.01, 0.01, 0.05]"),
       "v.toml:4:11: key \"vehicle.inertia\": inertia J has principal moments 0.01, 0.01, 0.05 "
       "kg m^2, which violate the triangle inequality J1 + J2 >= J3 (0.02 < 0.05)"},
      // Off-diagonal entries: the diagonal (0.05, 0.05, 0.09) meets the inequality, but the
      // principal moments (0.002, 0.09, 0.098), which are what it is about, do not.
      {with("[0.03, 0.04, 0.05]", "[[0.05, 0.048, 0], [0.048, 0.05, 0], [0, 0, 0.09]]"),
       "v.toml:4:11: key \"vehicle.inertia\": inertia J has principal moments 0.002, 0.09, 0.098 "
       "kg m^2, which violate the triangle inequality J1 + J2 >= J3 (0.092 < 0.098)"},
      {with("[0.03, 0.04, 0.05]", "[1e-12, 1e-12, 1e-12]"),
       "v.toml:4:11: key \"vehicle.inertia\": inertia J has principal moments 1e-12, 1e-12, 1e-12 "
       "kg m^2; each must be in [1e-09, 100000] kg m^2"},
      {with("[0.03, 0.04, 0.05]", "[0.03, 0.04, -0.05]"),
       "v.toml:4:11: key \"vehicle.inertia\": inertia J is not positive definite"},
      // Two rotors at one point.
      {with("position = [0.0, -0.25, 0.0]", "position = [0.0, 0.25, 0.0]"),
       "v.toml:16:12: key \"rotor[2].position\": rotor 2: position is 0 m from rotor 1's; two "
       "rotors must be at least 0.001 m apart"},
      {with("position = [0.0, -0.25, 0.0]", "position = [0.0, -1e6, 0.0]"),
       "v.toml:16:12: key \"rotor[2].position\": is 1e+06 m from the CG; at most 100 m"},
      {with("kf = 1e-5\nkm = 1.6e-7\n  [[", "kf = 0\nkm = 1.6e-7\n  [["),
       "v.toml:9:6: key \"rotor[1].kf\": value 0 must be > 0 [N s^2]"},
      {with("km = 1.6e-7\n  [[", "km = 0\n  [["),
       "v.toml:10:6: key \"rotor[1].km\": value 0 must be > 0 [N m s^2]"},
      {with("max = 0.6", "max = 1e6"),
       "v.toml:14:9: key \"rotor[1].tilt[1].max\": limits [-0.6, 1e+06] rad must satisfy -pi <= "
       "min < max <= pi"},
      {with("min = -0.6", "min = -3.2"),
       "v.toml:13:9: key \"rotor[1].tilt[1].min\": limits [-3.2, 0.6] rad must satisfy"},
      {with("min = -0.6", "min = 0.6"),
       "v.toml:13:9: key \"rotor[1].tilt[1].min\": limits [0.6, 0.6] rad must satisfy"},
      {with("km = 1.6e-7\n  [[", "km = 1.6e-7\nrotor_inertia = -1e-6\n  [["),
       "v.toml:11:17: key \"rotor[1].rotor_inertia\": value -1e-06 must be >= 0 [kg m^2]"},
      {with("km = 1.6e-7\n  [[", "km = 1.6e-7\nmotor_tau = 0\n  [["),
       "v.toml:11:13: key \"rotor[1].motor_tau\": value 0 must be > 0 [s]"},
      // The name reaches terminals and gnuplot: one line of printable text.
      {with("name = \"bi\"", "name = \"bi'\\nsystem(\\\"touch M\\\")\""),
       "v.toml:2:8: key \"vehicle.name\": has a line break (\\x0a) at byte 4; give one line of "
       "printable text, at most 500 bytes"},
      {with("name = \"bi\"", "name = \"bi\\r\""), "v.toml:2:8: key \"vehicle.name\": has a line "
                                                 "break (\\x0d) at byte 3"},
      {with("name = \"bi\"", "name = \"\\u001b[31mbi\""),
       "v.toml:2:8: key \"vehicle.name\": has a control character (\\x1b) at byte 1"},
      {with("name = \"bi\"", "name = \"bi\\u0085\""),
       "v.toml:2:8: key \"vehicle.name\": has a control character (\\u0085) at byte 3"},
      {with("name = \"bi\"", "name = \"bi\\u2028x\""),
       "v.toml:2:8: key \"vehicle.name\": has a line break (\\u2028) at byte 3"},
      {with("name = \"bi\"", "name = \"\\u202ebi\""),
       "v.toml:2:8: key \"vehicle.name\": has a bidirectional control (\\u202e) at byte 1"},
      {with("name = \"bi\"", "name = \"" + std::string(501, 'b') + "\""),
       "v.toml:2:8: key \"vehicle.name\": is 501 bytes long; give one line of printable text"},
      // Keys from the file are escaped in messages.
      {with("name = \"bi\"", "\"\\u001b[2J\\r\" = 1"),
       "v.toml:2:1: key \"vehicle.\\x1b[2J\\x0d\": unknown key"},
  };
  for (const Case& c : cases) {
    const auto r = tiltctl::io::parse_vehicle(c.text, "v.toml");
    const std::string msg = r.message();
    INFO(c.text << "\n--> " << msg);
    CHECK(r.status() == Status::InvalidArgument);
    CHECK(msg.rfind(c.expected, 0) == 0);
    for (const char ch : msg) CHECK_FALSE((static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f));
  }
  // At the edges: a flat body meets the triangle inequality with equality; 500 bytes of name,
  // UTF-8 letters and tilt limits of exactly +-pi are fine.
  const auto flat = tiltctl::io::parse_vehicle(
      with("[0.03, 0.04, 0.05]", "[0.02, 0.03, 0.05]"), "v.toml");
  INFO(flat.message());
  CHECK(flat.ok());
  CHECK(tiltctl::io::parse_vehicle(with("name = \"bi\"", "name = \"" + std::string(500, 'b') + "\""),
                                   "v.toml")
            .ok());
  CHECK(tiltctl::io::parse_vehicle(with("name = \"bi\"", "name = \"bic\xc3\xb3ptero\""), "v.toml")
            .ok());
  CHECK(tiltctl::io::parse_vehicle(
            with("min = -0.6\n  max = 0.6", "min = -3.141592653589793\n  max = 3.141592653589793"),
            "v.toml")
            .ok());
  // make_vehicle applies the same checks (the reader reports them at the key).
  auto d = tiltctl::io::parse_vehicle(base, "v.toml").value();
  d.rotors[1].position = d.rotors[0].position;
  const auto v = tiltctl::io::to_vehicle<2>(d);
  CHECK(std::string(v.message()).find("rotor 2: position is 0 m from rotor 1's") != std::string::npos);
}

TEST_CASE("vehicle files: only regular files within the cap are read", "[io][vehicle_file]") {
  const auto dev = tiltctl::io::read_vehicle_file("/dev/zero");
  CHECK(std::string(dev.message()) ==
        "/dev/zero: not a regular file (a character device); give a regular file");
  const std::string big = (std::filesystem::temp_directory_path() /
                           ("tiltctl_vehicle_big_" + std::to_string(::getpid()) + ".toml"))
                              .string();
  { std::ofstream(big) << ""; }
  REQUIRE(::truncate(big.c_str(), static_cast<off_t>(3) << 30) == 0);  // sparse, 3 GiB
  const auto r = tiltctl::io::read_vehicle_file(big);
  CHECK(std::string(r.message()) == big + ": 3 GiB is above the 1 MiB cap for vehicle files");
  std::remove(big.c_str());
}
