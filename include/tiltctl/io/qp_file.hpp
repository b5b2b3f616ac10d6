#pragma once

/// \file
/// Readers for the project's own QP problem files (docs/qp-files.md). The `.qps` sequence is
/// not the standard QPS (MPS) format of the Maros–Mészáros set: that one is read by
/// io/mps_qp_file.hpp.
///
/// `.qp`, one problem:                     `.qps`, a sequence sharing H and A (MPC):
/// ```
/// n m                                     n m K
/// H      n lines of n numbers             H      n lines of n numbers
/// f      1 line of n numbers              A      m lines of n numbers
/// c0     1 number                         then K blocks, each:
/// lb     1 line of n numbers              qp
/// ub     1 line of n numbers              f  lb  ub  lbA  ubA   (as in .qp)
/// A      m lines of n numbers
/// lbA    1 line of m numbers
/// ubA    1 line of m numbers
/// ```
/// Section names stand alone on their line. Numbers in any C format; `inf`/`-inf` only in
/// bounds. `#` comments and blank lines are ignored (a zero-length vector has no line).
///
/// Checked: section order and names, counts per line, finite H/f/c0/A, H symmetric, no NaN,
/// lb <= ub, lb != +inf, ub != -inf. Errors (Status::InvalidArgument) name the file, the line
/// and the section:
/// ```
/// HS21.qp:9:3: section "lb": expected a number, found "x"
/// HS21.qp:9: section "lb": expected 2 numbers, found 3
/// HS21.qp:11:1: section "ub": entry 1 (1) is below lb (2)
/// HS21.qp:8: expected section "lb", found "ub"
/// HS21.qp: unexpected end of file: expected section "A"
/// ```
/// Design-time code: allocates, never throws, never prints.

#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/io/detail/text_reader.hpp"

namespace tiltctl::io {

/// The data that changes between the QPs of a sequence.
/// \tparam Scalar float or double
template <class Scalar = double>
struct QpVectors {
  VectorX<Scalar> f;         ///< (n) linear term
  VectorX<Scalar> lb, ub;    ///< (n) simple bounds, may be infinite
  VectorX<Scalar> lbA, ubA;  ///< (m) row bounds, may be infinite
};

/// One QP:  minimize 1/2 x'Hx + f'x + c0  s.t.  lb <= x <= ub,  lbA <= A x <= ubA.
template <class Scalar = double>
struct QpProblem : QpVectors<Scalar> {
  MatrixX<Scalar> H;  ///< (n×n) symmetric Hessian
  MatrixX<Scalar> A;  ///< (m×n) constraint matrix
  Scalar c0{0};       ///< constant added to the objective
};

/// A sequence of QPs that share H and A (the QPs of an MPC run).
template <class Scalar = double>
struct QpSequence {
  MatrixX<Scalar> H;                   ///< (n×n)
  MatrixX<Scalar> A;                   ///< (m×n)
  std::vector<QpVectors<Scalar>> qps;  ///< K problems
};

namespace detail {

/// Section-by-section parser shared by the .qp and .qps readers.
template <class Scalar>
class QpTextParser {
 public:
  QpTextParser(std::string_view text, std::string source)
      : cursor_(text), source_(std::move(source)), text_size_(text.size()) {}

  const std::string& error() const { return error_; }

  /// The header line: `count` non-negative integers.
  bool header(std::size_t count, long* values) {
    if (!cursor_.next_tokens(tokens_))
      return fail(source_ + ": empty file: expected the header line");
    if (tokens_.size() != count) {
      return fail(location(source_, tokens_[0].line) + ": header: expected " +
                  std::to_string(count) + " integers, found " + std::to_string(tokens_.size()) +
                  " entries");
    }
    for (std::size_t i = 0; i < count; ++i) {
      long v = 0;
      const NumberStatus st = parse_integer(tokens_[i].text, v);
      if (st != NumberStatus::Ok || v < 0) {
        return fail(location(source_, tokens_[i]) +
                    ": header: expected a non-negative integer, found " + quote(tokens_[i].text));
      }
      values[i] = v;
    }
    header_line_ = tokens_[0].line;
    return true;
  }

  /// Refuses headers whose data could not fit in the text (each number takes >= 2 bytes),
  /// before anything is allocated.
  bool plausible(double numbers) {
    if (numbers > static_cast<double>(text_size_) / 2.0 + 1.0) {
      return fail(location(source_, header_line_) +
                  ": header: the sizes need more numbers than the file can hold");
    }
    return true;
  }

  bool section(const char* name) {
    if (!cursor_.next_tokens(tokens_)) {
      return fail(source_ + ": unexpected end of file: expected section \"" + name + "\"");
    }
    if (tokens_.size() != 1 || tokens_[0].text != name) {
      return fail(location(source_, tokens_[0].line) + ": expected section \"" + name +
                  "\", found " + quote(tokens_[0].text) + (tokens_.size() > 1 ? " ..." : ""));
    }
    return true;
  }

  /// `rows` lines of `cols` finite numbers (no lines at all when rows or cols is 0).
  bool matrix(const char* name, Eigen::Index rows, Eigen::Index cols, MatrixX<Scalar>& out) {
    out.resize(rows, cols);
    if (cols == 0) return true;
    for (Eigen::Index i = 0; i < rows; ++i) {
      if (!line(name, static_cast<std::size_t>(cols))) return false;
      for (Eigen::Index j = 0; j < cols; ++j) {
        if (!number(name, tokens_[static_cast<std::size_t>(j)], false, out(i, j))) return false;
      }
      rows_lines_.resize(static_cast<std::size_t>(rows));
      rows_lines_[static_cast<std::size_t>(i)] = tokens_[0].line;
    }
    return true;
  }

  /// One line of `size` numbers (no line when size is 0). `bounds`: +-inf allowed.
  bool vector(const char* name, Eigen::Index size, bool bounds, VectorX<Scalar>& out) {
    out.resize(size);
    if (size == 0) return true;
    if (!line(name, static_cast<std::size_t>(size))) return false;
    for (Eigen::Index j = 0; j < size; ++j) {
      const Token& t = tokens_[static_cast<std::size_t>(j)];
      if (!number(name, t, bounds, out(j))) return false;
    }
    vector_tokens_ = tokens_;
    return true;
  }

  /// Checks lower <= upper entrywise for the vector just read as `upper_name` (its tokens
  /// locate the message), and lower != +inf, upper != -inf.
  bool ordered(const char* upper_name, const VectorX<Scalar>& lower, const VectorX<Scalar>& upper) {
    for (Eigen::Index j = 0; j < upper.size(); ++j) {
      const Token& t = vector_tokens_[static_cast<std::size_t>(j)];
      const bool bad = !(lower(j) <= upper(j)) ||
                       lower(j) == std::numeric_limits<Scalar>::infinity() ||
                       upper(j) == -std::numeric_limits<Scalar>::infinity();
      if (bad) {
        std::string msg = location(source_, t) + ": section \"" + upper_name + "\": entry " +
                          std::to_string(j + 1) + " (";
        append_number(msg, upper(j));
        msg += ") is below the lower bound (";
        append_number(msg, lower(j));
        msg += ")";
        if (lower(j) <= upper(j)) msg += ", or an infinite bound points the wrong way";
        return fail(msg);
      }
    }
    return true;
  }

  /// H symmetric to round-off (relative 100 eps of max |H|).
  bool symmetric(const MatrixX<Scalar>& H) {
    if (H.size() == 0) return true;
    const Scalar tol = Scalar(100) * Eigen::NumTraits<Scalar>::epsilon() * H.cwiseAbs().maxCoeff();
    for (Eigen::Index i = 0; i < H.rows(); ++i) {
      for (Eigen::Index j = 0; j < i; ++j) {
        if (std::abs(H(i, j) - H(j, i)) > tol) {
          return fail(location(source_, rows_lines_[static_cast<std::size_t>(i)]) +
                      ": section \"H\": not symmetric: H(" + std::to_string(i + 1) + "," +
                      std::to_string(j + 1) + ") differs from H(" + std::to_string(j + 1) + "," +
                      std::to_string(i + 1) + ")");
        }
      }
    }
    return true;
  }

  /// Nothing but comments and blank lines may follow.
  bool end() {
    if (cursor_.next_tokens(tokens_)) {
      return fail(location(source_, tokens_[0]) +
                  ": unexpected content after the last section: " + quote(tokens_[0].text));
    }
    return true;
  }

 private:
  bool fail(std::string message) {
    error_ = std::move(message);
    return false;
  }

  bool line(const char* name, std::size_t count) {
    if (!cursor_.next_tokens(tokens_)) {
      return fail(source_ + ": unexpected end of file in section \"" + name + "\"");
    }
    if (tokens_.size() != count) {
      return fail(location(source_, tokens_[0].line) + ": section \"" + name + "\": expected " +
                  std::to_string(count) + (count == 1 ? " number" : " numbers") + ", found " +
                  std::to_string(tokens_.size()));
    }
    return true;
  }

  bool number(const char* name, const Token& t, bool allow_inf, Scalar& out) {
    const NumberStatus st = parse_number(t.text, out);
    if (st != NumberStatus::Ok) {
      const std::string what =
          st == NumberStatus::OutOfRange
              ? "number " + quote(t.text) + " is out of range for " + scalar_name<Scalar>()
              : "expected a number, found " + quote(t.text);
      return fail(location(source_, t) + ": section \"" + name + "\": " + what);
    }
    if (std::isnan(out) || (!allow_inf && std::isinf(out))) {
      return fail(location(source_, t) + ": section \"" + name + "\": expected a " +
                  (allow_inf ? "number (not nan)" : "finite number") + ", found " + quote(t.text));
    }
    return true;
  }

  LineCursor cursor_;
  std::string source_;
  std::size_t text_size_;
  std::vector<Token> tokens_, vector_tokens_;
  std::vector<std::size_t> rows_lines_;
  std::size_t header_line_ = 0;
  std::string error_;
};

template <class Scalar>
bool parse_qp_vectors(QpTextParser<Scalar>& p, Eigen::Index n, QpVectors<Scalar>& q, bool with_c0,
                      Scalar* c0) {
  if (!p.section("f") || !p.vector("f", n, false, q.f)) return false;
  if (with_c0) {
    VectorX<Scalar> c;
    if (!p.section("c0") || !p.vector("c0", 1, false, c)) return false;
    *c0 = c(0);
  }
  return p.section("lb") && p.vector("lb", n, true, q.lb) && p.section("ub") &&
         p.vector("ub", n, true, q.ub) && p.ordered("ub", q.lb, q.ub);
}

template <class Scalar>
bool parse_row_bounds(QpTextParser<Scalar>& p, Eigen::Index m, QpVectors<Scalar>& q) {
  return p.section("lbA") && p.vector("lbA", m, true, q.lbA) && p.section("ubA") &&
         p.vector("ubA", m, true, q.ubA) && p.ordered("ubA", q.lbA, q.ubA);
}

}  // namespace detail

/// Parses the text of a `.qp` file; `source` names it in messages.
/// \return the problem, or InvalidArgument with "source:line[:col]: section "X": what".
template <class Scalar = double>
Result<QpProblem<Scalar>> parse_qp(std::string_view text, const std::string& source = "<text>") {
  detail::QpTextParser<Scalar> p(text, source);
  QpProblem<Scalar> q;
  long hdr[2] = {0, 0};
  auto failure = [&] {
    return Result<QpProblem<Scalar>>::failure(Status::InvalidArgument, p.error());
  };
  if (!p.header(2, hdr)) return failure();
  const Eigen::Index n = hdr[0], m = hdr[1];
  const double nd = static_cast<double>(n), md = static_cast<double>(m);
  if (!p.plausible(nd * nd + nd * md + 3.0 * nd + 2.0 * md)) return failure();
  if (!p.section("H") || !p.matrix("H", n, n, q.H) || !p.symmetric(q.H)) return failure();
  if (!detail::parse_qp_vectors(p, n, q, true, &q.c0)) return failure();
  if (!p.section("A") || !p.matrix("A", m, n, q.A)) return failure();
  if (!detail::parse_row_bounds(p, m, q) || !p.end()) return failure();
  return q;
}

/// Reads a `.qp` file (messages name `path`).
template <class Scalar = double>
Result<QpProblem<Scalar>> read_qp(const std::string& path) {
  Result<std::string> text = detail::read_text_file(path, kQpFileLimit);
  if (!text.ok()) return Result<QpProblem<Scalar>>::failure(text.status(), text.message());
  return parse_qp<Scalar>(text.value(), detail::escape_unsafe(path));
}

/// Parses the text of a `.qps` file (a sequence sharing H and A).
template <class Scalar = double>
Result<QpSequence<Scalar>> parse_qps(std::string_view text, const std::string& source = "<text>") {
  detail::QpTextParser<Scalar> p(text, source);
  QpSequence<Scalar> seq;
  long hdr[3] = {0, 0, 0};
  auto failure = [&] {
    return Result<QpSequence<Scalar>>::failure(Status::InvalidArgument, p.error());
  };
  if (!p.header(3, hdr)) return failure();
  const Eigen::Index n = hdr[0], m = hdr[1];
  const double nd = static_cast<double>(n), md = static_cast<double>(m);
  const double kd = static_cast<double>(hdr[2]);
  if (!p.plausible(nd * nd + nd * md + kd * (3.0 * nd + 2.0 * md + 1.0))) return failure();
  if (!p.section("H") || !p.matrix("H", n, n, seq.H) || !p.symmetric(seq.H)) return failure();
  if (!p.section("A") || !p.matrix("A", m, n, seq.A)) return failure();
  seq.qps.resize(static_cast<std::size_t>(hdr[2]));
  for (auto& q : seq.qps) {
    if (!p.section("qp") || !detail::parse_qp_vectors<Scalar>(p, n, q, false, nullptr) ||
        !detail::parse_row_bounds(p, m, q))
      return failure();
  }
  if (!p.end()) return failure();
  return seq;
}

/// Reads a `.qps` file (messages name `path`).
template <class Scalar = double>
Result<QpSequence<Scalar>> read_qps(const std::string& path) {
  Result<std::string> text = detail::read_text_file(path, kQpFileLimit);
  if (!text.ok()) return Result<QpSequence<Scalar>>::failure(text.status(), text.message());
  return parse_qps<Scalar>(text.value(), detail::escape_unsafe(path));
}

}  // namespace tiltctl::io
