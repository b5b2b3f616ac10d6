#pragma once

/// \file
/// LQT servomechanism design (thesis §7.3): integral action on tracked outputs.
///
/// The continuous plant xdot = Ac x + Bc u with tracked outputs y_c = Cc x is augmented with the
/// integrals of the tracking errors, z = [∫(Cc x - r) dt; x]:
///   zdot = [0 Cc; 0 Ac] z + [0; Bc] u      (thesis eq 7.20 form, integrators first)
/// then discretised by ZOH at Ts and regulated by the discrete LQR u = -K z = -K_i ∫e - K_x x.
/// This is the recipe that reproduces the thesis gains (docs/control.md, "Reproducing the thesis").

#include "tiltctl/control/lqr.hpp"
#include "tiltctl/core/c2d.hpp"

namespace tiltctl {

/// LQT servo design product.
/// \tparam Nz = Ny + Nx augmented states, ordered [∫e (Ny); x (Nx)].
template <class Scalar = double, int Nx = Eigen::Dynamic, int Nu = Eigen::Dynamic,
          int Ny = Eigen::Dynamic>
struct ServoGains {
  static constexpr int Nz = detail::add_sizes(Ny, Nx);
  Matrix<Scalar, Nu, Nz> K =
      detail::unset<Matrix<Scalar, Nu, Nz>>();  ///< (Nu×(Ny+Nx)) = [K_i K_x]; u = -K z
  Matrix<Scalar, Nu, Ny> K_i =
      detail::unset<Matrix<Scalar, Nu, Ny>>();  ///< (Nu×Ny) integral gain (on ∫(Cc x - r) dt)
  Matrix<Scalar, Nu, Nx> K_x = detail::unset<Matrix<Scalar, Nu, Nx>>();  ///< (Nu×Nx) state gain
  DiscreteModel<Scalar, Nz, Nu> augmented;  ///< ZOH of the augmented model (Ad, Bd, Ts)
  Matrix<Scalar, Nz, Nz> P =
      detail::unset<Matrix<Scalar, Nz, Nz>>();  ///< DARE solution of the augmented problem
  Eigen::Matrix<std::complex<Scalar>, Nz, 1> closed_loop_poles =
      detail::unset<Eigen::Matrix<std::complex<Scalar>, Nz, 1>>();  ///< eig(Ad - Bd K)
  Scalar residual{0};                                               ///< relative DARE residual
};

/// Designs the LQT servomechanism of thesis §7.3.
///
/// \param Ac (Nx×Nx) continuous state matrix, \param Bc (Nx×Nu) continuous input matrix,
/// \param Cc (Ny×Nx) tracked outputs, \param Q ((Ny+Nx)×(Ny+Nx)) ⪰ 0 ordered as z
/// (integrators first), \param R (Nu×Nu) ≻ 0, \param Ts sample time [s] > 0.
/// \return K = [K_i K_x], the augmented discrete model, P and the closed-loop poles.
///   `NotStabilizable` when the integrators cannot be stabilized (more tracked outputs than
///   inputs, or a plant zero at s = 0 in a tracked channel); other statuses as `solve_dare`.
/// \note Design time.
template <class DerivedA, class DerivedB, class DerivedC, class DerivedQ, class DerivedR>
Result<ServoGains<typename DerivedA::Scalar, DerivedA::RowsAtCompileTime,
                  DerivedB::ColsAtCompileTime, DerivedC::RowsAtCompileTime>>
design_servo_lqt(const Eigen::MatrixBase<DerivedA>& Ac, const Eigen::MatrixBase<DerivedB>& Bc,
                 const Eigen::MatrixBase<DerivedC>& Cc, const Eigen::MatrixBase<DerivedQ>& Q,
                 const Eigen::MatrixBase<DerivedR>& R, typename DerivedA::Scalar Ts,
                 const DareSettings<typename DerivedA::Scalar>& settings = {}) {
  using Scalar = typename DerivedA::Scalar;
  constexpr int Nx = DerivedA::RowsAtCompileTime, Nu = DerivedB::ColsAtCompileTime,
                Ny = DerivedC::RowsAtCompileTime;
  using Out = ServoGains<Scalar, Nx, Nu, Ny>;
  auto fail = [](std::string msg) {
    return Result<Out>::failure(Status::InvalidArgument, "design_servo_lqt: " + msg);
  };
  if (Ac.rows() != Ac.cols()) {
    return fail(detail::format("Ac is %ldx%ld but must be square", static_cast<long>(Ac.rows()),
                               static_cast<long>(Ac.cols())));
  }
  const Eigen::Index nx = Ac.rows(), nu = Bc.cols(), ny = Cc.rows();
  std::string e;
  if (!(e = detail::check_size("Bc", Bc, nx, nu, "one row per state of Ac")).empty() ||
      !(e = detail::check_size("Cc", Cc, ny, nx, "one column per state of Ac")).empty() ||
      !(e = detail::check_finite("Ac", Ac)).empty() ||
      !(e = detail::check_finite("Bc", Bc)).empty() ||
      !(e = detail::check_finite("Cc", Cc)).empty()) {
    return fail(e);
  }
  if (ny == 0) return fail("Cc has no rows: name at least one tracked output");
  if (!(e = detail::check_size("Q", Q, ny + nx, ny + nx,
                               "ordered as z = [integrals of the errors; x]"))
           .empty()) {
    return fail(e);
  }
  MatrixX<Scalar> Aa = MatrixX<Scalar>::Zero(ny + nx, ny + nx);
  MatrixX<Scalar> Ba = MatrixX<Scalar>::Zero(ny + nx, nu);
  Aa.topRightCorner(ny, nx) = Cc;
  Aa.bottomRightCorner(nx, nx) = Ac;
  Ba.bottomRows(nx) = Bc;
  auto disc = detail::c2d_zoh_dynamic<Scalar>(Aa, Ba, Ts);
  if (!disc.ok()) return detail::relabel_failure<Out>(disc, "c2d_zoh", "design_servo_lqt");
  const auto& d = disc.value();
  auto lqr = design_lqr(d.A, d.B, Q, R, settings);
  if (!lqr.ok()) {
    if (lqr.status() == Status::NotStabilizable) {
      return Result<Out>::failure(
          Status::NotStabilizable,
          std::string("design_servo_lqt: the integral-augmented model is not stabilizable (") +
              lqr.message() +
              "); each tracked output needs an input that moves it at steady state: at least as "
              "many inputs as rows of Cc, and no plant zero at s = 0 in a tracked channel");
    }
    return detail::relabel_failure<Out>(lqr, "design_lqr", "design_servo_lqt");
  }
  Out g;
  g.K = lqr.value().K;
  g.K_i = lqr.value().K.leftCols(ny);
  g.K_x = lqr.value().K.rightCols(nx);
  g.augmented.A = d.A;
  g.augmented.B = d.B;
  g.augmented.Ts = Ts;
  g.P = lqr.value().P;
  g.closed_loop_poles = lqr.value().closed_loop_poles;
  g.residual = lqr.value().residual;
  return g;
}

}  // namespace tiltctl
