// .qp / .qps readers: the data files of tests/data read back, and every error names the file,
// the line and the section.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include <tiltctl/io/qp_file.hpp>

using tiltctl::Status;
using tiltctl::io::parse_qp;
using tiltctl::io::parse_qps;

namespace {

const char* const kHs21 =
    "2 1\n"
    "H\n0.02 0\n0 2\n"
    "f\n0 0\n"
    "c0\n-100\n"
    "lb\n2 -50\n"
    "ub\n50 50\n"
    "A\n10 -1\n"
    "lbA\n10\n"
    "ubA\ninf\n";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  REQUIRE(pos != std::string::npos);
  return s.replace(pos, from.size(), to);
}

std::string error_of(const std::string& text) {
  const auto r = parse_qp<double>(text, "p.qp");
  REQUIRE_FALSE(r.ok());
  CHECK(r.status() == Status::InvalidArgument);
  return r.message();
}

}  // namespace

TEST_CASE("a .qp text parses", "[io][qp]") {
  const auto r = parse_qp<double>(kHs21, "hs21.qp");
  REQUIRE(r.ok());
  const auto& q = r.value();
  CHECK(q.H.rows() == 2);
  CHECK(q.H(1, 1) == 2.0);
  CHECK(q.c0 == -100.0);
  CHECK(q.lb(0) == 2.0);
  CHECK(q.A.rows() == 1);
  CHECK(q.A(0, 1) == -1.0);
  CHECK(std::isinf(q.ubA(0)));
  CHECK(q.ubA(0) > 0);
}

TEST_CASE("comments, CRLF, C number formats and zero rows", "[io][qp]") {
  const std::string text =
      "# a comment\r\n2 0\r\nH\r\n0x1p1 0 # hex\r\n0 2.\r\nf\r\n-1e0 +.5\r\nc0\r\n0\r\n"
      "lb\r\n-INF -inf\r\nub\r\nInfinity inf\r\nA\r\nlbA\r\nubA\r\n\r\n";
  const auto r = parse_qp<float>(text, "zero.qp");
  REQUIRE(r.ok());
  CHECK(r.value().H(0, 0) == 2.0f);
  CHECK(r.value().f(1) == 0.5f);
  CHECK(r.value().A.rows() == 0);
  CHECK(r.value().A.cols() == 2);
  CHECK(r.value().lbA.size() == 0);
}

TEST_CASE("errors name file, line and section", "[io][qp]") {
  CHECK(error_of(replace(kHs21, "lb\n2 -50", "lb\n2 x")) ==
        "p.qp:10:3: section \"lb\": expected a number, found \"x\"");
  CHECK(error_of(replace(kHs21, "lb\n2 -50", "lb\n2 -50 3")) ==
        "p.qp:10: section \"lb\": expected 2 numbers, found 3");
  CHECK(error_of(replace(kHs21, "ub\n50 50", "ub\n1 50")) ==
        "p.qp:12:1: section \"ub\": entry 1 (1) is below the lower bound (2)");
  CHECK(error_of(replace(kHs21, "lb\n2 -50\n", "")) ==
        "p.qp:9: expected section \"lb\", found \"ub\"");
  CHECK(error_of("2 1\nH\n1 0\n0 1\n# a comment long enough to make the sizes plausible\n") ==
        "p.qp: unexpected end of file: expected section \"f\"");
  CHECK(error_of(replace(kHs21, "0.02 0\n0 2", "0.02 1\n0 2")) ==
        "p.qp:4: section \"H\": not symmetric: H(2,1) differs from H(1,2)");
  CHECK(error_of(replace(kHs21, "f\n0 0", "f\n0 inf")) ==
        "p.qp:6:3: section \"f\": expected a finite number, found \"inf\"");
  CHECK(error_of(replace(kHs21, "lbA\n10", "lbA\nnan")) ==
        "p.qp:16:1: section \"lbA\": expected a number (not nan), found \"nan\"");
  CHECK(error_of(replace(kHs21, "c0\n-100", "c0\n1e999")) ==
        "p.qp:8:1: section \"c0\": number \"1e999\" is out of range for double");
  CHECK(error_of(replace(kHs21, "2 1\n", "2 -1\n")) ==
        "p.qp:1:3: header: expected a non-negative integer, found \"-1\"");
  CHECK(error_of(replace(kHs21, "2 1\n", "2\n")) ==
        "p.qp:1: header: expected 2 integers, found 1 entries");
  CHECK(error_of(std::string(kHs21) + "extra\n") ==
        "p.qp:19:1: unexpected content after the last section: \"extra\"");
  CHECK(error_of("") == "p.qp: empty file: expected the header line");
  CHECK(error_of("100000 100000\nH\n") ==
        "p.qp:1: header: the sizes need more numbers than the file can hold");
  CHECK(error_of(replace(kHs21, "lb\n2 -50", "lb\ninf -50")).find("section \"ub\": entry 1") !=
        std::string::npos);
}

TEST_CASE("a .qps text parses, and its errors are located", "[io][qp]") {
  const std::string text =
      "2 1 2\nH\n2 0\n0 2\nA\n1 1\n"
      "qp\nf\n1 1\nlb\n-1 -1\nub\n1 1\nlbA\n-inf\nubA\n1\n"
      "qp\nf\n-1 -1\nlb\n-1 -1\nub\n1 1\nlbA\n0\nubA\n0\n";
  const auto r = parse_qps<double>(text, "s.qps");
  REQUIRE(r.ok());
  REQUIRE(r.value().qps.size() == 2);
  CHECK(r.value().qps[1].f(0) == -1.0);
  CHECK(r.value().qps[1].ubA(0) == 0.0);
  const auto bad = parse_qps<double>(replace(text, "lbA\n0\n", "lbA\n2\n"), "s.qps");
  REQUIRE_FALSE(bad.ok());
  CHECK(std::string(bad.message()) ==
        "s.qps:28:1: section \"ubA\": entry 1 (0) is below the lower bound (2)");
  const auto missing = parse_qps<double>(replace(text, "qp\nf\n-1", "f\n-1"), "s.qps");
  REQUIRE_FALSE(missing.ok());
  CHECK(std::string(missing.message()) == "s.qps:18: expected section \"qp\", found \"f\"");
}

TEST_CASE("the bundled data files read", "[io][qp]") {
  const std::string dir = TILTCTL_TEST_DATA_DIR;
  const auto hs76 = tiltctl::io::read_qp<double>(dir + "/maros_meszaros/HS76.qp");
  REQUIRE(hs76.ok());
  CHECK(hs76.value().A.rows() == 3);
  CHECK(std::isinf(hs76.value().lbA(0)));
  const auto seq = tiltctl::io::read_qps<double>(dir + "/qp_sequences/mpc18x6.qps");
  REQUIRE(seq.ok());
  CHECK(seq.value().qps.size() == 500);
  CHECK(seq.value().H.rows() == 12);
  const auto none = tiltctl::io::read_qp<double>(dir + "/no_such_file.qp");
  REQUIRE_FALSE(none.ok());
  CHECK(std::string(none.message()).find("no_such_file.qp: cannot open file") != std::string::npos);
}
