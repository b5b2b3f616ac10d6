// libFuzzer target for the matrix text format (tiltctl/io/matrix_io.hpp) and the shared text
// reader under it. Besides "no crash, no leak, no UB", it checks properties and traps on any
// violation:
//  - a parsed matrix survives format -> parse bit for bit (NaN: same sign), with any comment;
//  - the size checks accept exactly the parsed size and refuse every other;
//  - float parses only what double parses, with the same shape;
//  - refusing non-finite entries refuses exactly the inputs that hold one;
//  - a failure is InvalidArgument with a message, and no size expectation turns it into a
//    success, except "no rows" when an empty matrix is expected;
//  - every integer token parse_integer accepts, parse_number reads as the same value.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include <tiltctl/io/detail/text_reader.hpp>
#include <tiltctl/io/matrix_io.hpp>

namespace {

namespace io = tiltctl::io;
using tiltctl::MatrixX;
using tiltctl::Result;
using tiltctl::Status;

void require(bool condition) {
  if (!condition) __builtin_trap();
}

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
  for (Eigen::Index k = 0; k < A.size(); ++k) {
    if (!same_value(A.data()[k], B.data()[k])) return false;
  }
  return true;
}

template <class Scalar>
void require_failure(const Result<MatrixX<Scalar>>& r) {
  require(!r.ok() && r.status() == Status::InvalidArgument && r.message()[0] != '\0');
}

// Non-finite entries allowed: the format's full range (the default refuses them, checked below).
io::MatrixReadOptions any_values(Eigen::Index rows = -1, Eigen::Index cols = -1) {
  io::MatrixReadOptions o;
  o.expected_rows = rows;
  o.expected_cols = cols;
  o.allow_non_finite = true;
  return o;
}

template <class Scalar>
Result<MatrixX<Scalar>> parse_sized(std::string_view text, Eigen::Index rows, Eigen::Index cols) {
  return io::parse_matrix<Scalar>(text, "fuzz", any_values(rows, cols));
}

// Checks the properties for one scalar type; returns the parse result.
template <class Scalar>
Result<MatrixX<Scalar>> check_scalar(std::string_view text) {
  const Result<MatrixX<Scalar>> r = io::parse_matrix<Scalar>(text, "fuzz", any_values());
  if (!r.ok()) {
    require_failure(r);
    const bool no_rows = std::string_view(r.message()).find(": no rows") != std::string_view::npos;
    require_failure(parse_sized<Scalar>(text, 2, 3));
    const Result<MatrixX<Scalar>> empty = parse_sized<Scalar>(text, 0, -1);
    if (no_rows) {
      require(empty.ok() && empty.value().size() == 0);
    } else {
      require_failure(empty);
    }
    return r;
  }
  const MatrixX<Scalar>& M = r.value();
  const Eigen::Index rows = M.rows();
  const Eigen::Index cols = M.cols();
  require(rows > 0 && cols > 0);

  // Round trip, with the input itself as the comment (any bytes, any line ends).
  const std::string comment(text.substr(0, 256));
  for (const std::string* c : {&comment, static_cast<const std::string*>(nullptr)}) {
    const std::string written = io::format_matrix(M, c != nullptr ? *c : std::string());
    const Result<MatrixX<Scalar>> back = io::parse_matrix<Scalar>(written, "written", any_values());
    require(back.ok() && same_matrix(M, back.value()));
  }

  // Size checks: the parsed size passes, any other fails.
  const Result<MatrixX<Scalar>> exact = parse_sized<Scalar>(text, rows, cols);
  require(exact.ok() && same_matrix(M, exact.value()));
  require(parse_sized<Scalar>(text, rows, -1).ok());
  require(parse_sized<Scalar>(text, -1, cols).ok());
  require_failure(parse_sized<Scalar>(text, rows + 1, cols));
  require_failure(parse_sized<Scalar>(text, rows, cols + 1));
  require_failure(parse_sized<Scalar>(text, rows - 1, -1));
  require_failure(parse_sized<Scalar>(text, -1, cols - 1));
  require_failure(parse_sized<Scalar>(text, 0, 0));

  // Refusing non-finite entries: the default.
  const Result<MatrixX<Scalar>> strict = io::parse_matrix<Scalar>(text, "fuzz");
  require(strict.ok() == M.allFinite());
  if (!strict.ok()) require_failure(strict);
  return r;
}

void check_integers(std::string_view text) {
  std::vector<io::detail::Token> tokens;
  io::detail::LineCursor cursor(text);
  while (cursor.next_tokens(tokens)) {
    for (const io::detail::Token& t : tokens) {
      require(t.line == cursor.line_number() && t.column >= 1 && !t.text.empty());
      long long i = 0;
      if (io::detail::parse_integer(t.text, i) != io::detail::NumberStatus::Ok) continue;
      double d = 0;
      require(io::detail::parse_number(t.text, d) == io::detail::NumberStatus::Ok);
      if (i > -(1LL << 53) && i < (1LL << 53)) require(d == static_cast<double>(i));
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto d = check_scalar<double>(text);
  const auto f = check_scalar<float>(text);
  if (f.ok()) {
    require(d.ok() && d.value().rows() == f.value().rows() && d.value().cols() == f.value().cols());
  }
  check_integers(text);
  return 0;
}
