#pragma once

/// \file
/// LQT servomechanism design (thesis §7.3): integral action on tracked outputs.
///
/// The continuous plant xdot = Ac x + Bc u with tracked outputs y_c = Cc x is augmented with the
/// integrals of the tracking errors, z = [∫(Cc x - r) dt; x]:
///   zdot = [0 Cc; 0 Ac] z + [0; Bc] u      (thesis eq 7.20 form, integrators first)
/// then discretised by ZOH at Ts and regulated by the discrete LQR u = -K z = -K_i ∫e - K_x x.
/// This is the recipe that reproduces the thesis gains (docs/control.md, "Reproducing the thesis").

#include <type_traits>

#include <Eigen/QR>

#include "tiltctl/control/lqr.hpp"
#include "tiltctl/control/servo_law.hpp"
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
  Matrix<Scalar, Ny, Nx> Cc =
      detail::unset<Matrix<Scalar, Ny, Nx>>();  ///< (Ny×Nx) the tracked outputs designed for
  DiscreteModel<Scalar, Nz, Nu> augmented;      ///< ZOH of the augmented model (Ad, Bd, Ts)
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
  g.Cc = Cc;
  g.augmented.A = d.A;
  g.augmented.B = d.B;
  g.augmented.Ts = Ts;
  g.P = lqr.value().P;
  g.closed_loop_poles = lqr.value().closed_loop_poles;
  g.residual = lqr.value().residual;
  return g;
}

/// Builds the run-time law of a servo design, with the integrator the design discretised:
///   ξ(k) = ξ(k-1) + Ts e(k-1) + M (x(k) - x(k-1)),   M [Φ - I, Γ] = [Ad_ξx - Ts Cc, Bd_ξ],
/// from the augmented ZOH model Ad = [I Ad_ξx; 0 Φ], Bd = [Bd_ξ; Γ] (M = Cc Λ Ψ^-1; see
/// docs/control.md). In the nominal loop this is the ξ row of z(k+1) = Ad z + Bd u - Ts [I; 0] r
/// exactly, so eig(Ad - Bd K) are the poles of the loop that runs.
/// \tparam Nx, Nu, Ny the law's compile-time sizes; \tparam LawScalar its scalar (default: the
///   design's; M is computed in the design's precision, then rounded).
/// \return `InvalidArgument` when the gains' sizes differ from the law's, an entry is not
///   finite, or the augmented model is not the ZOH of [0 Cc; 0 Ac] (no M solves the equation).
/// \note Design time. Set anti-windup, limits and trims on the returned value.
template <int Nx, int Nu, int Ny, class LawScalar = void, class S, int GX, int GU, int GY>
Result<ServoLaw<std::conditional_t<std::is_void<LawScalar>::value, S, LawScalar>, Nx, Nu, Ny>>
make_servo_law(const ServoGains<S, GX, GU, GY>& g) {
  using L = std::conditional_t<std::is_void<LawScalar>::value, S, LawScalar>;
  using Out = ServoLaw<L, Nx, Nu, Ny>;
  using W = detail::DesignScalar<S>;
  auto law =
      make_servo_law<Nx, Nu, Ny>(g.K_i.template cast<L>().eval(), g.K_x.template cast<L>().eval(),
                                 g.Cc.template cast<L>().eval(), static_cast<L>(g.augmented.Ts));
  if (!law.ok()) return law;
  const MatrixX<W> Ad = g.augmented.A.template cast<W>(), Bd = g.augmented.B.template cast<W>();
  std::string e = detail::check_size("augmented.A", Ad, Ny + Nx, Ny + Nx, "Ad of z = [xi; x]");
  if (e.empty()) e = detail::check_size("augmented.B", Bd, Ny + Nx, Nu, "Bd of z = [xi; x]");
  if (e.empty()) e = detail::check_finite("augmented.A", Ad);
  if (e.empty()) e = detail::check_finite("augmented.B", Bd);
  if (!e.empty()) return Result<Out>::failure(Status::InvalidArgument, "make_servo_law: " + e);
  const W Ts = static_cast<W>(g.augmented.Ts);
  MatrixX<W> Mt(Nx, Nx + Nu), Rhs(Ny, Nx + Nu);
  Mt << Ad.bottomRightCorner(Nx, Nx) - MatrixX<W>::Identity(Nx, Nx), Bd.bottomRows(Nx);
  Rhs << Ad.topRightCorner(Ny, Nx) - Ts * g.Cc.template cast<W>(), Bd.topRows(Ny);
  // M Mt = Rhs, Mt of full row rank: M' = (Mt')^+ Rhs'.
  const Eigen::CompleteOrthogonalDecomposition<MatrixX<W>> cod(Mt.transpose());
  const MatrixX<W> M = cod.solve(Rhs.transpose()).transpose();
  const W defect = (M * Mt - Rhs).norm();
  const W scale = Rhs.norm() + M.norm() * Mt.norm();
  if (cod.rank() < Nx || !M.allFinite() ||
      !(defect <= W(1e3) * Eigen::NumTraits<W>::epsilon() * std::max(scale, W(1e-300)))) {
    return Result<Out>::failure(
        Status::InvalidArgument,
        detail::format("make_servo_law: the augmented model is not the ZOH of [0 Cc; 0 Ac] at "
                       "Ts = %g s with these Cc (rank %ld of %d, defect %.3g): pass the "
                       "ServoGains of design_servo_lqt unchanged",
                       static_cast<double>(Ts), static_cast<long>(cod.rank()), Nx,
                       static_cast<double>(defect)));
  }
  law.value().M = M.template cast<L>();
  return law;
}

}  // namespace tiltctl
