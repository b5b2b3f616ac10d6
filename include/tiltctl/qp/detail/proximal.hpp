#pragma once

/// \file
/// Proximal-point iterations for a positive semidefinite H (the approach of DAQP's proximal
/// mode; Rockafellar, "Monotone operators and the proximal point algorithm", SIAM J. Control
/// Optim. 14, 1976). Each iteration solves the strictly convex QP
///
///   x_{k+1} = argmin 1/2 x'Hx + f'x + eps/2 ||x - x_k||^2 = argmin 1/2 x'(H + eps I)x + (f - eps x_k)'x
///
/// over the same constraints: the Hessian H + eps I is factored once by setup(), only the
/// linear term moves, and each solve warm-starts from the previous working set (after the
/// first few, the set no longer changes and a solve is one stationary-point check). At x_{k+1}
/// the KKT conditions of the original QP hold except stationarity, whose residual is exactly
///   H x + f + z + A'y = -eps (x_{k+1} - x_k),
/// so the iterations stop when eps |x_{k+1} - x_k| is below the stationarity tolerance. When
/// the objective is unbounded below, the steps tend to a direction d of zero curvature
/// (H d = 0), negative slope and recession of every constraint: such a step is a certificate
/// and ends the iterations.

#include <algorithm>
#include <cmath>
#include <limits>

#include "tiltctl/core/status.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/qp/detail/dual_active_set.hpp"
#include "tiltctl/qp/settings.hpp"

namespace tiltctl::qp::detail {

/// True when d (n) certifies that 1/2 x'Hx + f'x is unbounded below on the feasible set
/// from the feasible point x: ||H d||_inf <= sqrt(eps) max|H| ||d||_inf (zero curvature to
/// working precision), slope (H x + f)'d < 0, and x + t d stays feasible for every t >= 0
/// (d_i <= 0 where ub_i is finite, >= 0 where lb_i is finite, and likewise a_j'd, each to
/// sqrt(eps) ||c_r||_1 ||d||_inf). H = H_prox - eps I. `hd` is scratch (n).
template <class Scalar, int Nv, int Nc>
bool certifies_unbounded(const DualActiveSet<Scalar, Nv, Nc>& core, const Vector<Scalar, Nv>& d,
                         const Vector<Scalar, Nv>& f, Scalar eps, Vector<Scalar, Nv>& hd) noexcept {
  const auto& g = core.gram();
  const auto& in = core.in;
  const Scalar dmax = d.cwiseAbs().maxCoeff();
  if (!(dmax > Scalar(0)) || !std::isfinite(dmax)) return false;
  const Scalar root = std::sqrt(std::numeric_limits<Scalar>::epsilon());
  g.h_times(d, hd);
  hd -= eps * d;
  if (!(hd.cwiseAbs().maxCoeff() <= root * g.hmax() * dmax)) return false;
  const Scalar slope = f.dot(d) + core.x().dot(hd);
  if (!(slope < -root * f.cwiseAbs().dot(d.cwiseAbs()))) return false;
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  const auto recedes = [&](Scalar cd, Scalar lo, Scalar hi, Scalar norm1) noexcept {
    const Scalar t = root * norm1 * dmax;
    return !(hi < inf && cd > t) && !(lo > -inf && cd < -t);
  };
  for (Eigen::Index i = 0; i < g.n(); ++i)
    if (!recedes(d(i), in.lb(i), in.ub(i), Scalar(1))) return false;
  for (Eigen::Index j = 0; j < g.m(); ++j)
    if (!recedes(g.row_dot(g.n() + j, d), in.lbA(j), in.ubA(j), g.row_norm1(g.n() + j)))
      return false;
  return true;
}

/// Run time: proximal-point iterations on the problem in core.in with the linear term f
/// (the solver's units), core set up with H + eps I. `center` holds the previous solution
/// (the first centre when the working set is kept, else 0 is used) and receives x; `step`
/// and `hd` are scratch (n). Ok when eps |step_i| <= tolerance (d_i + |f_i| + |(H x)_i|) for
/// every i (stationarity of component i on its own scale, in the caller's units); NotConverged when the
/// objective is unbounded below (certifies_unbounded) or after Settings::proximal_iterations
/// iterations; another status of an inner solve ends the iterations with it.
/// `objective` = 1/2 x'Hx + f'x, `iterations` = inner iterations in all.
template <class Scalar, int Nv, int Nc>
Status proximal_solve(DualActiveSet<Scalar, Nv, Nc>& core, const Vector<Scalar, Nv>& f,
                      Scalar eps, const ActiveSetSettings<Scalar>& settings,
                      Vector<Scalar, Nv>& center, Vector<Scalar, Nv>& step,
                      Vector<Scalar, Nv>& hd, int& iterations, Scalar& objective,
                      const char*& detail) noexcept {
  const Eigen::Index n = core.n();
  if (!core.keeps_working_set() || !center.allFinite()) center.setZero();
  iterations = 0;
  Status st = Status::Ok;
  for (int k = 0;; ++k) {
    core.in.f = f - eps * center;
    st = core.solve(settings.max_iterations - iterations);
    iterations += core.iterations();
    if (st != Status::Ok) break;
    step = core.x() - center;
    center = core.x();
    const auto& unit = core.in.unit;
    const auto& hx = core.hx();  // (H + eps I) x
    // Stationarity component by component, in the caller's units (row i of the scaled
    // condition is d_i times the caller's): eps |step_i| <= tol (d_i + |f_i| + |(H x)_i|).
    bool converged = true, finite = true;
    for (Eigen::Index i = 0; i < n; ++i) {
      const Scalar r = eps * std::abs(step(i));
      const Scalar scale = Scalar(1) / unit(i) + std::abs(f(i)) + std::abs(hx(i) - eps * center(i));
      finite = finite && std::isfinite(r);
      converged = converged && r <= settings.tolerance * scale;
    }
    if (!finite) {
      st = Status::NotConverged;
      detail = "overflow: the proximal iterations left the representable range";
      break;
    }
    if (converged) break;
    if (k + 1 >= settings.proximal_iterations) {
      st = Status::NotConverged;
      detail = "proximal iterations did not converge (semidefinite H; raise "
               "proximal_iterations or regularise H)";
      break;
    }
    if (certifies_unbounded(core, step, f, eps, hd)) {
      st = Status::NotConverged;
      detail = "unbounded: the objective decreases without bound along a feasible ray "
               "(semidefinite H)";
      break;
    }
  }
  const auto& x = core.x();
  objective = Scalar(0.5) * (x.dot(core.hx()) - eps * x.squaredNorm()) + f.dot(x);
  return st;
}

}  // namespace tiltctl::qp::detail
