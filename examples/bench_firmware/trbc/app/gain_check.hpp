#pragma once
/// \file
/// The start-up check of gains loaded from files ([gains], kept for the thesis workflow of
/// Matlab-designed matrices): each loop the loaded gains take part in is closed on its design
/// model — the configuration's `design_parameters` at its Ts, discretised by ZOH as the
/// library designs it — and its spectral radius ρ = max |eig(Ad − Bd K)| computed. ρ ≥ 1 means
/// the gains do not stabilise even the model they were designed for; trbc-bench then refuses
/// to run them (exit 2) unless `--force`.
///
/// | controller | loop | state, model | K |
/// |---|---|---|---|
/// | attitude_lqr, decoupled | attitude | [θ4 θ̇4], eq 7.15's plant (attitude_model) | attitude_K |
/// | lqt_fixed, lqt_tilt | LQT | [∫e1 ∫e2; eq 5.40's x], lqt_design_model | [lqt_K_i lqt_K_x] |
/// | decoupled | altitude | [∫e; θ2 θ̇2], eq 8.24's plant (altitude_model) | [altitude_K_i altitude_K_x] |
///
/// The integrator loops are augmented as design_servo_lqt augments them (z = [∫(Cc x − r); x],
/// ż = [0 Cc; 0 A] z + [0; B] u, then ZOH), so the designed gains give the DARE's closed-loop
/// poles. A loop whose gain files are only partly given is checked with the designed part.
/// The MPC's gains are not loaded from files. Design time.
#include <algorithm>
#include <complex>
#include <initializer_list>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include <tiltctl/bench/bench_controller.hpp>
#include <tiltctl/core/c2d.hpp>

#include "trbc/app/config.hpp"

namespace trbc::app {

/// One closed loop that loaded gains take part in.
struct GainLoopCheck {
  std::string loop;        ///< "attitude", "LQT" or "altitude"
  std::string files;       ///< the loop's gain files, ", "-separated
  double spectral_radius = 0;  ///< max |eig(Ad − Bd K)| on the design model
  bool stable() const noexcept { return spectral_radius < 1.0; }
};

namespace detail {

/// max |eig(M)|; NaN when M is not finite or the eigenvalues cannot be computed.
inline double spectral_radius(const Eigen::MatrixXd& M) {
  if (!M.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  Eigen::EigenSolver<Eigen::MatrixXd> es(M, false);
  if (es.info() != Eigen::Success) return std::numeric_limits<double>::quiet_NaN();
  double r = 0;
  for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i)
    r = std::max(r, std::abs(es.eigenvalues()(i)));
  return r;
}

/// ρ(Ad − Bd K) of the continuous (A, B) discretised by ZOH at Ts; NaN when it cannot be
/// discretised.
inline double closed_loop_radius(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                 const Eigen::MatrixXd& K, double Ts) {
  const auto d = tiltctl::c2d_zoh(A, B, Ts);
  if (!d.ok()) return std::numeric_limits<double>::quiet_NaN();
  return spectral_radius(d.value().A - d.value().B * K);
}

/// The servomechanism loop: z = [∫(C x − r); x], u = −[K_i K_x] z (servo_lqt.hpp's augmentation).
inline double servo_loop_radius(const tiltctl::ContinuousModel<double>& m,
                                const Eigen::MatrixXd& K_i, const Eigen::MatrixXd& K_x,
                                double Ts) {
  const Eigen::Index nx = m.A.rows(), ny = m.C.rows(), nu = m.B.cols();
  Eigen::MatrixXd Aa = Eigen::MatrixXd::Zero(ny + nx, ny + nx);
  Eigen::MatrixXd Ba = Eigen::MatrixXd::Zero(ny + nx, nu);
  Aa.topRightCorner(ny, nx) = m.C;
  Aa.bottomRightCorner(nx, nx) = m.A;
  Ba.bottomRows(nx) = m.B;
  Eigen::MatrixXd K(nu, ny + nx);
  K << K_i, K_x;
  return closed_loop_radius(Aa, Ba, K, Ts);
}

}  // namespace detail

/// The loops of the gains `cfg.gains` loaded, closed with the gains `c` runs (the designed
/// controller after apply_gain_overrides) on the design model of `cfg.experiment`. Empty when
/// no gain file is loaded. Design time.
inline std::vector<GainLoopCheck> check_loaded_gains(const FirmwareConfig& cfg,
                                                     const tiltctl::bench::BenchController& c) {
  using K = tiltctl::bench::ControllerKind;
  const GainOverrides& g = cfg.gains;
  // The files in the order read_gains reads the keys; only the given keys have a matrix.
  const Eigen::MatrixXd* order[] = {&g.attitude_K, &g.lqt_K_i, &g.lqt_K_x, &g.altitude_K_i,
                                    &g.altitude_K_x};
  std::string file_of[5];
  std::size_t next = 0;
  for (std::size_t i = 0; i < 5; ++i)
    if (order[i]->size() != 0 && next < g.files.size()) file_of[i] = g.files[next++];
  auto files = [&](std::initializer_list<std::size_t> keys) {
    std::string s;
    for (const std::size_t k : keys)
      if (!file_of[k].empty()) s += (s.empty() ? "" : ", ") + file_of[k];
    return s;
  };

  const auto& p = cfg.experiment.design_parameters;
  const double Ts = cfg.experiment.Ts;
  std::vector<GainLoopCheck> out;
  if (g.attitude_K.size() != 0 && (c.kind == K::AttitudeLqr || c.kind == K::Decoupled)) {
    const auto m = tiltctl::bench::attitude_model(p);
    const Eigen::MatrixXd Kk = c.kind == K::AttitudeLqr ? Eigen::MatrixXd(c.attitude.law.K)
                                                        : Eigen::MatrixXd(c.decoupled.attitude.law.K);
    out.push_back({"attitude", files({0}), detail::closed_loop_radius(m.A, m.B, Kk, Ts)});
  }
  if ((g.lqt_K_i.size() != 0 || g.lqt_K_x.size() != 0) &&
      (c.kind == K::LqtFixed || c.kind == K::LqtTilt)) {
    const bool tilting = c.kind == K::LqtTilt;
    const auto m = tiltctl::bench::lqt_design_model(p, tilting);
    const double r =
        tilting ? detail::servo_loop_radius(m, c.lqt_tilt.law.K_i, c.lqt_tilt.law.K_x, Ts)
                : detail::servo_loop_radius(m, c.lqt_fixed.law.K_i, c.lqt_fixed.law.K_x, Ts);
    out.push_back({"LQT", files({1, 2}), r});
  }
  if ((g.altitude_K_i.size() != 0 || g.altitude_K_x.size() != 0) && c.kind == K::Decoupled) {
    const auto m = tiltctl::bench::altitude_model(p);
    out.push_back({"altitude", files({3, 4}),
                   detail::servo_loop_radius(m, c.decoupled.altitude.K_i,
                                             c.decoupled.altitude.K_x, Ts)});
  }
  return out;
}

/// The first loop whose radius is ≥ 1 (or not a number), or nullptr when all are stable.
inline const GainLoopCheck* first_unstable(const std::vector<GainLoopCheck>& loops) noexcept {
  for (const auto& l : loops)
    if (!l.stable()) return &l;
  return nullptr;
}

/// One line on an unstable loop: "gains attitude_K.txt: the attitude loop's closed loop on the
/// design model has spectral radius 1.83 >= 1 (the gains do not stabilise it)".
inline std::string unstable_gain_message(const GainLoopCheck& l) {
  return "gains " + l.files + ": the " + l.loop + " loop closed on the design model has spectral radius " +
         tiltctl::detail::format("%.6g", l.spectral_radius) +
         " >= 1 (the gains do not stabilise the model they are meant for)";
}

}  // namespace trbc::app
