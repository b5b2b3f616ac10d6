// Experiment files (TOML): every key read and converted (degrees in the file, radians in the
// spec) against specs built in code, the defaults, the thesis reproduction files, and every
// error naming the file, the line, the column and the key.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <tiltctl/io/experiment_file.hpp>

namespace {

using tiltctl::Status;
using tiltctl::bench::ControllerKind;
using tiltctl::bench::ExperimentSpec;
using tiltctl::bench::LateralPrediction;
using tiltctl::bench::LateralResponse;
using tiltctl::bench::StateSource;
using tiltctl::bench::TiltActuator;

constexpr double kExpPi = 3.14159265358979323846;

double exp_rad(double degrees) { return degrees * kExpPi / 180.0; }

std::string exp_data(const std::string& name) {
  return std::string(TILTCTL_TEST_DATA_DIR) + "/io/experiments/" + name;
}

std::string exp_reproduction(const std::string& name) {
  return std::string(TILTCTL_TEST_DATA_DIR) + "/../../examples/reproduction/" + name;
}

/// Collects the names of the fields where two specs differ (numbers: relative 1e-12).
class ExpDiff {
 public:
  void num(const std::string& field, double a, double b) {
    const bool same = (std::isinf(a) && std::isinf(b) && (a > 0) == (b > 0)) ||
                      std::abs(a - b) <= 1e-12 * std::max(1.0, std::abs(b));
    if (!same) add(field, a, b);
  }
  template <std::size_t N>
  void nums(const std::string& field, const std::array<double, N>& a,
            const std::array<double, N>& b) {
    for (std::size_t i = 0; i < N; ++i) num(field + "[" + std::to_string(i) + "]", a[i], b[i]);
  }
  void same(const std::string& field, bool equal) {
    if (!equal) fields_.push_back(field);
  }
  /// "" when equal, else one line per differing field.
  std::string report() const {
    std::string out;
    for (const auto& f : fields_) out += f + "\n";
    return out;
  }

 private:
  void add(const std::string& field, double a, double b) {
    std::ostringstream s;
    s.precision(17);
    s << field << ": " << a << " != " << b;
    fields_.push_back(s.str());
  }
  std::vector<std::string> fields_;
};

void exp_compare_parameters(ExpDiff& d, const std::string& p,
                            const tiltctl::bench::BenchParameters<double>& a,
                            const tiltctl::bench::BenchParameters<double>& b) {
  d.num(p + ".a41", a.a41, b.a41);
  d.num(p + ".a42", a.a42, b.a42);
  d.num(p + ".c", a.c, b.c);
  d.num(p + ".mu4", a.mu4, b.mu4);
  d.num(p + ".mu1", a.mu1, b.mu1);
  d.num(p + ".mu2", a.mu2, b.mu2);
  d.nums(p + ".e_tilt", a.e_tilt, b.e_tilt);
  d.num(p + ".b2", a.b2, b.b2);
  d.nums(p + ".L", a.L, b.L);
  for (std::size_t i = 0; i < 2; ++i) {
    CHECK(a.servo[i].kind == b.servo[i].kind);
    d.num(p + ".servo[" + std::to_string(i) + "].omega_n", a.servo[i].omega_n, b.servo[i].omega_n);
    d.num(p + ".servo[" + std::to_string(i) + "].zeta", a.servo[i].zeta, b.servo[i].zeta);
  }
  d.nums(p + ".motor_pole", a.motor_pole, b.motor_pole);
  d.num(p + ".f_hover", a.f_hover, b.f_hover);
  d.num(p + ".alpha_min", a.alpha_min, b.alpha_min);
  d.num(p + ".alpha_max", a.alpha_max, b.alpha_max);
  d.nums(p + ".f_min", a.f_min, b.f_min);
  d.nums(p + ".f_max", a.f_max, b.f_max);
}

void exp_compare_steps(ExpDiff& d, const std::string& p,
                       const std::vector<tiltctl::bench::ReferenceStep>& a,
                       const std::vector<tiltctl::bench::ReferenceStep>& b) {
  d.same(p + ".size", a.size() == b.size());
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    d.num(p + "[" + std::to_string(i) + "].t", a[i].t, b[i].t);
    d.num(p + "[" + std::to_string(i) + "].value", a[i].value, b[i].value);
  }
}

/// Every field of ExperimentSpec.
std::string exp_spec_difference(const ExperimentSpec& a, const ExperimentSpec& b) {
  ExpDiff d;
  d.same("name", a.name == b.name);
  d.same("description", a.description == b.description);
  d.num("duration", a.duration, b.duration);
  d.num("Ts", a.Ts, b.Ts);
  d.same("substeps", a.substeps == b.substeps);
  d.same("seed", a.seed == b.seed);
  exp_compare_parameters(d, "plant.p", a.plant.p, b.plant.p);
  d.same("plant.options.tilt", a.plant.options.tilt == b.plant.options.tilt);
  d.same("plant.options.lateral", a.plant.options.lateral == b.plant.options.lateral);
  d.same("plant.options.motor_lag", a.plant.options.motor_lag == b.plant.options.motor_lag);
  d.same("plant.options.clamp_tilt", a.plant.options.clamp_tilt == b.plant.options.clamp_tilt);
  d.same("plant.options.clamp_thrust",
         a.plant.options.clamp_thrust == b.plant.options.clamp_thrust);
  d.same("sensors.encoder_counts_per_rev",
         a.sensors.encoder_counts_per_rev == b.sensors.encoder_counts_per_rev);
  d.num("sensors.theta4_noise", a.sensors.theta4_noise, b.sensors.theta4_noise);
  d.num("sensors.theta4_bias", a.sensors.theta4_bias, b.sensors.theta4_bias);
  d.num("sensors.gyro_noise", a.sensors.gyro_noise, b.sensors.gyro_noise);
  d.num("sensors.gyro_bias", a.sensors.gyro_bias, b.sensors.gyro_bias);
  for (int i = 0; i < tiltctl::bench::kPlantStates; ++i) {
    d.num("initial_state(" + std::to_string(i) + ")", a.initial_state(i), b.initial_state(i));
  }
  d.same("controller", a.controller == b.controller);
  exp_compare_parameters(d, "design_parameters", a.design_parameters, b.design_parameters);
  d.nums("attitude.Q", a.attitude.Q, b.attitude.Q);
  d.nums("attitude.R", a.attitude.R, b.attitude.R);
  d.num("attitude.Ts", a.attitude.Ts, b.attitude.Ts);
  d.same("lqt.tilting", a.lqt.tilting == b.lqt.tilting);
  d.nums("lqt.Q", a.lqt.Q, b.lqt.Q);
  d.nums("lqt.R", a.lqt.R, b.lqt.R);
  d.num("lqt.Ts", a.lqt.Ts, b.lqt.Ts);
  const auto &da = a.decoupled, &db = b.decoupled;
  d.nums("decoupled.attitude.Q", da.attitude.Q, db.attitude.Q);
  d.nums("decoupled.attitude.R", da.attitude.R, db.attitude.R);
  d.num("decoupled.attitude.Ts", da.attitude.Ts, db.attitude.Ts);
  d.nums("decoupled.altitude_Q", da.altitude_Q, db.altitude_Q);
  d.nums("decoupled.altitude_R", da.altitude_R, db.altitude_R);
  d.same("decoupled.prediction", da.prediction == db.prediction);
  d.nums("decoupled.mpc_Q", da.mpc_Q, db.mpc_Q);
  d.nums("decoupled.mpc_R", da.mpc_R, db.mpc_R);
  d.same("decoupled.Nx", da.Nx == db.Nx);
  d.same("decoupled.Nu", da.Nu == db.Nu);
  d.num("decoupled.alpha_min", da.alpha_min, db.alpha_min);
  d.num("decoupled.alpha_max", da.alpha_max, db.alpha_max);
  d.num("decoupled.dalpha_max", da.dalpha_max, db.dalpha_max);
  d.same("decoupled.state", da.state == db.state);
  d.nums("decoupled.observer_Q", da.observer_Q, db.observer_Q);
  d.nums("decoupled.observer_R", da.observer_R, db.observer_R);
  exp_compare_steps(d, "theta1_reference", a.theta1_reference, b.theta1_reference);
  exp_compare_steps(d, "theta2_reference", a.theta2_reference, b.theta2_reference);
  return d.report();
}

/// A spec as the reader builds it before any optional key: name, duration and the design Ts.
ExperimentSpec exp_base_spec(const std::string& name, double duration, double Ts = 0.02) {
  ExperimentSpec s;
  s.name = name;
  s.duration = duration;
  s.Ts = Ts;
  s.attitude.Ts = s.lqt.Ts = s.decoupled.attitude.Ts = Ts;
  return s;
}

tiltctl::Result<ExperimentSpec> exp_parse(const std::string& text) {
  return tiltctl::io::parse_experiment(text, "inline.toml");
}

/// A valid decoupled experiment; the error tests append to it or replace a line of it.
const char* const kExpValid =
    "[experiment]\n"                 // 1
    "name = \"ok\"\n"                // 2
    "duration = 5\n"                 // 3
    "\n"                             // 4
    "[plant]\n"                      // 5
    "parameters = \"identified\"\n"  // 6
    "\n"                             // 7
    "[controller]\n"                 // 8
    "type = \"decoupled\"\n";        // 9

/// kExpValid with the line holding `old` replaced by `line`.
std::string exp_with(const std::string& old, const std::string& line) {
  std::string text = kExpValid;
  const std::size_t at = text.find(old);
  REQUIRE(at != std::string::npos);
  text.replace(at, old.size(), line);
  return text;
}

/// The message of a failed parse (and checks that it is one line starting with the source).
std::string exp_error(const tiltctl::Result<ExperimentSpec>& r, const std::string& source) {
  if (r.ok()) {
    FAIL_CHECK("the text parsed, but an error was expected");
    return {};
  }
  CHECK(r.status() == Status::InvalidArgument);
  const std::string m = r.message();
  CHECK(m.rfind(source + ":", 0) == 0);
  CHECK(m.find('\n') == std::string::npos);
  return m;
}

}  // namespace

TEST_CASE("experiment files: every key is read and converted (decoupled)",
          "[io][experiment_file]") {
  const auto r = tiltctl::io::read_experiment_file(exp_data("full_decoupled.toml"));
  INFO(r.message());
  REQUIRE(r.ok());

  ExperimentSpec e = exp_base_spec("full-decoupled_1", 12.5, 0.01);
  e.description = "every key, decoupled controller";
  e.substeps = 7;
  e.seed = 42;
  auto& p = e.plant.p;
  p = tiltctl::bench::calculated_parameters<double>();
  for (auto& s : p.servo) s.omega_n *= 2.0;  // servo_speed = 2
  p.a41 = 12.5;
  p.c = 3.0;
  p.mu4 = 0.5;
  p.mu1 = 0.25;
  p.mu2 = 0.125;
  p.b2 = 0.9;
  p.e_tilt = {3.5, 4.0};
  p.L = {11.0, 13.0};
  p.f_min = {0.5, 0.6};
  p.f_max = {2.0, 2.5};
  p.motor_pole = {9.0, 10.0};
  p.f_hover = 1.6;
  p.alpha_min = exp_rad(-5.0);
  p.alpha_max = exp_rad(25.0);
  e.plant.options.tilt = TiltActuator::Ideal;
  e.plant.options.lateral = LateralResponse::ThirdOrderFit;
  e.plant.options.motor_lag = true;
  e.plant.options.clamp_tilt = false;
  e.plant.options.clamp_thrust = false;
  e.initial_state = tiltctl::bench::hover_state(e.plant);  // thrusts at the overridden 1.6 N
  e.initial_state(tiltctl::bench::kPlantTheta1) = exp_rad(10.0);
  e.initial_state(tiltctl::bench::kPlantTheta2) = exp_rad(-5.0);
  e.initial_state(tiltctl::bench::kPlantTheta4) = exp_rad(15.0);
  e.initial_state(tiltctl::bench::kPlantTheta1Dot) = exp_rad(1.0);
  e.initial_state(tiltctl::bench::kPlantTheta2Dot) = exp_rad(-2.0);
  e.initial_state(tiltctl::bench::kPlantTheta4Dot) = exp_rad(3.0);
  e.sensors.encoder_counts_per_rev = 2000;
  e.sensors.theta4_noise = exp_rad(0.5);
  e.sensors.theta4_bias = exp_rad(-0.25);
  e.sensors.gyro_noise = exp_rad(0.75);
  e.sensors.gyro_bias = exp_rad(0.1);
  e.controller = ControllerKind::Decoupled;
  e.design_parameters = tiltctl::bench::lqt_design_parameters<double>();
  auto& d = e.decoupled;
  d.attitude.Q = {1.5, 0.25};
  d.attitude.R = {0.3, 0.4};
  d.altitude_Q = {2.0, 1.5, 0.2};
  d.altitude_R = {0.6, 0.8};
  d.prediction = LateralPrediction::WithoutTiltDynamics;
  d.mpc_Q = {5.0, 0.01};
  d.mpc_R = {1.0, 2.0};
  d.Nx = 12;
  d.Nu = 4;
  d.alpha_min = exp_rad(-2.0);
  d.alpha_max = exp_rad(18.0);
  d.dalpha_max = exp_rad(1.5);
  d.state = StateSource::Measured;
  d.observer_Q = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  d.observer_R = {0.5, 1, 1.5, 2, 2.5, 3};
  e.theta1_reference = {{0.0, 0.0}, {2.5, exp_rad(10.0)}, {7.0, exp_rad(-20.0)}};
  e.theta2_reference = {{1.0, exp_rad(20.0)}};

  CHECK(exp_spec_difference(r.value(), e) == "");
  // The conversions themselves, spelled out: 25 deg is 0.436 rad, 1.6 N hover on both motors.
  CHECK(r.value().plant.p.alpha_max == Approx(0.4363323129985824).epsilon(1e-15));
  CHECK(r.value().initial_state(tiltctl::bench::kPlantF1) == 1.6);
  CHECK(r.value().initial_state(tiltctl::bench::kPlantF2) == 1.6);
  CHECK(r.value().decoupled.dalpha_max == Approx(0.02617993877991494).epsilon(1e-15));
}

TEST_CASE("experiment files: the LQT and attitude LQR keys", "[io][experiment_file]") {
  SECTION("lqt_tilt: Q [8], R [4], design on lqt_design by default, tilting") {
    const auto r = tiltctl::io::read_experiment_file(exp_data("full_lqt_tilt.toml"));
    INFO(r.message());
    REQUIRE(r.ok());
    ExperimentSpec e = exp_base_spec("lqt_tilt_keys", 5.0);
    e.controller = ControllerKind::LqtTilt;
    e.design_parameters = tiltctl::bench::lqt_design_parameters<double>();
    e.lqt.tilting = true;
    e.lqt.Q = {0.2, 0.9, 0.4, 0.09, 0.6, 0.2, 0.4, 0.3};
    e.lqt.R = {2.0, 3.0, 0.5, 0.25};
    e.theta1_reference = {{0.0, exp_rad(5.0)}};
    CHECK(exp_spec_difference(r.value(), e) == "");
  }
  SECTION("lqt_fixed: R [2] sets the thrust weights only, not tilting") {
    const auto r = tiltctl::io::read_experiment_file(exp_data("full_lqt_fixed.toml"));
    INFO(r.message());
    REQUIRE(r.ok());
    ExperimentSpec e = exp_base_spec("lqt_fixed_keys", 5.0);
    e.plant.p = tiltctl::bench::lqt_design_parameters<double>();
    e.initial_state = tiltctl::bench::hover_state(e.plant);
    e.controller = ControllerKind::LqtFixed;
    e.design_parameters = tiltctl::bench::identified_parameters<double>();
    e.lqt.tilting = false;
    e.lqt.Q = {1, 2, 3, 4, 5, 6, 7, 8};
    e.lqt.R = {0.5, 0.75, 0.2, 0.2};  // the tilt entries keep their defaults (unused)
    CHECK(exp_spec_difference(r.value(), e) == "");
  }
  SECTION("attitude_lqr: Q [2], R [2], designed at the experiment's Ts") {
    const auto r = tiltctl::io::read_experiment_file(exp_data("full_attitude_lqr.toml"));
    INFO(r.message());
    REQUIRE(r.ok());
    ExperimentSpec e = exp_base_spec("attitude_keys", 3.0, 0.05);
    e.plant.options.tilt = TiltActuator::Ideal;
    e.controller = ControllerKind::AttitudeLqr;
    e.attitude.Q = {2.0, 0.5};
    e.attitude.R = {0.1, 0.3};
    CHECK(exp_spec_difference(r.value(), e) == "");
    CHECK(r.value().attitude.Ts == 0.05);
  }
}

TEST_CASE("experiment files: defaults of the optional keys", "[io][experiment_file]") {
  const auto r = tiltctl::io::read_experiment_file(exp_data("minimal.toml"));
  INFO(r.message());
  REQUIRE(r.ok());
  const ExperimentSpec& s = r.value();
  CHECK(exp_spec_difference(s, exp_base_spec("minimal", 20.0)) == "");
  // The documented defaults, one by one.
  CHECK(s.description.empty());
  CHECK(s.Ts == 0.02);
  CHECK(s.substeps == 20);
  CHECK(s.seed == 1u);
  CHECK(s.plant.options.tilt == TiltActuator::Servo);
  CHECK(s.plant.options.lateral == LateralResponse::Physical);
  CHECK_FALSE(s.plant.options.motor_lag);
  CHECK(s.plant.options.clamp_tilt);
  CHECK(s.plant.options.clamp_thrust);
  CHECK(s.plant.p.servo[0].omega_n ==
        tiltctl::bench::identified_parameters<double>().servo[0].omega_n);
  CHECK(s.sensors.encoder_counts_per_rev == 4000);
  CHECK(s.sensors.theta4_noise == 0.0);
  CHECK(s.sensors.gyro_noise == 0.0);
  CHECK(s.initial_state == tiltctl::bench::hover_state(s.plant));
  CHECK(s.design_parameters.a41 == tiltctl::bench::identified_parameters<double>().a41);
  CHECK(s.decoupled.prediction == LateralPrediction::WithTiltDynamics);
  CHECK(s.decoupled.state == StateSource::Observer);
  CHECK(s.decoupled.Nx == 18);
  CHECK(s.decoupled.Nu == 6);
  CHECK(s.decoupled.mpc_Q == std::array<double, 2>{{3.0, 0.4}});
  CHECK(std::isinf(s.decoupled.dalpha_max));
  CHECK(s.theta1_reference.empty());
  CHECK(s.theta2_reference.empty());

  SECTION("design_parameters default to lqt_design for the LQT controllers only") {
    for (const char* type : {"lqt_fixed", "lqt_tilt"}) {
      const auto q =
          exp_parse(exp_with("type = \"decoupled\"", std::string("type = \"") + type + "\""));
      INFO(q.message());
      REQUIRE(q.ok());
      CHECK(q.value().design_parameters.b2 == tiltctl::bench::lqt_design_parameters<double>().b2);
      CHECK(q.value().design_parameters.b2 != tiltctl::bench::identified_parameters<double>().b2);
      CHECK(q.value().lqt.tilting == (std::string(type) == "lqt_tilt"));
    }
  }
  SECTION("an empty reference list is no reference; servo_speed scales the plant only") {
    const auto q = exp_parse(std::string(kExpValid) + "[reference]\ntheta1_deg = []\n");
    REQUIRE(q.ok());
    CHECK(q.value().theta1_reference.empty());
    const auto fast = exp_parse(
        exp_with("parameters = \"identified\"", "parameters = \"identified\"\nservo_speed = 0.5"));
    REQUIRE(fast.ok());
    const auto id = tiltctl::bench::identified_parameters<double>();
    CHECK(fast.value().plant.p.servo[1].wn2() == Approx(0.25 * id.servo[1].wn2()));
    CHECK(fast.value().plant.p.servo[1].two_zeta_wn() == Approx(0.5 * id.servo[1].two_zeta_wn()));
    CHECK(fast.value().plant.p.servo[1].zeta == id.servo[1].zeta);
    CHECK(fast.value().design_parameters.servo[1].omega_n == id.servo[1].omega_n);
  }
}

TEST_CASE("experiment files: the error fixtures name file, line, column and key",
          "[io][experiment_file]") {
  struct Case {
    const char* file;
    const char* expected;  // after "<path>/"
  };
  const Case cases[] = {
      {"bad_unknown_controller.toml",
       "bad_unknown_controller.toml:10:8: key \"controller.type\": must be \"attitude_lqr\", "
       "\"lqt_fixed\", \"lqt_tilt\" or \"decoupled\", found \"pid\""},
      {"bad_horizon_zero.toml",
       "bad_horizon_zero.toml:11:11: key \"controller.horizon\": value 0 must be in [1, 500]"},
      {"bad_ts.toml", "bad_ts.toml:4:6: key \"experiment.Ts\": value 0 must be > 0 [s]"},
      {"bad_missing_parameters.toml",
       "bad_missing_parameters.toml:6:1: key \"plant.parameters\": missing; give \"identified\", "
       "\"calculated\" or \"lqt_design\" (required)"},
      {"bad_missing_duration.toml",
       "bad_missing_duration.toml:1:1: key \"experiment.duration\": missing; give"},
      {"bad_unknown_key.toml",
       "bad_unknown_key.toml:8:1: key \"plant.servo_sped\": unknown key; the keys allowed here "
       "are parameters, tilt, lateral"},
      {"bad_type.toml",
       "bad_type.toml:3:12: key \"experiment.duration\": expected a number, found a string"},
      {"bad_control_horizon.toml",
       "bad_control_horizon.toml:12:19: key \"controller.control_horizon\": control_horizon = 8 "
       "is above horizon = 6"},
      {"bad_unsorted_reference.toml",
       "bad_unsorted_reference.toml:13:41: key \"reference.theta1_deg[3]\": time 5 s is not "
       "after the previous step's 10 s"},
      {"bad_other_type_key.toml",
       "bad_other_type_key.toml:11:1: key \"controller.horizon\": only for type = \"decoupled\" "
       "(type is \"lqt_tilt\")"},
  };
  for (const Case& c : cases) {
    INFO(c.file);
    const std::string path = exp_data(c.file);
    const std::string m = exp_error(tiltctl::io::read_experiment_file(path), path);
    const std::string expected = exp_data(c.expected);
    CHECK(m.substr(0, expected.size()) == expected);
  }
  const std::string missing = exp_data("no_such_file.toml");
  const auto r = tiltctl::io::read_experiment_file(missing);
  CHECK(exp_error(r, missing).find("cannot open file") != std::string::npos);
}

TEST_CASE("experiment files: only regular files within the cap are read", "[io][experiment_file]") {
  CHECK(exp_error(tiltctl::io::read_experiment_file("/dev/zero"), "/dev/zero") ==
        "/dev/zero: not a regular file (a character device); give a regular file");
  const std::string big = (std::filesystem::temp_directory_path() /
                           ("tiltctl_exp_big_" + std::to_string(::getpid()) + ".toml"))
                              .string();
  {
    std::ofstream(big) << "";
  }
  // A sparse file one byte above the cap: refused by its size, nothing read.
  const auto cap = static_cast<off_t>(tiltctl::io::kExperimentFileLimit.max_bytes);
  REQUIRE(::truncate(big.c_str(), cap + 1) == 0);
  CHECK(exp_error(tiltctl::io::read_experiment_file(big), big) ==
        big + ": 1.00 MiB (1048577 bytes) is above the 1 MiB cap for experiment files");
  std::remove(big.c_str());
}

TEST_CASE("experiment files: ranges, types and structure are checked", "[io][experiment_file]") {
  struct Case {
    std::string text;
    const char* expected;  // after "inline.toml:"
  };
  const std::string v = kExpValid;
  const Case cases[] = {
      // [experiment]
      {exp_with("name = \"ok\"", "name = \"a b\""),
       "2:8: key \"experiment.name\": \"a b\" is not a name; give"},
      {exp_with("name = \"ok\"", "name = 7"),
       "2:8: key \"experiment.name\": expected a string, found an integer"},
      {exp_with("duration = 5", "duration = 0"),
       "3:12: key \"experiment.duration\": value 0 must be in (0, 3600] [s]"},
      {exp_with("duration = 5", "duration = 3601"),
       "3:12: key \"experiment.duration\": value 3601"},
      {exp_with("duration = 5", "duration = 5\nTs = -0.02"),
       "4:6: key \"experiment.Ts\": value -0.02 must be > 0 [s]"},
      {exp_with("duration = 5", "duration = 5\nTs = 6.0"),
       "4:6: key \"experiment.Ts\": Ts = 6 s is longer than duration"},
      {exp_with("duration = 5", "duration = 5\nTs = 1e-7"),
       "4:6: key \"experiment.Ts\": duration / Ts"},
      {exp_with("duration = 5", "duration = 5\nsubsteps = 2.5"),
       "4:12: key \"experiment.substeps\": expected an integer, found a float"},
      {exp_with("duration = 5", "duration = 5\nsubsteps = 0"),
       "4:12: key \"experiment.substeps\": value 0 must be in [1, 1000]"},
      {exp_with("duration = 5", "duration = 5\nseed = -1"),
       "4:8: key \"experiment.seed\": value -1 must be in [0, "},
      // The description is printed: the rule of a vehicle's name (io/detail/display_text.hpp).
      {exp_with("duration = 5", "duration = 5\ndescription = \"a\\nb\""),
       "4:15: key \"experiment.description\": has a line break (\\x0a) at byte 2; give one line "
       "of printable text, at most 500 bytes"},
      {exp_with("duration = 5", "duration = 5\ndescription = \"a\\u001b[2Jb\""),
       "4:15: key \"experiment.description\": has a control character (\\x1b) at byte 2"},
      {exp_with("duration = 5", "duration = 5\ndescription = \"a\\u009bb\""),
       "4:15: key \"experiment.description\": has a control character (\\u009b) at byte 2"},
      {exp_with("duration = 5", "duration = 5\ndescription = \"a\\u202eb\""),
       "4:15: key \"experiment.description\": has a bidirectional control (\\u202e) at byte 2"},
      {exp_with("duration = 5", "duration = 5\ndescription = \"" + std::string(501, 'x') + "\""),
       "4:15: key \"experiment.description\": is 501 bytes long; give one line"},
      // [plant]
      {exp_with("parameters = \"identified\"", "parameters = \"measured\""),
       "6:14: key \"plant.parameters\": must be \"identified\", \"calculated\" or \"lqt_design\", "
       "found \"measured\""},
      {exp_with("parameters = \"identified\"", "parameters = \"identified\"\ntilt = \"fast\""),
       "7:8: key \"plant.tilt\": must be \"ideal\" or \"servo\", found \"fast\""},
      {exp_with("parameters = \"identified\"", "parameters = \"identified\"\nmotor_lag = 1"),
       "7:13: key \"plant.motor_lag\": expected a boolean (true or false), found an integer"},
      {exp_with("parameters = \"identified\"", "parameters = \"identified\"\nservo_speed = 0"),
       "7:15: key \"plant.servo_speed\": value 0 must be > 0"},
      {exp_with("parameters = \"identified\"", "parameters = \"identified\"\nmu1 = -0.1"),
       "7:7: key \"plant.mu1\": value -0.1 must be >= 0 [1/s]"},
      {exp_with("parameters = \"identified\"", "parameters = \"identified\"\nL = [1.0]"),
       "7:5: key \"plant.L\": expected an array of 2 numbers, found 1 entries"},
      {exp_with("parameters = \"identified\"", "parameters = \"identified\"\ne_tilt = [1.0, 0.0]"),
       "7:16: key \"plant.e_tilt[2]\": value 0 must be > 0 [rad/s^2 per rad]"},
      {exp_with("parameters = \"identified\"", "parameters = \"identified\"\nf_max = [2.0, 0.1]"),
       "7:9: key \"plant.f_max\": motor 2: f_min = "},
      {exp_with("parameters = \"identified\"", "parameters = \"identified\"\nalpha_max_deg = -1.0"),
       "7:17: key \"plant.alpha_max_deg\": the tilt excursion [0, -1] deg form an empty interval"},
      {exp_with("parameters = \"identified\"",
                "parameters = \"identified\"\nalpha_min_deg = -95.0"),
       "7:17: key \"plant.alpha_min_deg\": value -95 must be in [-90, 90] [deg]"},
      {exp_with("parameters = \"identified\"", "parameters = \"identified\"\nb2 = inf"),
       "7:6: key \"plant.b2\": must be finite"},
      // [initial], [sensors]
      {v + "[initial]\ntheta2_deg = 200.0\n",
       "11:14: key \"initial.theta2_deg\": value 200 must be in [-180, 180] [deg]"},
      {v + "[initial]\ntheta5_deg = 1.0\n", "11:1: key \"initial.theta5_deg\": unknown key"},
      {v + "[sensors]\ngyro_noise_dps = -1\n",
       "11:18: key \"sensors.gyro_noise_dps\": value -1 must be >= 0 [deg/s]"},
      {v + "[sensors]\nencoder_counts_per_rev = -4\n",
       "11:26: key \"sensors.encoder_counts_per_rev\": value -4 must be in [0, 1000000000]"},
      // [controller]
      {exp_with("type = \"decoupled\"", "design_parameters = \"identified\""),
       "8:1: key \"controller.type\": missing; give \"attitude_lqr\", \"lqt_fixed\", \"lqt_tilt\" "
       "or \"decoupled\" (required)"},
      {v + "Q = [1, 2]\n",
       "10:1: key \"controller.Q\": only for type = \"attitude_lqr\", \"lqt_fixed\" or "
       "\"lqt_tilt\""},
      {v + "horizon_length = 3\n",
       "10:1: key \"controller.horizon_length\": unknown key; the keys allowed here (type = "
       "\"decoupled\") are type, design_parameters, attitude_Q"},
      {v + "mpc_R = [0.2, 0.0]\n",
       "10:15: key \"controller.mpc_R[2]\": value 0 must be > 0; give 2 weights > 0"},
      {v + "mpc_Q = [-1, 0.4]\n", "10:10: key \"controller.mpc_Q[1]\": value -1 must be >= 0"},
      {v + "observer_R = [1, 1, 1, 1, 1]\n",
       "10:14: key \"controller.observer_R\": expected an array of 6 numbers, found 5 entries"},
      {v + "horizon = 4\n",
       "10:11: key \"controller.horizon\": control_horizon = 6 is above horizon = 4"},
      {v + "horizon = 501\n", "10:11: key \"controller.horizon\": value 501 must be in [1, 500]"},
      {v + "control_horizon = 0\n",
       "10:19: key \"controller.control_horizon\": value 0 must be in [1, 500]"},
      {v + "tilt_min_deg = 25.0\n",
       "10:16: key \"controller.tilt_min_deg\": the tilt limits [25, 20.002] deg form an empty "
       "interval"},
      {v + "tilt_rate_max_deg = 0\n",
       "10:21: key \"controller.tilt_rate_max_deg\": value 0 must be > 0 [deg]"},
      {v + "prediction = \"eq8_16\"\n",
       "10:14: key \"controller.prediction\": must be \"eq8_14\" or \"eq8_10\", found \"eq8_16\""},
      {v + "state = \"estimated\"\n",
       "10:9: key \"controller.state\": must be \"observer\", \"observer_predictor\" or "
       "\"measured\", found \"estimated\""},
      {exp_with("type = \"decoupled\"", "type = \"lqt_fixed\"\nR = [1, 1, 0.2, 0.2]"),
       "10:5: key \"controller.R\": expected an array of 2 numbers, found 4 entries"},
      {exp_with("type = \"decoupled\"", "type = \"lqt_tilt\"\nmpc_Q = [1, 1]"),
       "10:1: key \"controller.mpc_Q\": only for type = \"decoupled\" (type is \"lqt_tilt\")"},
      {exp_with("type = \"decoupled\"", "type = \"attitude_lqr\"\nQ = [1, 1, 1]"),
       "10:5: key \"controller.Q\": expected an array of 2 numbers, found 3 entries"},
      // [reference]
      {v + "[reference]\ntheta1_deg = [[-1.0, 0.0]]\n",
       "11:15: key \"reference.theta1_deg[1]\": time -1 s must be >= 0"},
      {v + "[reference]\ntheta1_deg = [[0.0, 0.0], [0.0, 1.0]]\n",
       "11:27: key \"reference.theta1_deg[2]\": time 0 s is not after"},
      {v + "[reference]\ntheta2_deg = [[0.0, 1.0, 2.0]]\n",
       "11:15: key \"reference.theta2_deg[1]\": expected an array of 2 numbers, found 3 entries"},
      {v + "[reference]\ntheta2_deg = [[0.0, \"up\"]]\n",
       "11:21: key \"reference.theta2_deg[1][2]\": expected a number, found a string"},
      {v + "[reference]\ntheta2_deg = 10.0\n",
       "11:14: key \"reference.theta2_deg\": expected an array of steps"},
      {v + "[reference]\ntheta4_deg = [[0.0, 1.0]]\n",
       "11:1: key \"reference.theta4_deg\": unknown key; the keys allowed here are theta1_deg, "
       "theta2_deg"},
      {exp_with("type = \"decoupled\"",
                "type = \"attitude_lqr\"\n[reference]\ntheta1_deg = [[0, 1]]"),
       "11:1: key \"reference.theta1_deg\": type = \"attitude_lqr\" tracks no reference"},
      // structure
      {v + "[output]\ndir = \"out\"\n",
       "10:2: key \"output\": unknown key; the keys allowed here are experiment, plant, initial, "
       "sensors, controller, reference"},
      {"plant = 3\n", "1:1: key \"experiment\": missing"},  // [experiment] is looked for first
      {"plant = 3\n" + exp_with("[plant]\nparameters = \"identified\"", ""),
       "1:9: key \"plant\": expected a [plant] table, found an integer"},
      {exp_with("[controller]\ntype = \"decoupled\"", ""),
       "1:1: key \"controller\": missing; the file needs a [controller] table"},
      {"", "1:1: key \"experiment\": missing; the file needs a [experiment] table"},
      {v + "[plant.extra]\n", "10:8: key \"plant.extra\": unknown key"},
      {v + "x = [1,\n", "10:9: TOML syntax error"},
      {v + "\xc3\xa9 = 1\n", "10:1: TOML syntax error: non-ASCII character"},
      // A quote that cannot begin a string (toml++ scans it as part of a bare value): the
      // non-ASCII bytes after it are refused before toml++'s Unicode test sees them.
      {v + "a = 13.5x\"\xef\xbb\xbb\"\n", "10:11: TOML syntax error: non-ASCII character"},
      {v + "x = \"a\" \"\xc3\xa9\"\n", "10:10: TOML syntax error: non-ASCII character"},
      {v + "a = 13.\"\xef\xbb\xbb\"\n", "10:9: TOML syntax error: non-ASCII character"},
      {v + "a = [1,\n 13.\"\xef\xbb\xbb\"]\n", "11:6: TOML syntax error: non-ASCII character"},
      {v + "a = [1, 31='\xd0\x91']\n", "10:13: TOML syntax error: non-ASCII character"},
  };
  for (const Case& c : cases) {
    INFO(c.text);
    const std::string m = exp_error(exp_parse(c.text), "inline.toml");
    const std::string expected = std::string("inline.toml:") + c.expected;
    CHECK(m.substr(0, expected.size()) == expected);
  }
}

TEST_CASE("experiment files: controller_type_name spells what the reader accepts",
          "[io][experiment_file]") {
  for (const ControllerKind kind : {ControllerKind::AttitudeLqr, ControllerKind::LqtFixed,
                                    ControllerKind::LqtTilt, ControllerKind::Decoupled}) {
    const std::string name = tiltctl::io::controller_type_name(kind);
    INFO(name);
    const auto r = exp_parse(exp_with("type = \"decoupled\"", "type = \"" + name + "\""));
    REQUIRE(r.ok());
    CHECK(r.value().controller == kind);
  }
}

TEST_CASE("experiment files: the thesis reproduction files say what their comments claim",
          "[io][experiment_file]") {
  struct Claim {
    const char* file;
    ControllerKind controller;
    double duration;
    TiltActuator tilt;
    LateralResponse lateral;
    double theta1_final_deg;  // last θ1 reference step
    double theta2_final_deg;
  };
  const Claim claims[] = {
      {"sec7_2_2_attitude_lqr.toml", ControllerKind::AttitudeLqr, 10, TiltActuator::Ideal,
       LateralResponse::Physical, 0, 0},
      {"sec7_3_3_lqt_fixed.toml", ControllerKind::LqtFixed, 20, TiltActuator::Ideal,
       LateralResponse::Physical, 10, 18.7},
      {"sec7_3_3_lqt_tilt.toml", ControllerKind::LqtTilt, 20, TiltActuator::Servo,
       LateralResponse::Physical, 10, 18.7},
      {"sec8_5_1_case1.toml", ControllerKind::Decoupled, 30, TiltActuator::Ideal,
       LateralResponse::Physical, 30, 0},
      {"sec8_5_1_case2.toml", ControllerKind::Decoupled, 30, TiltActuator::Ideal,
       LateralResponse::ThirdOrderFit, 30, 0},
      {"sec8_5_1_case3.toml", ControllerKind::Decoupled, 30, TiltActuator::Servo,
       LateralResponse::Physical, 30, 0},
      {"sec8_5_2_mpc_full.toml", ControllerKind::Decoupled, 20, TiltActuator::Servo,
       LateralResponse::Physical, 10, 20},
  };
  const auto identified = tiltctl::bench::identified_parameters<double>();
  for (const Claim& c : claims) {
    INFO(c.file);
    const auto r = tiltctl::io::read_experiment_file(exp_reproduction(c.file));
    INFO(r.message());
    REQUIRE(r.ok());
    const ExperimentSpec& s = r.value();
    CHECK(s.name + ".toml" == c.file);  // the outputs are named after the file
    CHECK_FALSE(s.description.empty());
    CHECK(s.controller == c.controller);
    CHECK(s.duration == c.duration);
    CHECK(s.Ts == 0.02);
    CHECK(s.seed == 1u);
    CHECK(s.plant.options.tilt == c.tilt);
    CHECK(s.plant.options.lateral == c.lateral);
    CHECK(s.plant.p.a41 == identified.a41);  // every experiment simulates the identified bench
    CHECK(s.sensors.encoder_counts_per_rev == 4000);
    CHECK(s.sensors.theta4_noise == Approx(exp_rad(0.5)));
    CHECK(s.sensors.gyro_noise == Approx(exp_rad(0.5)));
    const double th1 = s.theta1_reference.empty() ? 0.0 : s.theta1_reference.back().value;
    const double th2 = s.theta2_reference.empty() ? 0.0 : s.theta2_reference.back().value;
    CHECK(th1 == Approx(exp_rad(c.theta1_final_deg)).margin(1e-15));
    CHECK(th2 == Approx(exp_rad(c.theta2_final_deg)).margin(1e-15));
    const bool lqt =
        c.controller == ControllerKind::LqtFixed || c.controller == ControllerKind::LqtTilt;
    const auto design = lqt ? tiltctl::bench::lqt_design_parameters<double>() : identified;
    CHECK(s.design_parameters.b2 == design.b2);
    CHECK(s.design_parameters.a41 == design.a41);
  }
  SECTION(
      "§7.2.2 starts 7° off (Fig 7.1); §8.5.1 uses eq 8.10, measured states, Q [5 0.01], 12/6") {
    const auto att =
        tiltctl::io::read_experiment_file(exp_reproduction("sec7_2_2_attitude_lqr.toml"));
    REQUIRE(att.ok());
    CHECK(att.value().initial_state(tiltctl::bench::kPlantTheta4) == Approx(exp_rad(7.0)));
    CHECK(att.value().theta1_reference.empty());
    for (const char* f : {"sec8_5_1_case1.toml", "sec8_5_1_case2.toml", "sec8_5_1_case3.toml"}) {
      INFO(f);
      const auto r = tiltctl::io::read_experiment_file(exp_reproduction(f));
      REQUIRE(r.ok());
      const auto& d = r.value().decoupled;
      CHECK(d.prediction == LateralPrediction::WithoutTiltDynamics);
      CHECK(d.state == StateSource::Measured);
      CHECK(d.mpc_Q == std::array<double, 2>{{5.0, 0.01}});
      CHECK(d.mpc_R == std::array<double, 2>{{1.0, 1.0}});
      CHECK(d.Nx == 12);
      CHECK(d.Nu == 6);
      CHECK(d.alpha_min == 0.0);  // eq 8.34
      CHECK(d.alpha_max == 0.3491);
    }
    const auto full = tiltctl::io::read_experiment_file(exp_reproduction("sec8_5_2_mpc_full.toml"));
    REQUIRE(full.ok());
    const tiltctl::bench::DecoupledDesign defaults;  // §8.5.2
    CHECK(full.value().decoupled.prediction == defaults.prediction);
    CHECK(full.value().decoupled.state == StateSource::Observer);
    CHECK(full.value().decoupled.mpc_Q == defaults.mpc_Q);
    CHECK(full.value().decoupled.Nx == 18);
    CHECK(full.value().decoupled.Nu == 6);
    REQUIRE(full.value().theta1_reference.size() == 2);
    CHECK(full.value().theta1_reference[1].t == 10.0);
  }
}

TEST_CASE("experiment files: the decoupled controller's three state sources",
          "[io][experiment_file]") {
  const std::pair<const char*, tiltctl::bench::StateSource> sources[] = {
      {"observer", tiltctl::bench::StateSource::Observer},
      {"observer_predictor", tiltctl::bench::StateSource::ObserverPredictor},
      {"measured", tiltctl::bench::StateSource::Measured}};
  for (const auto& [name, source] : sources) {
    const auto r = exp_parse(std::string(kExpValid) + "state = \"" + name + "\"\n");
    INFO(r.message());
    REQUIRE(r.ok());
    CHECK(r.value().decoupled.state == source);
  }
}

TEST_CASE("experiment files: control characters are refused before toml++ sees them",
          "[io][experiment_file]") {
  // A NUL inside a string once led toml++ 3.3 into undefined behaviour (found by fuzzing);
  // TOML allows no control character other than tab anywhere.
  for (const std::string& bad : {std::string("\x01"), std::string(1, '\0'), std::string("\x7f")}) {
    const auto r = exp_parse(std::string(kExpValid) + "Q = [0\"." + bad + "\xd1\xb0\"]\n");
    CHECK_FALSE(r.ok());
    INFO(r.message());
    CHECK(std::string(r.message()).find(":10:9: TOML syntax error: control character") !=
          std::string::npos);
  }
  CHECK(exp_parse(std::string(kExpValid) + "# a tab\there\n").ok());
}

TEST_CASE("experiment files: non-ASCII text is accepted in strings and comments only",
          "[io][experiment_file]") {
  // toml++ 3.3 reaches unreachable code when its Unicode whitespace test meets some code
  // points outside strings (found by fuzzing), so those are refused first; TOML allows
  // non-ASCII bytes nowhere else anyway.
  const std::string theta_step = "\xce\xb8" "1 10\xc2\xb0 step";  // "θ1 10° step"
  const auto ok = exp_parse(
      exp_with("name = \"ok\"", "name = \"ok\"\ndescription = \"" + theta_step + "\"  # \xce\xb8"));
  INFO(ok.message());
  REQUIRE(ok.ok());
  CHECK(ok.value().description == theta_step);
  const auto quoted_key = exp_parse(exp_with("name = \"ok\"", "name = \"ok\"\n\"n\xc3\xa4me\" = 1"));
  CHECK_FALSE(quoted_key.ok());  // a quoted key is a string: it reaches the unknown-key check
  CHECK(std::string(quoted_key.message()).find("unknown key") != std::string::npos);
  // An empty array, an inline table and a multi-line array before the string change nothing.
  const auto after_arrays = exp_parse(exp_with(
      "name = \"ok\"", "name = \"ok\"\nx = []\ny = {a = [1, \"\xc3\xa9\"]}\nz = [\n 1,\n]\n"
                       "description = \"" + theta_step + "\""));
  CHECK(std::string(after_arrays.message()).find("unknown key") != std::string::npos);
  const auto dotted_key = exp_parse(exp_with("name = \"ok\"", "name = \"ok\"\nx.\"\xc3\xa9\" = 1"));
  CHECK(std::string(dotted_key.message()).find("unknown key") != std::string::npos);
}
