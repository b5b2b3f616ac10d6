// Random wrench demands on every example vehicle: limits, coupling, the exact wrench, rate
// limits between successive calls, no degradation of the first level, float against double.
// Two brute-force references enumerate the faces of the box for every level of the same
// lexicographic problem in long double (they share no code with the allocator): on every
// vehicle the thrusts at the tilts the allocator returns (there the problem is linear), and on
// the fixed hexa the whole allocation.

#include <catch2/catch.hpp>

#include <cstdlib>
#include <random>

#include <Eigen/QR>

#include <tiltctl/allocation.hpp>
#include <tiltctl/dynamics.hpp>

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TILTCTL_TEST_SANITIZED 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define TILTCTL_TEST_SANITIZED 1
#endif

namespace {

/// Demands per vehicle: TILTCTL_ALLOCATION_SAMPLES (scripts/test.sh sets 50 for the sanitizer
/// build), else 10000 (500 in sanitizer builds, which run about 50 times slower). The brute-force reference takes one in 100 of them.
int samples() {
  const char* e = std::getenv("TILTCTL_ALLOCATION_SAMPLES");
  if (e != nullptr) return std::max(1, std::atoi(e));
#ifdef TILTCTL_TEST_SANITIZED
  return 500;
#else
  return 10000;
#endif
}

using LD = long double;
using MatL = Eigen::Matrix<LD, Eigen::Dynamic, Eigen::Dynamic>;
using VecL = Eigen::Matrix<LD, Eigen::Dynamic, 1>;

/// min ||A x - b||^2 over lo <= x <= hi with C x = d, by enumerating every face of the box
/// (each variable at its lower bound, its upper bound, or free) and solving the equality-
/// constrained least squares on it (null space of the constraints, then the minimum-norm
/// least-squares point). A vertex of the optimal set lies in the relative interior of some
/// face, where the face's least squares is strictly convex, so the best face point that lies
/// in the box is optimal.
VecL brute_force_level(const MatL& A, const VecL& b, const MatL& C, const VecL& d,
                       const VecL& lo, const VecL& hi) {
  const int n = int(lo.size());
  int faces = 1;
  for (int i = 0; i < n; ++i) faces *= 3;
  LD best = std::numeric_limits<LD>::infinity();
  VecL best_x = VecL::Zero(n);
  for (int code = 0; code < faces; ++code) {
    VecL x = VecL::Zero(n);
    std::vector<int> free;
    int c = code;
    for (int i = 0; i < n; ++i, c /= 3) {
      if (c % 3 == 0) x(i) = lo(i);
      else if (c % 3 == 1) x(i) = hi(i);
      else free.push_back(i);
    }
    const int k = int(free.size());
    MatL Af(A.rows(), k), Cf(C.rows(), k);
    for (int j = 0; j < k; ++j) {
      Af.col(j) = A.col(free[std::size_t(j)]);
      Cf.col(j) = C.col(free[std::size_t(j)]);
    }
    const VecL bf = b - A * x, df = d - C * x;
    VecL z = VecL::Zero(k);
    if (k > 0) {
      if (C.rows() > 0) {
        Eigen::CompleteOrthogonalDecomposition<MatL> cod(Cf);
        z = cod.solve(df);
        if ((Cf * z - df).cwiseAbs().maxCoeff() > 1e-12L) continue;
        // Null space of Cf: from the full SVD.
        Eigen::JacobiSVD<MatL> svd(Cf, Eigen::ComputeFullV);
        int r = 0;
        for (int s = 0; s < svd.singularValues().size(); ++s) r += svd.singularValues()(s) > 1e-14L;
        const MatL N = svd.matrixV().rightCols(k - r);
        if (N.cols() > 0) {
          Eigen::CompleteOrthogonalDecomposition<MatL> cod2(Af * N);
          z += N * cod2.solve(bf - Af * z);
        }
      } else {
        Eigen::CompleteOrthogonalDecomposition<MatL> cod(Af);
        z = cod.solve(bf);
      }
    } else if (C.rows() > 0 && df.cwiseAbs().maxCoeff() > 1e-12L) {
      continue;
    }
    for (int j = 0; j < k; ++j) x(free[std::size_t(j)]) += z(j);
    bool inside = true;
    for (int i = 0; i < n; ++i) inside = inside && x(i) >= lo(i) - 1e-13L && x(i) <= hi(i) + 1e-13L;
    if (!inside) continue;
    const LD val = (A * x - b).squaredNorm();
    if (val < best) {
      best = val;
      best_x = x;
    }
  }
  return best_x;
}

using V6d = Eigen::Matrix<double, 6, 1>;

/// The static wrench of (f, q) by rotor_wrench.
template <int Nr>
V6d static_wrench(const tiltctl::Vehicle<double, Nr>& v, const Eigen::Matrix<double, Nr, 1>& f,
                 const Eigen::Matrix<double, Nr, 2>& q) {
  tiltctl::RotorState<double, Nr> rs;
  for (int i = 0; i < Nr; ++i) rs.Omega(i) = std::sqrt(f(i) / v.rotors[std::size_t(i)].coefficients.k_f);
  rs.q = q;
  V6d w;
  tiltctl::rotor_wrench(v, tiltctl::WrenchTerms::static_only(), rs, Eigen::Vector3d::Zero(), w);
  return w;
}

/// The lexicographic problem in the thrusts alone at fixed tilts q (there the wrench is linear
/// in them), in the allocator's documented units (u = f / f_max, axis / wrench_scale), with the
/// default levels {Mx, My}, {Mz}, {Fz}, {Fx, Fy} (weights 1) and the least-thrust preference,
/// solved by brute_force_level over lo <= u <= hi. Returns each level's error and the thrusts.
template <int Nr>
struct ThrustReference {
  std::array<double, 4> error{};
  Eigen::Matrix<double, Nr, 1> f;
};

template <int Nr>
ThrustReference<Nr> brute_force_thrusts(const tiltctl::Vehicle<double, Nr>& v,
                                        const tiltctl::PriorityAllocator<double, Nr>& al,
                                        const V6d& w, const Eigen::Matrix<double, Nr, 2>& q,
                                        const Eigen::Matrix<double, Nr, 1>& f_lo,
                                        const Eigen::Matrix<double, Nr, 1>& f_hi) {
  Eigen::Matrix<double, 6, Nr> B;
  tiltctl::effectiveness(v, q, B, tiltctl::WrenchTerms::static_only());
  MatL Bn(6, Nr);
  for (int a = 0; a < 6; ++a)
    for (int i = 0; i < Nr; ++i) Bn(a, i) = LD(B(a, i)) * LD(al.f_max(i)) / LD(al.wrench_scale(a));
  VecL lo(Nr), hi(Nr);
  for (int i = 0; i < Nr; ++i) {
    lo(i) = LD(f_lo(i)) / LD(al.f_max(i));
    hi(i) = LD(f_hi(i)) / LD(al.f_max(i));
  }
  const std::vector<std::vector<int>> levels = {{0, 1}, {2}, {5}, {3, 4}};
  MatL C(0, Nr);
  VecL d(0);
  ThrustReference<Nr> ref;
  for (std::size_t k = 0; k < levels.size(); ++k) {
    const auto& lv = levels[k];
    MatL A(int(lv.size()), Nr);
    VecL b(int(lv.size()));
    for (std::size_t r = 0; r < lv.size(); ++r) {
      A.row(int(r)) = Bn.row(lv[r]);
      b(int(r)) = LD(w(lv[r])) / LD(al.wrench_scale(lv[r]));
    }
    const VecL x = brute_force_level(A, b, C, d, lo, hi);
    ref.error[k] = double((A * x - b).norm());
    MatL C2(C.rows() + A.rows(), Nr);
    C2 << C, A;
    VecL d2(d.size() + A.rows());
    d2 << d, A * x;
    C = C2;
    d = d2;
  }
  const VecL x = brute_force_level(MatL::Identity(Nr, Nr), VecL::Zero(Nr), C, d, lo, hi);
  for (int i = 0; i < Nr; ++i) ref.f(i) = double(x(i)) * al.f_max(i);
  return ref;
}

template <class S, int Nr>
tiltctl::Vector<S, 6> random_demand(const tiltctl::PriorityAllocator<S, Nr>& al, std::mt19937& g) {
  std::uniform_real_distribution<double> u(-1, 1);
  tiltctl::Vector<S, 6> w;
  for (int a = 0; a < 3; ++a) w(a) = S(0.15 * u(g)) * al.wrench_scale(a);
  for (int a = 3; a < 5; ++a) w(a) = S(0.3 * u(g)) * al.wrench_scale(a);
  w(5) = S(0.6 + 0.6 * u(g)) * al.wrench_scale(5);
  return w;
}

/// Limits: every check that needs no reference solution plus the brute-force thrusts, over
/// successive calls with rate limits; Quality: a first-level-only allocation from the same
/// state, and convergence; Neighbours: nearby tilts of converged calls.
enum class Mode { Limits, Quality, Neighbours };

/// The checks of `mode` over successive calls with rate limits.
template <int Nr>
void check_vehicle(const char* name, const tiltctl::Vehicle<double, Nr>& v, Mode mode) {
  const bool quality = mode == Mode::Quality;
  INFO(name);
  tiltctl::PriorityAllocatorSettings<double> set;
  set.sample_time = 0.01;
  auto al = tiltctl::make_priority_allocator(v, set).value();
  auto ws = tiltctl::make_priority_workspace(al).value();
  // The first level alone: what the first level can get at best from the same state.
  tiltctl::PriorityAllocatorSettings<double> one = set;
  one.num_levels = 1;
  auto al1 = tiltctl::make_priority_allocator(v, one).value();
  auto ws1 = tiltctl::make_priority_workspace(al1).value();
  std::mt19937 g(42);
  tiltctl::PriorityAllocation<double, Nr> out, out1;
  Eigen::Matrix<double, Nr, 1> f = 0.4 * al.f_max;
  Eigen::Matrix<double, Nr, 2> q = Eigen::Matrix<double, Nr, 2>::Zero();
  const int n = mode != Mode::Limits ? std::max(10, samples() / 10) : samples();
  int neighbours = 0, better_neighbours = 0;
  double worst_gain = 0;
  int converged = 0, degraded = 0, both = 0, qp_failed = 0, referenced = 0, slack_traded = 0;
  // The brute force costs 3^Nr faces per level: every call up to 4 rotors, one in 10 beyond.
  const int reference_every = Nr <= 4 ? 1 : 10;
  for (int t = 0; t < n; ++t) {
    const auto w = random_demand(al, g);
    const auto st = tiltctl::allocate(al, ws, w, f, q, out);
    Eigen::Matrix<double, Nr, 1> f_lo, f_hi;  // the thrust limits of this call, incl. rates
    REQUIRE((st == tiltctl::Status::Ok || st == tiltctl::Status::Infeasible ||
             st == tiltctl::Status::NotConverged));
    converged += out.converged;
    // Limits: position and, from the previous call's output, rate (to 1e-9).
    for (int i = 0; i < Nr; ++i) {
      const auto& c = v.rotors[std::size_t(i)].coefficients;
      const double Om0 = std::sqrt(f(i) / c.k_f);
      const double lo = c.omega_min + (Om0 - c.omega_min) * std::exp(-0.01 / c.tau_down);
      const double hi = c.omega_max + (Om0 - c.omega_max) * std::exp(-0.01 / c.tau_up);
      f_lo(i) = std::max(al.f_min(i), std::min(c.k_f * lo * lo, f(i)));
      f_hi(i) = std::min(al.f_max(i), std::max(c.k_f * hi * hi, f(i)));
      REQUIRE(out.f(i) >= f_lo(i) - 1e-9);
      REQUIRE(out.f(i) <= f_hi(i) + 1e-9);
      for (int j = 0; j < v.rotors[std::size_t(i)].num_joints; ++j) {
        const auto& jt = v.rotors[std::size_t(i)].joints[std::size_t(j)];
        REQUIRE(out.q(i, j) >= jt.q_min - 1e-9);
        REQUIRE(out.q(i, j) <= jt.q_max + 1e-9);
        REQUIRE(std::abs(out.q(i, j) - q(i, j)) <= jt.qdot_max * 0.01 + 1e-9);
        // Coupling exact: q = g s + b of its actuator.
        const int k = al.map.actuator_of_slot[std::size_t(2 * i + j)];
        REQUIRE(out.q(i, j) == al.map.gain(2 * i + j) * out.s(k) + al.map.bias(2 * i + j));
      }
    }
    // The reported wrench is the model's at (f, q), and the unallocated part the difference.
    tiltctl::RotorState<double, Nr> rs;
    for (int i = 0; i < Nr; ++i) rs.Omega(i) = std::sqrt(out.f(i) / v.rotors[std::size_t(i)].coefficients.k_f);
    rs.q = out.q;
    Eigen::Matrix<double, 6, 1> wm;
    tiltctl::rotor_wrench(v, tiltctl::WrenchTerms::static_only(), rs, Eigen::Vector3d::Zero(), wm);
    REQUIRE((wm - out.achieved).cwiseQuotient(al.wrench_scale).cwiseAbs().maxCoeff() < 1e-12);
    REQUIRE((w - out.achieved - out.unallocated).cwiseAbs().maxCoeff() < 1e-12);
    // The first level is never given up for the later ones (from the same state, a
    // first-level-only allocation does no better, to the achieved tolerance).
    // Never worse than the current state on the first level (to achieved_tolerance): its
    // error at (f, q) by the model, independently of the allocator.
    const V6d u_now = (w - static_wrench(v, f, q)).cwiseQuotient(al.wrench_scale);
    REQUIRE(out.levels[0].error <= std::hypot(u_now(0), u_now(1)) + set.achieved_tolerance);
    // At the tilts it returns, the thrusts are the lexicographic optimum (brute force): no
    // level is traded for a later one there. Calls whose level QP failed are counted instead.
    qp_failed += st == tiltctl::Status::NotConverged;
    if (mode == Mode::Limits && st != tiltctl::Status::NotConverged && t % reference_every == 0) {
      ++referenced;
      const auto ref = brute_force_thrusts(v, al, w, out.q, f_lo, f_hi);
      INFO("call " << t);
      // Lexicographic comparison at the achieved tolerance: at the first level that differs by
      // more than it, the allocator must be the better one, and then only because an earlier
      // level gave up less than the tolerance (the slack a held level has); the thrusts are
      // compared where every level agrees.
      const double tol = set.achieved_tolerance;
      int first = -1;
      for (int k = 0; k < 4 && first < 0; ++k)
        if (std::abs(out.levels[std::size_t(k)].error - ref.error[std::size_t(k)]) > tol) first = k;
      if (first < 0) {
        CHECK((out.f - ref.f).cwiseQuotient(al.f_max).cwiseAbs().maxCoeff() < 1e-6);
      } else {
        const std::size_t k = std::size_t(first);
        INFO("level " << first << ": " << out.levels[k].error << " against " << ref.error[k]);
        CHECK(out.levels[k].error < ref.error[k]);
        bool slack = false;
        for (std::size_t j = 0; j < k; ++j) slack = slack || out.levels[j].error > ref.error[j];
        CHECK(slack);
        ++slack_traded;
      }
    }
    // A converged call is a local lexicographic optimum in the tilts too: no nearby tilt
    // (random directions, 1e-4 to 1e-2 of each actuator's range, within every limit) with its
    // brute-force best thrusts does lexicographically better beyond the achieved tolerance.
    if (mode == Mode::Neighbours && al.map.num_actuators > 0 && out.converged &&
        st != tiltctl::Status::NotConverged && t % reference_every == 0) {
      Eigen::Matrix<double, 2 * Nr, 1> s_prev;
      tiltctl::actuators_from_joint_angles(al.map, q, s_prev);
      std::uniform_real_distribution<double> u(-1, 1);
      for (double r : {1e-4, 1e-3, 1e-2}) {
        for (int d = 0; d < 4; ++d) {
          Eigen::Matrix<double, 2 * Nr, 1> sp = out.s;
          for (int k = 0; k < al.map.num_actuators; ++k) {
            const double lo = std::max(al.map.s_min(k), s_prev(k) - al.s_rate(k));
            const double hi = std::min(al.map.s_max(k), s_prev(k) + al.s_rate(k));
            sp(k) = std::min(std::max(out.s(k) + r * al.s_unit(k) * u(g), lo), hi);
          }
          Eigen::Matrix<double, Nr, 2> qp;
          tiltctl::joint_angles_from_actuators(al.map, sp, qp);
          const auto ref = brute_force_thrusts(v, al, w, qp, f_lo, f_hi);
          ++neighbours;
          for (int k = 0; k < 4; ++k) {
            const double e = out.levels[std::size_t(k)].error, en = ref.error[std::size_t(k)];
            if (std::abs(e - en) <= set.achieved_tolerance) continue;
            if (en < e) {
              ++better_neighbours;
              worst_gain = std::max(worst_gain, e - en);
              INFO("call " << t << " radius " << r << " level " << k << ": " << e << ", nearby " << en);
              CHECK(en >= e);
            }
            break;
          }
        }
      }
    }
    if (quality) {
      tiltctl::allocate(al1, ws1, w, f, q, out1);
      // Compared where both ended converged (local optima of a non-convex problem; a call on
      // the iteration cap is still moving, and either one may be ahead).
      both += out.converged && out1.converged;
      if (out.converged && out1.converged && out.levels[0].error > out1.levels[0].error + 1e-6)
        ++degraded;
    }
    f = out.f;
    q = out.q;
  }
  // The globalised iteration never makes the first level worse than at the current state (its
  // acceptance rule compares the exact level errors lexicographically). Convergence within max_iterations is reported
  // and bounded from below at what the iteration achieves now on these demands (measured:
  // docs/allocation.md); fixed rotors are linear and always converge.
  // A level QP that fails after its retries (lexicographic.hpp) keeps the previous answer:
  // measured on these demands (docs/allocation.md) at most 5 % of the calls, FAST-Hex.
  INFO("level QP failed in " << qp_failed << " of " << n << " calls");
  // Trades within the tolerance are rare (measured: 16 of 10 000 calls, dual-axis quad).
  INFO("within-tolerance trades " << slack_traded << " of " << referenced);
  CHECK(qp_failed <= n / 12);
  if (mode == Mode::Neighbours) {
    WARN(name << ": " << better_neighbours << " of " << neighbours
              << " nearby tilts better, by at most " << worst_gain);
    return;
  }
  if (!quality) {
    WARN(name << ": level QP failed in " << qp_failed << " of " << n << " calls; brute-force"
              << " thrusts on " << referenced << ", within-tolerance trades " << slack_traded);
    CHECK(slack_traded <= referenced / 50);
    CHECK(referenced >= n / reference_every * 9 / 10);
    return;
  }
  INFO("converged " << converged << " of " << n << ", first level degraded " << degraded
                     << " of " << both << " converged in both");
  WARN(name << ": converged " << converged << " of " << n);
  CHECK(degraded <= n / 100);
  if (al.map.num_actuators == 0) CHECK(converged == n);
}

}  // namespace

void check_all(Mode mode) {
  check_vehicle("thesis bicopter", tiltctl::make_thesis_bicopter<double>().value(), mode);
  check_vehicle("Ryll quad", tiltctl::make_ryll_quad<double>().value(), mode);
  check_vehicle("dual-axis quad", tiltctl::make_dual_axis_quad<double>().value(), mode);
  check_vehicle("tail-tilt tricopter", tiltctl::make_tail_tilt_tricopter<double>().value(),
                mode);
  check_vehicle("fixed hexa", tiltctl::make_fixed_hexa<double>().value(), mode);
  check_vehicle("FAST-Hex", tiltctl::make_fast_hex<double>().value(), mode);
}

TEST_CASE("random demands: limits, coupling, rates, exact wrench", "[allocation][random]") {
  check_all(Mode::Limits);
}

// From the same state, a first-level-only allocation does no better on the first level (where
// both converge: measured 0 of the calls on every vehicle, docs/allocation.md), and fixed rotors
// always converge. The converged fraction of the tilting vehicles is reported.
TEST_CASE("random demands: first level never given up, converged fraction",
          "[allocation][random]") {
  check_all(Mode::Quality);
}

// Known gap (docs/allocation.md "Limits of the method"): the linearised levels do not see the
// curvature of the held levels in the tilts, so a call may stop, converged by its trust-region
// rule, where a nearby tilt does a little better on some level (measured on 1000 calls each: 2
// to 26 % of the nearby tilts tried, by up to 1.2e-3 of the axis scale on the tail-tilt
// tricopter, 2.3e-4 on the Ryll quad, 6e-5 on the bicopter). Stated as the property it should
// have.
TEST_CASE("random demands: converged calls are local optima in the tilts",
          "[allocation][random][!mayfail]") {
  check_all(Mode::Neighbours);
}

TEST_CASE("fixed hexa: every level equals a brute-force lexicographic reference",
          "[allocation][random]") {
  const auto v = tiltctl::make_fixed_hexa<double>().value();
  tiltctl::PriorityAllocatorSettings<double> set;
  auto al = tiltctl::make_priority_allocator(v, set).value();
  auto ws = tiltctl::make_priority_workspace(al).value();
  Eigen::Matrix<double, 6, 6> B;
  tiltctl::effectiveness(v, Eigen::Matrix<double, 6, 2>::Zero().eval(), B,
                         tiltctl::WrenchTerms::static_only());
  // The problem in the allocator's documented units: u = f / f_max, axes / wrench_scale.
  MatL Bn(6, 6);
  for (int a = 0; a < 6; ++a)
    for (int i = 0; i < 6; ++i) Bn(a, i) = LD(B(a, i)) * LD(al.f_max(i)) / LD(al.wrench_scale(a));
  const VecL lo = VecL::Zero(6), hi = VecL::Ones(6);
  const std::vector<std::vector<int>> levels = {{0, 1}, {2}, {5}, {3, 4}};
  std::mt19937 g(7);
  tiltctl::PriorityAllocation<double, 6> out;
  const int n = std::max(5, samples() / 100);
  for (int t = 0; t < n; ++t) {
    const auto w = random_demand(al, g);
    tiltctl::allocate(al, ws, w, (0.5 * al.f_max).eval(), Eigen::Matrix<double, 6, 2>::Zero().eval(), out);
    MatL C(0, 6);
    VecL d(0);
    VecL x = VecL::Zero(6);
    for (const auto& lv : levels) {
      MatL A(int(lv.size()), 6);
      VecL b(int(lv.size()));
      for (std::size_t r = 0; r < lv.size(); ++r) {
        A.row(int(r)) = Bn.row(lv[r]);
        b(int(r)) = LD(w(lv[r])) / LD(al.wrench_scale(lv[r]));
      }
      x = brute_force_level(A, b, C, d, lo, hi);
      // The allocator's level error against the reference optimum of this level.
      const LD ref = (A * x - b).norm();
      INFO("sample " << t << " level " << lv[0]);
      const std::size_t k = std::size_t(&lv - &levels[0]);
      CHECK(std::abs(double(ref) - out.levels[k].error) < 1e-7);
      MatL C2(C.rows() + A.rows(), 6);
      C2 << C, A;
      VecL d2(d.size() + A.rows());
      d2 << d, A * x;
      C = C2;
      d = d2;
    }
    // Preference: least sum u^2 with every level held; unique.
    x = brute_force_level(MatL::Identity(6, 6), VecL::Zero(6), C, d, lo, hi);
    for (int i = 0; i < 6; ++i) CHECK(std::abs(double(x(i)) - out.f(i) / al.f_max(i)) < 1e-6);
  }
}

TEST_CASE("float matches double", "[allocation][random]") {
  const auto vd = tiltctl::make_fast_hex<double>().value();
  const auto vf = tiltctl::make_fast_hex<float>().value();
  auto ad = tiltctl::make_priority_allocator(vd).value();
  auto af = tiltctl::make_priority_allocator(vf).value();
  auto wd = tiltctl::make_priority_workspace(ad).value();
  auto wf = tiltctl::make_priority_workspace(af).value();
  std::mt19937 g(3);
  tiltctl::PriorityAllocation<double, 6> od;
  tiltctl::PriorityAllocation<float, 6> of;
  int compared = 0;
  // A fixed 500 demands in every build (not samples()): few of them end with every level
  // achieved and converged in both precisions, and the test needs some to compare.
  for (int t = 0; t < 500; ++t) {
    const auto w = random_demand(ad, g);
    tiltctl::allocate(ad, wd, w, (0.5 * ad.f_max).eval(), Eigen::Matrix<double, 6, 2>::Zero().eval(), od);
    tiltctl::allocate(af, wf, w.cast<float>().eval(), (0.5f * af.f_max).eval(),
                      Eigen::Matrix<float, 6, 2>::Zero().eval(), of);
    // Only converged calls where every level is achieved in both: with an infeasible level the
    // non-convex problem has several local answers, and the two precisions, accepting
    // different steps, may end in different ones (seen: 2 in 500, 6 % of the axis scale).
    if (!od.converged || !of.converged) continue;
    if (od.status != tiltctl::Status::Ok || of.status != tiltctl::Status::Ok) continue;
    ++compared;
    // Achieved wrenches agree to 1e-3 of the axis scale (float's tolerances are 1e-4 .. 1e-5).
    const Eigen::Matrix<double, 6, 1> diff =
        (of.achieved.cast<double>() - od.achieved).cwiseQuotient(ad.wrench_scale);
    CHECK(diff.cwiseAbs().maxCoeff() < 1e-3);
  }
  CHECK(compared > 0);
}
