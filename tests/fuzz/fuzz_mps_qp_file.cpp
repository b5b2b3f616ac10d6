// libFuzzer target: tiltctl::io::parse_mps_qp (standard QPS) on arbitrary bytes. It must
// return (a problem or an error naming source and line), never crash, hang or allocate without
// bound; a parsed problem must be self-consistent — sizes agree with the names it reports, H
// symmetric and finite, bounds ordered, the dense cap kept — and solvable without UB.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <string_view>

#include <tiltctl/io/mps_qp_file.hpp>
#include <tiltctl/qp.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  tiltctl::io::MpsQpInfo info;
  const auto r = tiltctl::io::parse_mps_qp<double>(text, "fuzz.qps", &info);
  if (!r.ok()) {
    if (std::string_view(r.message()).substr(0, 8) != "fuzz.qps") std::abort();
    return 0;
  }
  const auto& q = r.value();
  const auto n = q.H.rows(), m = q.A.rows();
  if (q.H.cols() != n || q.f.size() != n || q.lb.size() != n || q.ub.size() != n ||
      q.A.cols() != n || q.lbA.size() != m || q.ubA.size() != m ||
      info.columns.size() != static_cast<std::size_t>(n) ||
      info.rows.size() != static_cast<std::size_t>(m) ||
      info.integer_columns > info.columns.size())
    std::abort();
  const double nd = static_cast<double>(n), md = static_cast<double>(m);
  if (n == 0 || nd * nd + md * nd > tiltctl::io::kMpsQpMaxDenseEntries) std::abort();
  if (!q.H.allFinite() || !q.A.allFinite() || !q.f.allFinite() || !std::isfinite(q.c0))
    std::abort();
  const double tol = 100 * 2.3e-16 * q.H.cwiseAbs().maxCoeff();
  if ((q.H - q.H.transpose()).cwiseAbs().maxCoeff() > tol) std::abort();
  const double inf = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < n; ++i)
    if (!(q.lb(i) <= q.ub(i)) || q.lb(i) == inf || q.ub(i) == -inf) std::abort();
  for (Eigen::Index i = 0; i < m; ++i)
    if (!(q.lbA(i) <= q.ubA(i)) || q.lbA(i) == inf || q.ubA(i) == -inf) std::abort();
  if (n <= 64 && m <= 128) {
    tiltctl::qp::ActiveSetSolver<double> solver;
    tiltctl::qp::ActiveSetSolver<double>::Settings settings;
    settings.max_iterations = 200;
    if (solver.setup(q.H, q.A, settings) == tiltctl::Status::Ok) {
      solver.solve(q.f, q.lb, q.ub, q.lbA, q.ubA);
      if (solver.iterations() > settings.max_iterations) std::abort();
    }
  }
  return 0;
}
