// Standard QPS reader: hand-written files of known problems read as the same problems in the
// project's .qp format and solve to the reference objectives; every BOUNDS type and RANGES
// case against its closed form; each malformed record named by line, column, section, field.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include <tiltctl/io/mps_qp_file.hpp>
#include <tiltctl/io/qp_file.hpp>
#include <tiltctl/qp.hpp>

using tiltctl::Status;
using tiltctl::io::MpsQpInfo;
using tiltctl::io::parse_mps_qp;
using tiltctl::io::QpProblem;
using tiltctl::io::read_mps_qp;

namespace {

const std::string kMpsDataDir = std::string(TILTCTL_TEST_DATA_DIR);
constexpr double kMpsInf = std::numeric_limits<double>::infinity();

/// objective_cvxopt of REFERENCE.tsv (an interior-point solve at tight tolerances).
double reference_objective(const std::string& name) {
  std::ifstream in(kMpsDataDir + "/maros_meszaros/REFERENCE.tsv");
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string first, n, m, objective;
    row >> first >> n >> m >> objective;
    if (first == name) return std::strtod(objective.c_str(), nullptr);
  }
  FAIL("no reference for " << name);
  return 0.0;
}

struct Solved {
  Status status;
  double objective;
  Eigen::VectorXd x;
};

Solved mps_solve(const QpProblem<double>& q) {
  tiltctl::qp::ActiveSetSolver<double> solver;
  REQUIRE(solver.setup(q.H, q.A) == Status::Ok);
  const Status s = solver.solve(q.f, q.lb, q.ub, q.lbA, q.ubA);
  return {s, solver.objective() + q.c0, solver.x()};
}

QpProblem<double> read_both(const std::string& name, QpProblem<double>& qp_form) {
  const auto qps = read_mps_qp<double>(kMpsDataDir + "/io/qps/" + name + ".qps");
  INFO(qps.message());
  REQUIRE(qps.ok());
  const auto qp = tiltctl::io::read_qp<double>(kMpsDataDir + "/maros_meszaros/" + name + ".qp");
  REQUIRE(qp.ok());
  qp_form = qp.value();
  return qps.value();
}

void same_objective_and_bounds(const QpProblem<double>& a, const QpProblem<double>& b) {
  CHECK(a.H == b.H);
  CHECK(a.f == b.f);
  CHECK(a.c0 == b.c0);
  CHECK(a.lb == b.lb);
  CHECK(a.ub == b.ub);
}

std::string mps_error_of(const std::string& text) {
  const auto r = parse_mps_qp<double>(text, "p.qps");
  REQUIRE_FALSE(r.ok());
  CHECK(r.status() == Status::InvalidArgument);
  return r.message();
}

// A small valid file the error cases edit one record at a time.
const char* const kMpsBase =
    "NAME T\n"         // 1
    "ROWS\n"           // 2
    " N obj\n"         // 3
    " L c1\n"          // 4
    "COLUMNS\n"        // 5
    " x obj 1 c1 1\n"  // 6
    " y c1 1\n"        // 7
    "RHS\n"            // 8
    " rhs c1 4\n"      // 9
    "BOUNDS\n"         // 10
    " UP bnd x 3\n"    // 11
    "QUADOBJ\n"        // 12
    " x x 2\n"         // 13
    " y y 2\n"         // 14
    "ENDATA\n";        // 15

std::string mps_edit(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  REQUIRE(pos != std::string::npos);
  return s.replace(pos, from.size(), to);
}

}  // namespace

TEST_CASE("HS21 in standard QPS is HS21 of the .qp set, and solves to -99.96", "[io][mps]") {
  QpProblem<double> qp;
  const QpProblem<double> q = read_both("HS21", qp);
  same_objective_and_bounds(q, qp);
  CHECK(q.c0 == -100.0);  // minus the objective row's RHS
  CHECK(q.A == qp.A);
  CHECK(q.lbA == qp.lbA);
  CHECK(q.ubA == qp.ubA);
  const Solved s = mps_solve(q);
  REQUIRE(s.status == Status::Ok);
  CHECK(s.objective == Approx(reference_objective("HS21")).epsilon(1e-9));
  CHECK(s.objective == Approx(-99.96).epsilon(1e-12));
}

TEST_CASE("HS35 with a full QMATRIX: the same problem with the row written as <=", "[io][mps]") {
  QpProblem<double> qp;
  const QpProblem<double> q = read_both("HS35", qp);
  same_objective_and_bounds(q, qp);
  // The .qp form writes -x1 - x2 - 2 x3 >= -3; the QPS file x1 + x2 + 2 x3 <= 3.
  CHECK(q.A == -qp.A);
  CHECK(q.lbA == -qp.ubA);
  CHECK(q.ubA == -qp.lbA);
  const Solved s = mps_solve(q);
  REQUIRE(s.status == Status::Ok);
  CHECK(s.objective == Approx(reference_objective("HS35")).epsilon(1e-9));
  CHECK(s.x(0) == Approx(4.0 / 3.0));
  CHECK(s.x(1) == Approx(7.0 / 9.0));
  CHECK(s.x(2) == Approx(4.0 / 9.0));
}

TEST_CASE("HS118 with ranged G and L rows is HS118 of the .qp set", "[io][mps]") {
  QpProblem<double> qp;
  const QpProblem<double> q = read_both("HS118", qp);
  same_objective_and_bounds(q, qp);
  CHECK(q.A == qp.A);
  CHECK(q.lbA == qp.lbA);
  CHECK(q.ubA == qp.ubA);
  const Solved s = mps_solve(q);
  REQUIRE(s.status == Status::Ok);
  CHECK(s.objective == Approx(reference_objective("HS118")).epsilon(1e-9));
}

TEST_CASE("every BOUNDS type and RANGES case, the constant, markers, free rows", "[io][mps]") {
  MpsQpInfo info;
  const auto r = read_mps_qp<double>(kMpsDataDir + "/io/qps/BNDRNG.qps", &info);
  INFO(r.message());
  REQUIRE(r.ok());
  const auto& q = r.value();
  const Eigen::Matrix<double, 14, 1> lb =
      (Eigen::Matrix<double, 14, 1>() << 0, -3, 2, -kMpsInf, -kMpsInf, 1, 0, 2, -kMpsInf, -kMpsInf,
       -kMpsInf, -kMpsInf, -kMpsInf, -kMpsInf)
          .finished();
  const Eigen::Matrix<double, 14, 1> ub =
      (Eigen::Matrix<double, 14, 1>() << 4, kMpsInf, 2, kMpsInf, kMpsInf, kMpsInf, 1, 5, -2,
       kMpsInf, kMpsInf, kMpsInf, kMpsInf, kMpsInf)
          .finished();
  CHECK(q.lb == lb);  // UP 4 | LO | FX | FR | MI | LO, UP, PL | BV | LI, UI | UP -2 frees below
  CHECK(q.ub == ub);
  // E R>0: [r, r+|R|]; E R<0: [r-|R|, r]; L: [r-|R|, r]; G: [r, r+|R|]; L, no RHS: [-inf, 0].
  CHECK(q.lbA == (Eigen::Matrix<double, 5, 1>() << 1, -1, 1, -1, -kMpsInf).finished());
  CHECK(q.ubA == (Eigen::Matrix<double, 5, 1>() << 3, 1, 4, 1, 0).finished());
  CHECK(q.A.rows() == 5);
  CHECK(q.A(0, 9) == 2.0);
  CHECK(q.A.cwiseAbs().sum() == 6.0);  // FREE2's entries are dropped
  CHECK(q.H == Eigen::MatrixXd::Identity(14, 14));
  CHECK(q.c0 == 7.0);
  CHECK(info.name == "BNDRNG");
  CHECK(info.objective_row == "COST");
  CHECK(info.dropped_free_rows == 1);
  CHECK(info.integer_columns == 2);  // x7 (marker and BV), x8 (LI, UI)
  CHECK(info.negative_upper_columns == 1);
  CHECK(info.columns.at(13) == "x14");
  CHECK(info.rows.at(4) == "R5");

  // Separable: each x_i is t_i projected on its interval, objective sum 1/2 x^2 - t x + 7.
  const Eigen::Matrix<double, 14, 1> t =
      (Eigen::Matrix<double, 14, 1>() << 10, -5, 0, -7, -8, 9, 3, 6, -6, 5, -4, -2, 3, 2)
          .finished();
  const Eigen::Matrix<double, 14, 1> x_star =
      (Eigen::Matrix<double, 14, 1>() << 4, -3, 2, -7, -8, 9, 1, 5, -6, 1.5, -1, 1, 1, 0)
          .finished();
  CHECK(q.f == -t);
  const Solved s = mps_solve(q);
  REQUIRE(s.status == Status::Ok);
  CHECK((s.x - x_star).cwiseAbs().maxCoeff() < 1e-12);
  CHECK(s.objective == Approx(0.5 * x_star.squaredNorm() - t.dot(x_star) + 7.0).epsilon(1e-12));
}

TEST_CASE("float reading, CRLF, no NAME, no RHS, upper-triangle QUADOBJ", "[io][mps]") {
  const std::string text =
      "ROWS\r\n N f\r\n E e\r\nCOLUMNS\r\n a e 1\r\n b e 1\r\nQUADOBJ\r\n a b 1\r\n a a 2\r\n"
      " b b 2\r\nENDATA\r\n";
  const auto r = parse_mps_qp<float>(text, "t.qps");
  INFO(r.message());
  REQUIRE(r.ok());
  CHECK(r.value().H(1, 0) == 1.0f);
  CHECK(r.value().H(0, 1) == 1.0f);
  CHECK(r.value().lbA(0) == 0.0f);
  CHECK(r.value().ubA(0) == 0.0f);
  CHECK(r.value().f.isZero());
}

TEST_CASE("malformed QPS: each error names line, column, section and field", "[io][mps]") {
  REQUIRE(parse_mps_qp<double>(kMpsBase, "p.qps").ok());
  CHECK(mps_error_of(mps_edit(kMpsBase, " x obj 1 c1 1", " x obj 1 c1 one")) ==
        "p.qps:6:13: section \"COLUMNS\": value: expected a number, found \"one\"");
  CHECK(mps_error_of(mps_edit(kMpsBase, " y c1 1", " y c9 1")) ==
        "p.qps:7:4: section \"COLUMNS\": row name: unknown row \"c9\" (not in ROWS)");
  CHECK(mps_error_of(mps_edit(kMpsBase, " y c1 1", " y c1")) ==
        "p.qps:7: section \"COLUMNS\": expected 3 or 5 fields (column, row, value[, row, value]), "
        "found 2");
  CHECK(mps_error_of(mps_edit(kMpsBase, " y c1 1", " y c1 inf")) ==
        "p.qps:7:7: section \"COLUMNS\": value: expected a finite number, found \"inf\"");
  CHECK(mps_error_of(mps_edit(kMpsBase, " y c1 1", " y c1 1 c1 2")) ==
        "p.qps:7:9: section \"COLUMNS\": row name: column \"y\" gives row \"c1\" twice (first at "
        "line 7)");
  CHECK(mps_error_of(mps_edit(kMpsBase, " L c1", " X c1")) ==
        "p.qps:4:2: section \"ROWS\": row type: expected N, L, G or E, found \"X\"");
  CHECK(mps_error_of(mps_edit(kMpsBase, " L c1", " L obj")) ==
        "p.qps:4:4: section \"ROWS\": row name: \"obj\" declared twice (first at line 3)");
  CHECK(mps_error_of(mps_edit(kMpsBase, " rhs c1 4", " rhs c1 nan")) ==
        "p.qps:9:9: section \"RHS\": value: expected a number (not nan), found \"nan\"");
  CHECK(mps_error_of(mps_edit(kMpsBase, " rhs c1 4", " rhs c1 4\n other c1 5")) ==
        "p.qps:10:2: section \"RHS\": set name: a second set \"other\" (the first is \"rhs\"; "
        "one set is read)");
  CHECK(mps_error_of(mps_edit(kMpsBase, " rhs c1 4", " rhs c1 4 c1 5")) ==
        "p.qps:9:11: section \"RHS\": row name: row \"c1\" given twice (first at line 9)");
  CHECK(mps_error_of(mps_edit(kMpsBase, " rhs c1 4", " rhs obj 1e30")) ==
        "p.qps:9:10: section \"RHS\": value: the objective constant (minus this RHS) must be "
        "finite");
  CHECK(mps_error_of(mps_edit(kMpsBase, " UP bnd x 3", " UQ bnd x 3")) ==
        "p.qps:11:2: section \"BOUNDS\": bound type: expected UP, LO, FX, FR, MI, PL, BV, LI or "
        "UI, found \"UQ\"");
  CHECK(mps_error_of(mps_edit(kMpsBase, " UP bnd x 3", " UP bnd z 3")) ==
        "p.qps:11:9: section \"BOUNDS\": column name: unknown column \"z\" (not in COLUMNS)");
  CHECK(mps_error_of(mps_edit(kMpsBase, " UP bnd x 3", " UP bnd x")) ==
        "p.qps:11: section \"BOUNDS\": expected 4 fields (type, set name, column, value) for UP, "
        "found 3");
  CHECK(mps_error_of(mps_edit(kMpsBase, " UP bnd x 3", " LO bnd x 5\n UP bnd x 3")) ==
        "p.qps:12:2: section \"BOUNDS\": column \"x\": lower bound 5 and upper bound 3 leave no "
        "value");
  CHECK(mps_error_of(mps_edit(kMpsBase, " UP bnd x 3", " FX bnd x 1e20")) ==
        "p.qps:11:11: section \"BOUNDS\": value: FX needs a finite value");
  // An infinite range is one-sided (L: [-inf, 4]); an infinite RHS with a range is empty.
  const std::string one_sided =
      mps_edit(kMpsBase, "RHS\n rhs c1 4\n", "RHS\n rhs c1 4\nRANGES\n rng c1 -1e30\n");
  CHECK(parse_mps_qp<double>(one_sided, "p.qps").value().lbA(0) == -kMpsInf);
  CHECK(mps_error_of(
            mps_edit(kMpsBase, "RHS\n rhs c1 4\n", "RHS\n rhs c1 1e30\nRANGES\n rng c1 1\n")) ==
        "p.qps:11:6: section \"RANGES\": row name: row \"c1\" (L): right-hand side inf and range "
        "1 leave no value of the row");
  CHECK(mps_error_of(
            mps_edit(kMpsBase, "RHS\n rhs c1 4\n", "RHS\n rhs c1 4\nRANGES\n rng obj 1\n")) ==
        "p.qps:11:6: section \"RANGES\": row name: the objective row \"obj\" has no range");
  CHECK(mps_error_of(mps_edit(kMpsBase, " rhs c1 4", " rhs c1 -1e20")) ==
        "p.qps:9:6: section \"RHS\": row name: row \"c1\" (L): right-hand side -inf leave no "
        "value of the row");
  CHECK(mps_error_of(mps_edit(kMpsBase, " x x 2\n y y 2", " x x 2\n y x 1\n x y 1")) ==
        "p.qps:15:2: section \"QUADOBJ\": column name: H(\"x\", \"y\") given twice (first at line "
        "14); QUADOBJ gives each off-diagonal entry once");
  CHECK(
      mps_error_of(
          mps_edit(kMpsBase, "QUADOBJ\n x x 2\n y y 2", "QMATRIX\n x x 2\n y x 1\n y y 2")) ==
      "p.qps:14:2: section \"QMATRIX\": column name: H(\"y\", \"x\") is given but H(\"x\", \"y\") "
      "is not (QMATRIX lists all of H)");
  CHECK(mps_error_of(
            mps_edit(kMpsBase, "QUADOBJ\n x x 2\n y y 2", "QMATRIX\n x y 1\n y x 2\n y y 2")) ==
        "p.qps:13:2: section \"QMATRIX\": value: H(\"x\", \"y\") differs from H(\"y\", \"x\"): H "
        "must "
        "be symmetric");
  CHECK(mps_error_of(mps_edit(kMpsBase, "QUADOBJ\n", "QSECTION c1\n")) ==
        "p.qps:12:10: section \"QSECTION\": expected the objective row \"obj\" (quadratic "
        "constraints are not read)");
  CHECK(mps_error_of(mps_edit(kMpsBase, "BOUNDS", "BOUND")) ==
        "p.qps:10:1: unknown section \"BOUND\" (sections: NAME, ROWS, COLUMNS, RHS, RANGES, "
        "BOUNDS, QUADOBJ, QMATRIX, QSECTION, ENDATA; data lines start with a blank)");
  CHECK(mps_error_of(mps_edit(kMpsBase, " UP bnd x 3", "UP bnd x 3")) ==
        "p.qps:11:1: unknown section \"UP\" (sections: NAME, ROWS, COLUMNS, RHS, RANGES, BOUNDS, "
        "QUADOBJ, QMATRIX, QSECTION, ENDATA; data lines start with a blank)");
}

TEST_CASE("section order, ENDATA, the dense cap", "[io][mps]") {
  CHECK(mps_error_of(mps_edit(kMpsBase, "ENDATA\n", "")) ==
        "p.qps: unexpected end of file in section \"QUADOBJ\": expected ENDATA");
  CHECK(mps_error_of(mps_edit(kMpsBase, "ENDATA\n", "ENDATA\n x\n")) ==
        "p.qps:16:2: unexpected content after ENDATA: \"x\"");
  CHECK(mps_error_of(mps_edit(kMpsBase, "ENDATA\n", "RHS\nENDATA\n")) ==
        "p.qps:15:1: section \"RHS\" twice");
  CHECK(mps_error_of(mps_edit(kMpsBase, "NAME T\nROWS\n N obj\n L c1\n", "NAME T\n")) ==
        "p.qps:2:1: section \"COLUMNS\" out of order (COLUMNS follows ROWS)");
  CHECK(mps_error_of(mps_edit(kMpsBase, "QUADOBJ\n x x 2\n y y 2\n",
                              "QUADOBJ\n x x 2\nQMATRIX\n y y 2\n")) ==
        "p.qps:14:1: section \"QMATRIX\" out of order (one of QUADOBJ, QMATRIX, QSECTION only)");
  CHECK(mps_error_of("NAME T\n x\n") ==
        "p.qps:2:2: data line \"x\" in section \"NAME\", which has none (a section name starts "
        "in column 1)");
  CHECK(mps_error_of("ROWS\n N obj\nCOLUMNS\nENDATA\n") ==
        "p.qps:4: section \"COLUMNS\": no columns");
  CHECK(mps_error_of("") ==
        "p.qps: unexpected end of file in section \"(before NAME)\": expected "
        "ENDATA");
  // 2001 columns: n*n = 4004001 > 4e6, refused before H is allocated.
  std::string big = "ROWS\n N obj\nCOLUMNS\n";
  for (int j = 0; j < 2001; ++j) big += " x" + std::to_string(j) + " obj 1\n";
  big += "ENDATA\n";
  CHECK(mps_error_of(big) ==
        "p.qps:3: section \"COLUMNS\": 2001 columns and 0 rows need n*n + m*n = "
        "4004001 dense entries, more than this dense reader takes (4000000)");
  // The formats do not read each other.
  CHECK(mps_error_of("2 1\nH\n1 0\n0 1\n").find("p.qps:1:1: unknown section \"2\"") == 0);
  CHECK(tiltctl::io::parse_qp<double>(kMpsBase, "p.qp").ok() == false);
}
