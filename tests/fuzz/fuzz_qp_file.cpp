// libFuzzer target: tiltctl::io::parse_qp on arbitrary bytes. It must return (a problem or
// an error naming source and line), never crash, hang or allocate without bound; a parsed
// problem must be self-consistent and, when H is positive definite, solvable without UB.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include <tiltctl/io/qp_file.hpp>
#include <tiltctl/qp.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto r = tiltctl::io::parse_qp<double>(text, "fuzz.qp");
  if (!r.ok()) {
    if (std::string_view(r.message()).substr(0, 7) != "fuzz.qp") std::abort();
    return 0;
  }
  const auto& q = r.value();
  const auto n = q.H.rows();
  if (q.H.cols() != n || q.f.size() != n || q.lb.size() != n || q.ub.size() != n ||
      q.A.cols() != n || q.lbA.size() != q.A.rows() || q.ubA.size() != q.A.rows())
    std::abort();
  for (Eigen::Index i = 0; i < n; ++i)
    if (!(q.lb(i) <= q.ub(i))) std::abort();
  if (n > 0 && n <= 64 && q.A.rows() <= 128) {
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
