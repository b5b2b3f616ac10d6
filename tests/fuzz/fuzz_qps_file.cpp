// libFuzzer target: tiltctl::io::parse_qps on arbitrary bytes. It must return (a sequence or
// an error naming source and line), never crash, hang or allocate without bound; a parsed
// sequence must be self-consistent and solvable, warm-started, without UB.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include <tiltctl/io/qp_file.hpp>
#include <tiltctl/qp.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto r = tiltctl::io::parse_qps<double>(text, "fuzz.qps");
  if (!r.ok()) {
    if (std::string_view(r.message()).substr(0, 8) != "fuzz.qps") std::abort();
    return 0;
  }
  const auto& s = r.value();
  const auto n = s.H.rows();
  if (s.H.cols() != n || s.A.cols() != n) std::abort();
  for (const auto& q : s.qps) {
    if (q.f.size() != n || q.lb.size() != n || q.ub.size() != n || q.lbA.size() != s.A.rows() ||
        q.ubA.size() != s.A.rows())
      std::abort();
  }
  if (n > 0 && n <= 64 && s.A.rows() <= 128) {
    tiltctl::qp::ActiveSetSolver<double> solver;
    tiltctl::qp::ActiveSetSolver<double>::Settings settings;
    settings.max_iterations = 200;
    if (solver.setup(s.H, s.A, settings) == tiltctl::Status::Ok) {
      for (const auto& q : s.qps) {
        solver.solve(q.f, q.lb, q.ub, q.lbA, q.ubA);
        if (solver.iterations() > settings.max_iterations) std::abort();
      }
    }
  }
  return 0;
}
