// The start-up check of loaded gains (trbc/app/gain_check.hpp): the designed gains loaded back
// give the DARE's closed-loop poles; zero gains give the open loops' closed forms; a negated
// attitude gain (positive feedback) is found unstable, its radius as the 2×2 characteristic
// polynomial gives it; each loop names its own files.
#include "trbc/app/gain_check.hpp"

#include "trbc/app/bench_app.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <cstdio>
#include <fstream>
#include <string>

#include <tiltctl/control/lqr.hpp>
#include <tiltctl/control/servo_lqt.hpp>

namespace test_gain_check {

namespace tb = tiltctl::bench;

/// Writes `M` as a gain file (one row per line, all digits) and returns its path.
std::string gc_write(const std::string& name, const Eigen::MatrixXd& M) {
  const std::string path = "/tmp/trbc_test_gain_check_" + name + ".txt";
  std::ofstream f(path);
  char buf[40];
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    for (Eigen::Index j = 0; j < M.cols(); ++j) {
      std::snprintf(buf, sizeof buf, "%.17g", M(i, j));
      f << (j ? " " : "") << buf;
    }
    f << "\n";
  }
  return path;
}

/// A configuration of controller `type` with the [gains] lines `gains`.
trbc::app::FirmwareConfig gc_config(const std::string& type, const std::string& gains) {
  const std::string text = "[experiment]\nname = \"t\"\nduration = 1.0\nTs = 0.02\n"
                           "[plant]\nparameters = \"identified\"\n"
                           "[controller]\ntype = \"" + type + "\"\n" +
                           (gains.empty() ? "" : "[gains]\n" + gains);
  auto r = trbc::app::parse_firmware_config(text, "cfg.toml");
  INFO((r.ok() ? "" : r.message()));
  REQUIRE(r.ok());
  return r.value();
}

/// The controller as trbc-bench runs it: designed, then the gain files applied.
tb::BenchController gc_controller(const trbc::app::FirmwareConfig& cfg) {
  auto c = tb::make_bench_controller(cfg.experiment);
  REQUIRE(c.ok());
  trbc::app::detail::apply_gain_overrides(cfg.gains, c.value());
  return c.value();
}

template <class V>
double gc_max_abs(const V& poles) {
  double r = 0;
  for (Eigen::Index i = 0; i < poles.size(); ++i) r = std::max(r, std::abs(poles(i)));
  return r;
}

}  // namespace test_gain_check

using namespace test_gain_check;

TEST_CASE("gain check: without gain files there is nothing to check", "[firmware][gain_check]") {
  for (const char* type : {"attitude_lqr", "lqt_fixed", "lqt_tilt", "decoupled"}) {
    const auto cfg = gc_config(type, "");
    CHECK(trbc::app::check_loaded_gains(cfg, gc_controller(cfg)).empty());
  }
}

TEST_CASE("gain check: the designed gains loaded back give the DARE's closed-loop poles",
          "[firmware][gain_check]") {
  const double Ts = 0.02;
  SECTION("attitude LQR") {
    const auto designed = gc_controller(gc_config("attitude_lqr", ""));
    const std::string f = gc_write("att", designed.attitude.law.K);
    const auto cfg = gc_config("attitude_lqr", "attitude_K = \"" + f + "\"\n");
    const auto loops = trbc::app::check_loaded_gains(cfg, gc_controller(cfg));
    REQUIRE(loops.size() == 1);
    CHECK(loops[0].loop == "attitude");
    CHECK(loops[0].files == f);
    const auto m = tb::attitude_model(cfg.experiment.design_parameters);
    const auto d = tiltctl::c2d_zoh(m.A, m.B, Ts).value();
    const auto lqr = tiltctl::design_lqr(d.A, d.B, tb::detail::diag_of(cfg.experiment.attitude.Q),
                                         tb::detail::diag_of(cfg.experiment.attitude.R));
    REQUIRE(lqr.ok());
    CHECK(loops[0].spectral_radius == Approx(gc_max_abs(lqr.value().closed_loop_poles)).epsilon(1e-9));
    CHECK(loops[0].stable());
    std::remove(f.c_str());
  }
  SECTION("LQT with tilting rotors") {
    const auto designed = gc_controller(gc_config("lqt_tilt", ""));
    const std::string fi = gc_write("lqt_i", designed.lqt_tilt.law.K_i);
    const std::string fx = gc_write("lqt_x", designed.lqt_tilt.law.K_x);
    const auto cfg =
        gc_config("lqt_tilt", "lqt_K_i = \"" + fi + "\"\nlqt_K_x = \"" + fx + "\"\n");
    const auto loops = trbc::app::check_loaded_gains(cfg, gc_controller(cfg));
    REQUIRE(loops.size() == 1);
    CHECK(loops[0].loop == "LQT");
    CHECK(loops[0].files == fi + ", " + fx);
    const auto m = tb::lqt_design_model(cfg.experiment.design_parameters, true);
    const auto g = tiltctl::design_servo_lqt(m.A, m.B, m.C, tb::detail::diag_of(cfg.experiment.lqt.Q),
                                             tb::detail::diag_of(cfg.experiment.lqt.R), Ts);
    REQUIRE(g.ok());
    CHECK(loops[0].spectral_radius == Approx(gc_max_abs(g.value().closed_loop_poles)).epsilon(1e-9));
    CHECK(loops[0].stable());
    std::remove(fi.c_str());
    std::remove(fx.c_str());
  }
  SECTION("decoupled: the altitude loop") {
    const auto designed = gc_controller(gc_config("decoupled", ""));
    const std::string fi = gc_write("alt_i", designed.decoupled.altitude.K_i);
    const std::string fx = gc_write("alt_x", designed.decoupled.altitude.K_x);
    const auto cfg =
        gc_config("decoupled", "altitude_K_i = \"" + fi + "\"\naltitude_K_x = \"" + fx + "\"\n");
    const auto loops = trbc::app::check_loaded_gains(cfg, gc_controller(cfg));
    REQUIRE(loops.size() == 1);
    CHECK(loops[0].loop == "altitude");
    const auto m = tb::altitude_model(cfg.experiment.design_parameters);
    const auto g = tiltctl::design_servo_lqt(m.A, m.B, m.C,
                                             tb::detail::diag_of(cfg.experiment.decoupled.altitude_Q),
                                             tb::detail::diag_of(cfg.experiment.decoupled.altitude_R), Ts);
    REQUIRE(g.ok());
    CHECK(loops[0].spectral_radius == Approx(gc_max_abs(g.value().closed_loop_poles)).epsilon(1e-9));
    std::remove(fi.c_str());
    std::remove(fx.c_str());
  }
}

TEST_CASE("gain check: zero gains leave the open loops, as their closed forms say",
          "[firmware][gain_check]") {
  const double Ts = 0.02;
  const std::string f2x2 = gc_write("zero2x2", Eigen::MatrixXd::Zero(2, 2));
  const std::string f2x1 = gc_write("zero2x1", Eigen::MatrixXd::Zero(2, 1));
  const auto cfg = gc_config("decoupled", "attitude_K = \"" + f2x2 + "\"\naltitude_K_i = \"" +
                                              f2x1 + "\"\naltitude_K_x = \"" + f2x2 + "\"\n");
  const auto loops = trbc::app::check_loaded_gains(cfg, gc_controller(cfg));
  REQUIRE(loops.size() == 2);
  // Attitude: θ̈4 = −c θ4 − μ4 θ̇4 is an underdamped pendulum (c > μ4²/4): poles
  // −μ4/2 ± iω, so |e^{s Ts}| = e^{−μ4 Ts / 2}.
  const auto& p = cfg.experiment.design_parameters;
  REQUIRE(p.c > p.mu4 * p.mu4 / 4);
  CHECK(loops[0].loop == "attitude");
  CHECK(loops[0].files == f2x2);
  CHECK(loops[0].spectral_radius == Approx(std::exp(-p.mu4 * Ts / 2)).epsilon(1e-12));
  CHECK(loops[0].stable());
  // Altitude: the integrator and θ2's free joint (s = 0, twice) map to 1, the friction pole
  // to e^{−μ2 Ts}: radius 1, not stable.
  CHECK(loops[1].loop == "altitude");
  CHECK(loops[1].files == f2x1 + ", " + f2x2);
  CHECK(loops[1].spectral_radius == Approx(1.0).epsilon(1e-9));
  CHECK_FALSE(loops[1].stable());
  REQUIRE(trbc::app::first_unstable(loops) == &loops[1]);
  const std::string msg = trbc::app::unstable_gain_message(loops[1]);
  CHECK(msg.find(f2x1) != std::string::npos);
  CHECK(msg.find("altitude loop") != std::string::npos);
  CHECK(msg.find("spectral radius 1") != std::string::npos);
  std::remove(f2x2.c_str());
  std::remove(f2x1.c_str());
}

TEST_CASE("gain check: a negated attitude gain (positive feedback) is unstable",
          "[firmware][gain_check]") {
  const double Ts = 0.02;
  const auto designed = gc_controller(gc_config("attitude_lqr", ""));
  const Eigen::Matrix2d K = -designed.attitude.law.K;
  const std::string f = gc_write("neg", K);
  const auto cfg = gc_config("attitude_lqr", "attitude_K = \"" + f + "\"\n");
  const auto loops = trbc::app::check_loaded_gains(cfg, gc_controller(cfg));
  REQUIRE(loops.size() == 1);
  // The reference: the roots of λ² − tr(M) λ + det(M) of M = Ad − Bd K.
  const auto m = tb::attitude_model(cfg.experiment.design_parameters);
  const auto d = tiltctl::c2d_zoh(m.A, m.B, Ts).value();
  const Eigen::Matrix2d M = d.A - d.B * K;
  const double tr = M.trace(), det = M.determinant();
  const std::complex<double> disc = std::sqrt(std::complex<double>(tr * tr - 4 * det));
  const double ref = std::max(std::abs((tr + disc) / 2.0), std::abs((tr - disc) / 2.0));
  CHECK(ref > 1.0);
  CHECK(loops[0].spectral_radius == Approx(ref).epsilon(1e-9));
  CHECK_FALSE(loops[0].stable());
  std::remove(f.c_str());
}
