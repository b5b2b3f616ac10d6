// Matrix text files: round trips are bit-exact, every error says where and what.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <tiltctl/io.hpp>
#include <tiltctl/io/detail/text_reader.hpp>

namespace {

namespace fs = std::filesystem;
using tiltctl::MatrixX;
using tiltctl::Status;
using tiltctl::io::format_matrix;
using tiltctl::io::MatrixReadOptions;
using tiltctl::io::parse_matrix;
using tiltctl::io::read_matrix;
using tiltctl::io::write_matrix;

// A fresh directory under the system temp dir, removed at the end of the test.
struct TempDir {
  fs::path path;
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "tiltctl_io_XXXXXX").string();
    REQUIRE(::mkdtemp(&tmpl[0]) != nullptr);
    path = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const char* name) const { return (path / name).string(); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

// Equal bits, except that any two NaNs of the same sign are equal (the text keeps no payload).
template <class Scalar>
bool same_value(Scalar a, Scalar b) {
  if (std::isnan(a) || std::isnan(b)) {
    return std::isnan(a) && std::isnan(b) && std::signbit(a) == std::signbit(b);
  }
  return std::memcmp(&a, &b, sizeof a) == 0;
}

template <class Scalar>
bool same_matrix(const MatrixX<Scalar>& A, const MatrixX<Scalar>& B) {
  if (A.rows() != B.rows() || A.cols() != B.cols()) return false;
  for (Eigen::Index j = 0; j < A.cols(); ++j) {
    for (Eigen::Index i = 0; i < A.rows(); ++i) {
      if (!same_value(A(i, j), B(i, j))) return false;
    }
  }
  return true;
}

// Uniformly random bit patterns: every sign, exponent (subnormals, inf, NaN) and mantissa.
template <class Scalar>
Scalar random_bits(std::mt19937_64& rng) {
  using Bits = std::conditional_t<sizeof(Scalar) == 4, std::uint32_t, std::uint64_t>;
  const auto bits = static_cast<Bits>(rng());
  Scalar x;
  std::memcpy(&x, &bits, sizeof x);
  return x;
}

template <class Scalar>
std::vector<Scalar> special_values() {
  using L = std::numeric_limits<Scalar>;
  return {Scalar(0),
          -Scalar(0),
          Scalar(1),
          -Scalar(1),
          Scalar(0.1),
          L::infinity(),
          -L::infinity(),
          L::quiet_NaN(),
          -L::quiet_NaN(),
          L::denorm_min(),
          -L::denorm_min(),
          L::min(),
          L::max(),
          L::lowest(),
          L::epsilon(),
          Scalar(1) / Scalar(3),
          L::min() / Scalar(3)};
}

}  // namespace

TEMPLATE_TEST_CASE("format/parse round trip is bit-exact", "[io][matrix_io]", float, double) {
  using Scalar = TestType;
  std::mt19937_64 rng(20261213);

  SECTION("random values of several magnitudes") {
    std::normal_distribution<double> normal;
    std::uniform_int_distribution<int> exponent(-30, 30);
    for (int trial = 0; trial < 50; ++trial) {
      const auto rows = static_cast<Eigen::Index>(1 + trial % 7);
      const auto cols = static_cast<Eigen::Index>(1 + (trial * 3) % 11);
      MatrixX<Scalar> M(rows, cols);
      for (Eigen::Index k = 0; k < M.size(); ++k) {
        M.data()[k] = static_cast<Scalar>(normal(rng) * std::pow(10.0, exponent(rng)));
      }
      const auto back = parse_matrix<Scalar>(format_matrix(M));
      REQUIRE(back.ok());
      CHECK(same_matrix(M, back.value()));
    }
  }

  SECTION("random bit patterns: subnormals, inf, NaN, negative zero") {
    for (int trial = 0; trial < 40; ++trial) {
      MatrixX<Scalar> M(5, 9);
      for (Eigen::Index k = 0; k < M.size(); ++k) M.data()[k] = random_bits<Scalar>(rng);
      MatrixReadOptions any;
      any.allow_non_finite = true;  // the bits include inf and NaN
      const auto back = parse_matrix<Scalar>(format_matrix(M, "random bits"), "<string>", any);
      REQUIRE(back.ok());
      CHECK(same_matrix(M, back.value()));
    }
  }

  SECTION("special values, through a file") {
    const std::vector<Scalar> v = special_values<Scalar>();
    MatrixX<Scalar> M(1, static_cast<Eigen::Index>(v.size()));
    for (std::size_t k = 0; k < v.size(); ++k) M(0, static_cast<Eigen::Index>(k)) = v[k];
    MatrixX<Scalar> M2 = M.transpose();
    TempDir dir;
    for (const MatrixX<Scalar>* m : {&M, &M2}) {
      const std::string path = dir.file("special.txt");
      const auto w = write_matrix(path, *m, "special values\nsecond comment line");
      REQUIRE(w.ok());
      // read_matrix refuses the inf and NaN entries by default, and reads them when allowed.
      const auto strict = read_matrix<Scalar>(path, m->rows(), m->cols());
      CHECK_FALSE(strict.ok());
      CHECK(std::string(strict.message()).find(": expected a finite number, found ") !=
            std::string::npos);
      MatrixReadOptions any;
      any.expected_rows = m->rows();
      any.expected_cols = m->cols();
      any.allow_non_finite = true;
      const auto back = read_matrix<Scalar>(path, any);
      REQUIRE(back.ok());
      CHECK(same_matrix(*m, back.value()));
      CHECK(std::signbit(back.value()(1 % m->rows(), 1 % m->cols())));  // -0 stays -0
    }
  }

  SECTION("empty matrices are written as comments and read back when expected") {
    for (const auto& size : {std::pair<Eigen::Index, Eigen::Index>{0, 3}, {4, 0}, {0, 0}}) {
      const MatrixX<Scalar> E(size.first, size.second);
      const std::string text = format_matrix(E, "nothing here");
      CHECK(text == "# nothing here\n# empty " + std::to_string(size.first) + "x" +
                        std::to_string(size.second) + " matrix\n");
      const auto back = parse_matrix<Scalar>(text, "e.txt", size.first, size.second);
      REQUIRE(back.ok());
      CHECK(back.value().rows() == size.first);
      CHECK(back.value().cols() == size.second);
      // Without the expectation, a text with no rows is an error.
      CHECK_FALSE(parse_matrix<Scalar>(text, "e.txt").ok());
    }
  }
}

TEST_CASE("format_matrix writes %.17g / %.9g with LF ends and # comments", "[io][matrix_io]") {
  Eigen::Matrix2d M;
  M << 1, 0.5, -0.0, std::numeric_limits<double>::infinity();
  CHECK(format_matrix(M) == "1 0.5\n-0 inf\n");
  CHECK(format_matrix(M, "K_att\n\nfrom design_lqr\n") ==
        "# K_att\n#\n# from design_lqr\n1 0.5\n-0 inf\n");
  Eigen::Vector2d v(0.1, -std::numeric_limits<double>::quiet_NaN());
  CHECK(format_matrix(v.transpose()) == "0.10000000000000001 -nan\n");
  CHECK(format_matrix(Eigen::Matrix<float, 1, 2>(0.1f, 1e-45f)) == "0.100000001 1.40129846e-45\n");
  // Expressions are evaluated: a product, a block.
  CHECK(format_matrix(M.topRows(1) * 2.0) == "2 1\n");
}

TEST_CASE("parse_matrix accepts the C number forms, comments, blank lines and CRLF",
          "[io][matrix_io]") {
  SECTION("layout") {
    const auto r = parse_matrix("# header\n\n  1\t2   3  # trailing comment\n#\n4 5 6");
    REQUIRE(r.ok());
    Eigen::Matrix<double, 2, 3> expected;
    expected << 1, 2, 3, 4, 5, 6;
    CHECK(r.value() == expected);
  }
  SECTION("CRLF and a lone CR between fields") {
    const auto r = parse_matrix("1 2\r\n3\r4\r\n\r\n# c\r\n");
    REQUIRE(r.ok());
    CHECK(r.value() == (Eigen::Matrix2d() << 1, 2, 3, 4).finished());
  }
  SECTION("number forms") {
    const auto r = parse_matrix("+1 -2.5e-3 .5 5. 0x1.8p3 -0X10 1E+2 4.9406564584124654e-324");
    REQUIRE(r.ok());
    const MatrixX<double>& m = r.value();
    CHECK(m(0, 0) == 1.0);
    CHECK(m(0, 1) == -2.5e-3);
    CHECK(m(0, 2) == 0.5);
    CHECK(m(0, 3) == 5.0);
    CHECK(m(0, 4) == 12.0);
    CHECK(m(0, 5) == -16.0);
    CHECK(m(0, 6) == 100.0);
    CHECK(m(0, 7) == std::numeric_limits<double>::denorm_min());
  }
  SECTION("inf and nan in any case") {
    MatrixReadOptions any;
    any.allow_non_finite = true;
    const auto r = parse_matrix("inf -INF +Inf Infinity nan NaN -nan NAN(123)", "<string>", any);
    REQUIRE(r.ok());
    const MatrixX<double>& m = r.value();
    CHECK(m(0, 0) == std::numeric_limits<double>::infinity());
    CHECK(m(0, 1) == -std::numeric_limits<double>::infinity());
    CHECK(m(0, 2) == std::numeric_limits<double>::infinity());
    CHECK(m(0, 3) == std::numeric_limits<double>::infinity());
    for (Eigen::Index j = 4; j < 8; ++j) CHECK(std::isnan(m(0, j)));
    CHECK(std::signbit(m(0, 6)));
  }
  SECTION("float rounds the decimal text once, not via double") {
    // 1.00000005960464477539062500000001 is just above the midpoint of two floats: a double
    // in between would round it to the midpoint, then to even (1.0f), which is wrong.
    const auto r = parse_matrix<float>("1.00000005960464477539062500000001");
    REQUIRE(r.ok());
    CHECK(r.value()(0, 0) == std::nextafter(1.0f, 2.0f));
  }
  SECTION("a Matlab save -ascii file from the test data") {
    const auto r =
        read_matrix(std::string(TILTCTL_TEST_DATA_DIR) + "/io/matlab_ascii_2x4.txt", 2, 4);
    REQUIRE(r.ok());
    CHECK(r.value()(0, 1) == -0.34);
    CHECK(r.value()(1, 3) == 3.1415927);
  }
}

TEMPLATE_TEST_CASE("parse_matrix errors name the source, line, column and field", "[io][matrix_io]",
                   float, double) {
  using Scalar = TestType;
  const std::string type = std::is_same<Scalar, float>::value ? "float" : "double";
  const auto message = [](const std::string& text, const MatrixReadOptions& options = {}) {
    const auto r = parse_matrix<Scalar>(text, "gains.txt", options);
    CHECK(r.status() == (r.ok() ? Status::Ok : Status::InvalidArgument));
    return std::string(r.message());
  };

  SECTION("a field that is not a number") {
    // Line 3, column 14: after a comment line and a blank line.
    CHECK(message("# K\n\n1 2 3 4 5 6  0.5x\n") ==
          "gains.txt:3:14: expected a number, found \"0.5x\"");
    CHECK(message("1 2,5") == "gains.txt:1:3: expected a number, found \"2,5\"");
    for (const char* bad : {"--1", "+-1", "-+1", "1e", "e5", "0x", "0xnan", "0x-1", "nan(", "inf1",
                            "1..2", "1e5.0", "one", "-", "+", "."}) {
      CHECK(message(std::string("0 ") + bad) ==
            std::string("gains.txt:1:3: expected a number, found \"") + bad + "\"");
    }
  }
  SECTION("unprintable and long fields are escaped and cut") {
    CHECK(message(std::string("1 \x01\"\\\xff", 6)) ==
          "gains.txt:1:3: expected a number, found \"\\x01\\\"\\\\\\xff\"");
    CHECK(message(std::string("1 a\0b", 5)) ==
          "gains.txt:1:3: expected a number, found \"a\\x00b\"");
    const std::string long_token(100, 'x');
    CHECK(message(long_token) ==
          "gains.txt:1:1: expected a number, found \"" + std::string(40, 'x') + "...\"");
  }
  SECTION("out of range: too large, or rounding to zero") {
    CHECK(message("1 1e999") == "gains.txt:1:3: number \"1e999\" is out of range for " + type);
    CHECK(message("1\n-1e999") == "gains.txt:2:1: number \"-1e999\" is out of range for " + type);
    CHECK(message("1e-400") == "gains.txt:1:1: number \"1e-400\" is out of range for " + type);
    if (std::is_same<Scalar, float>::value) {
      CHECK(message("1e39") == "gains.txt:1:1: number \"1e39\" is out of range for float");
      CHECK(message("1e-46") == "gains.txt:1:1: number \"1e-46\" is out of range for float");
    }
  }
  SECTION("non-finite entries are refused unless the caller allows them") {
    CHECK(message("1 2\n3 nan") == "gains.txt:2:3: expected a finite number, found \"nan\"");
    CHECK(message("-inf") == "gains.txt:1:1: expected a finite number, found \"-inf\"");
    CHECK(message("1 Infinity") ==
          "gains.txt:1:3: expected a finite number, found \"Infinity\"");
    CHECK(message("1 2\n3 4").empty());
    CHECK(parse_matrix<Scalar>("1 nan", "gains.txt", 1, 2).status() == Status::InvalidArgument);
    MatrixReadOptions any;
    any.allow_non_finite = true;
    CHECK(message("1 2\n3 nan", any).empty());
    CHECK(message("-inf", any).empty());
  }
  SECTION("ragged rows") {
    CHECK(message("# 2 columns\n1 2\n3 4\n5 6 7\n") ==
          "gains.txt:4: row has 3 entries but row 1 has 2");
    CHECK(message("1 2\n\n3\n") == "gains.txt:3: row has 1 entry but row 1 has 2");
  }
  SECTION("dimension checks") {
    const std::string two_by_six = "1 2 3 4 5 6\n1 2 3 4 5 6\n";
    MatrixReadOptions o;
    o.expected_rows = 2;
    o.expected_cols = 8;
    CHECK(message(two_by_six, o) == "gains.txt: expected 2x8 matrix, found 2x6");
    o.expected_cols = 6;
    CHECK(message(two_by_six, o).empty());
    o.expected_rows = 3;
    o.expected_cols = -1;
    CHECK(message(two_by_six, o) == "gains.txt: expected a matrix with 3 rows, found 2x6");
    o.expected_rows = -1;
    o.expected_cols = 1;
    CHECK(message(two_by_six, o) == "gains.txt: expected a matrix with 1 column, found 2x6");
    o.expected_rows = 0;
    o.expected_cols = 6;
    CHECK(message(two_by_six, o) == "gains.txt: expected 0x6 matrix, found 2x6");
    // The simple overload checks the same.
    const auto r = parse_matrix<Scalar>(two_by_six, "gains.txt", 2, 8);
    CHECK(std::string(r.message()) == "gains.txt: expected 2x8 matrix, found 2x6");
  }
  SECTION("no rows") {
    const std::string no_rows =
        "gains.txt: no rows (the text is empty or holds only comments and blank lines)";
    CHECK(message("") == no_rows);
    CHECK(message("\n  \r\n# only a comment\n\t\n") == no_rows);
  }
  SECTION("the default source name") {
    CHECK(std::string(parse_matrix<Scalar>("x").message()) ==
          "<string>:1:1: expected a number, found \"x\"");
  }
}

TEST_CASE("read_matrix / write_matrix file errors", "[io][matrix_io]") {
  TempDir dir;
  SECTION("missing file") {
    const std::string path = dir.file("missing.txt");
    const auto r = read_matrix(path);
    CHECK(r.status() == Status::InvalidArgument);
    CHECK(std::string(r.message()) == path + ": cannot open file (No such file or directory)");
  }
  SECTION("a directory") {
    const auto r = read_matrix(dir.path.string());
    CHECK(r.status() == Status::InvalidArgument);
    CHECK(std::string(r.message()) ==
          dir.path.string() + ": not a regular file (a directory); give a regular file");
  }
  SECTION("parse errors name the path") {
    const std::string path = dir.file("gains.txt");
    REQUIRE(write_matrix(path, Eigen::Matrix<double, 2, 6>::Ones()).ok());
    const auto r = read_matrix(path, 2, 8);
    CHECK(std::string(r.message()) == path + ": expected 2x8 matrix, found 2x6");
    MatrixReadOptions o;
    o.expected_cols = 6;
    CHECK(read_matrix<float>(path, o).ok());
  }
  SECTION("cannot write") {
    const std::string path = dir.file("no/such/dir/gains.txt");
    const auto w = write_matrix(path, Eigen::Matrix2d::Identity());
    CHECK(w.status() == Status::InvalidArgument);
    CHECK(std::string(w.message()) ==
          path + ": cannot open file for writing (No such file or directory)");
  }
  SECTION("write replaces the file, fixed-size and expression inputs") {
    const std::string path = dir.file("k.txt");
    REQUIRE(write_matrix(path, Eigen::Matrix3d::Identity()).ok());
    const Eigen::Matrix<float, 2, 3> F = Eigen::Matrix<float, 2, 3>::Random();
    REQUIRE(write_matrix(path, F.transpose(), "K'").ok());
    const auto r = read_matrix<float>(path, 3, 2);
    REQUIRE(r.ok());
    CHECK(r.value() == F.transpose());
  }
}

TEST_CASE("text_reader: cursor, tokens, integers, quoting", "[io][text_reader]") {
  namespace d = tiltctl::io::detail;
  SECTION("lines and token columns") {
    d::LineCursor cursor("a b\n\n  # c\n\tx  y # z\r\nlast");
    std::vector<d::Token> t;
    REQUIRE(cursor.next_tokens(t));
    CHECK(cursor.line_number() == 1);
    REQUIRE(t.size() == 2);
    CHECK(t[1].text == "b");
    CHECK(t[1].column == 3);
    REQUIRE(cursor.next_tokens(t));
    CHECK(cursor.line_number() == 4);
    REQUIRE(t.size() == 2);
    CHECK(t[0].text == "x");
    CHECK(t[0].column == 2);
    CHECK(t[1].column == 5);
    CHECK(t[1].line == 4);
    REQUIRE(cursor.next_tokens(t));
    CHECK(t[0].text == "last");
    CHECK(cursor.at_end());
    CHECK_FALSE(cursor.next_tokens(t));
    CHECK(t.empty());
  }
  SECTION("integers") {
    long long v = 7;
    CHECK(d::parse_integer("42", v) == d::NumberStatus::Ok);
    CHECK(v == 42);
    CHECK(d::parse_integer("+3", v) == d::NumberStatus::Ok);
    CHECK(v == 3);
    CHECK(d::parse_integer("-3", v) == d::NumberStatus::Ok);
    CHECK(v == -3);
    for (const char* bad : {"", "+", "-", "+-1", "--1", "1.0", "1e3", "0x10", " 1", "1 "}) {
      CHECK(d::parse_integer(bad, v) == d::NumberStatus::NotANumber);
    }
    CHECK(d::parse_integer("99999999999999999999", v) == d::NumberStatus::OutOfRange);
    unsigned u = 0;
    CHECK(d::parse_integer("-1", u) == d::NumberStatus::NotANumber);
    CHECK(v == -3);  // untouched on failure
  }
  SECTION("number_error and location") {
    const d::Token tok{"12q", 3, 7};
    CHECK(d::number_error<long long>("a.qp", tok, d::NumberStatus::NotANumber, "an integer") ==
          "a.qp:3:7: expected an integer, found \"12q\"");
    CHECK(d::location("a.qp", std::size_t{9}) == "a.qp:9");
  }
}
