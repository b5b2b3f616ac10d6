// Bench parameter sets: the Table 6.1 swap, Table 4.1's printed total and the ESC-fit limits.

#include <catch2/catch.hpp>

#include <complex>

#include <tiltctl/bench/parameters.hpp>
#include <tiltctl/core/c2d.hpp>

namespace tb = tiltctl::bench;

TEST_CASE("the identified set with the swap fixed gives the printed attitude poles", "[bench]") {
  // §6.1: open-loop z-poles 0.967 ± 0.115i at Ts = 0.02 s. The table as printed
  // (c/Izz4 = 2.6471, μ4/Izz4 = 37.0321) gives two real poles instead.
  const auto p = tb::identified_parameters<double>();
  Eigen::Matrix2d A;
  A << 0, 1, -p.c, -p.mu4;
  const Eigen::Matrix<double, 2, 1> B(0, 1);
  const auto d = tiltctl::c2d_zoh(A, B, 0.02);
  REQUIRE(d.ok());
  const Eigen::Vector2cd z = d.value().A.eigenvalues();
  CHECK(std::abs(z(0).real() - 0.96701) < 1e-5);
  CHECK(std::abs(std::abs(z(0).imag()) - 0.11542) < 1e-5);
  Eigen::Matrix2d A_printed;
  A_printed << 0, 1, -2.6471, -37.0321;
  CHECK(A_printed.eigenvalues().imag().cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("the three parameter sets differ where Table 6.1 and thesis-gains say", "[bench]") {
  const auto id = tb::identified_parameters<double>();
  const auto calc = tb::calculated_parameters<double>();
  const auto lqt = tb::lqt_design_parameters<double>();
  CHECK(calc.mu1 == 0.0);
  CHECK(calc.e_tilt[0] == calc.e_tilt[1]);  // the CAD model is symmetric
  CHECK(id.e_tilt[0] != id.e_tilt[1]);      // the identified tilts are not
  CHECK(lqt.a41 == calc.e_tilt[0]);         // the coupling behind the printed LQT gains
  CHECK(lqt.c == id.c);
  CHECK(lqt.b2 == calc.b2);
  for (const auto* p : {&id, &calc, &lqt}) {
    CHECK(p->f_hover == 1.7);
    CHECK(p->alpha_min == 0.0);
    CHECK(std::abs(p->alpha_max - 20.0 * M_PI / 180.0) < 1e-4);  // eq 8.34: 0.3491 rad
  }
}

TEST_CASE("Table 4.1's components add up to its printed total mass", "[bench]") {
  double total = 0;
  for (const auto& c : tb::kTable41) total += c.mass;
  CHECK(std::abs(total - 3.8465) < 1e-12);
}

TEST_CASE("thrust limits are the ESC fits at 1000 and 1700 µs", "[bench]") {
  const auto p = tb::identified_parameters<double>();
  for (int i = 0; i < 2; ++i) {
    const auto fit = tb::esc_fit<double>(i);
    REQUIRE(fit.ok());
    const auto k = static_cast<std::size_t>(i);
    // 1000 and 1700 µs of the 3333 µs (300 Hz) ESC period.
    CHECK(std::abs(tiltctl::pwm_output(fit.value(), 100000.0 / 3333.0) - p.f_min[k]) < 0.01);
    CHECK(std::abs(tiltctl::pwm_output(fit.value(), 170000.0 / 3333.0) - p.f_max[k]) < 0.01);
    CHECK(p.f_min[k] < p.f_hover);
    CHECK(p.f_hover < p.f_max[k]);
    CHECK(tb::servo_fit<double>(i).ok());
  }
  CHECK_FALSE(tb::esc_fit<double>(2).ok());
  CHECK_FALSE(tb::servo_fit<double>(-1).ok());
}
