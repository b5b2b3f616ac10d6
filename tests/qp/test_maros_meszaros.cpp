// The dense positive-definite Maros–Mészáros problems (tests/data/maros_meszaros): every one
// solved, objective within 1e-6 relative of REFERENCE.tsv (HS268/S268, whose optimum is 0:
// 1e-6 absolute), KKT residuals checked independently.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <tiltctl/io/qp_file.hpp>
#include <tiltctl/qp.hpp>

#include "qp_test_support.hpp"

using tiltctl::Status;

namespace {

std::map<std::string, double> reference_objectives() {
  std::ifstream in(std::string(TILTCTL_TEST_DATA_DIR) + "/maros_meszaros/REFERENCE.tsv");
  std::map<std::string, double> ref;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string name, n, m, obj;
    if (std::getline(ss, name, '\t') && std::getline(ss, n, '\t') && std::getline(ss, m, '\t') &&
        std::getline(ss, obj, '\t'))
      ref[name] = std::strtod(obj.c_str(), nullptr);
  }
  return ref;
}

// The three problems with n >= 300 (MOSARQP2 900x600, QPCBOEI1 384x318, QPCSTAIR 467x356)
// dominate a Debug+sanitizer run (about 60 s of it, the O(n^3 + n^2 m + n m^2) setup at -O0);
// they have their own test case, tagged [large], so such a job can choose `~[large]`.
bool is_large(const std::string& name) {
  return name == "MOSARQP2" || name == "QPCBOEI1" || name == "QPCSTAIR";
}

void check_problem(const std::string& name, double objective) {
  const auto file = tiltctl::io::read_qp<double>(std::string(TILTCTL_TEST_DATA_DIR) +
                                                 "/maros_meszaros/" + name + ".qp");
  REQUIRE(file.ok());
  const auto& q = file.value();
  tiltctl::qp::ActiveSetSolver<double> s;
  tiltctl::qp::ActiveSetSolver<double>::Settings set;
  set.max_iterations = 2000;
  REQUIRE(s.setup(q.H, q.A, set) == Status::Ok);
  REQUIRE(s.solve(q.f, q.lb, q.ub, q.lbA, q.ubA) == Status::Ok);
  CHECK(s.iterations() <= set.max_iterations);
  const double obj = s.objective() + q.c0;
  const bool zero_optimum = name == "HS268" || name == "S268";
  INFO(name << ": objective " << obj << " reference " << objective << " iterations "
            << s.iterations());
  if (zero_optimum)
    CHECK(std::abs(obj - objective) < 1e-6);
  else
    CHECK(std::abs(obj - objective) <= 1e-6 * std::abs(objective));
  qp_test::Problem p;
  p.H = q.H;
  p.A = q.A;
  p.f = q.f;
  p.lb = q.lb;
  p.ub = q.ub;
  p.lbA = q.lbA;
  p.ubA = q.ubA;
  CHECK(qp_test::kkt(p, s.x(), s.multipliers_bounds(), s.multipliers_constraints()).max() < 1e-8);
}

}  // namespace

TEST_CASE("Maros-Meszaros dense positive-definite problems", "[qp][maros]") {
  const auto ref = reference_objectives();
  REQUIRE(ref.size() == 20);
  for (const auto& [name, objective] : ref) {
    if (is_large(name)) continue;  // below
    DYNAMIC_SECTION(name) { check_problem(name, objective); }
  }
}

TEST_CASE("Maros-Meszaros dense positive-definite problems, n >= 300", "[qp][maros][large]") {
  const auto ref = reference_objectives();
  REQUIRE(ref.size() == 20);
  int large = 0;
  for (const auto& [name, objective] : ref) {
    if (!is_large(name)) continue;
    ++large;
    DYNAMIC_SECTION(name) { check_problem(name, objective); }
  }
  CHECK(large == 3);
}
