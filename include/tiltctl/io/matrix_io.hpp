#pragma once

/// \file
/// Matrix text files: the gain and model matrices the thesis workflow exchanges with Matlab
/// (`save -ascii`, Armadillo `raw_ascii`), read with messages that point at the culprit and
/// written so that reading gives back the same bits.
///
/// Format:
/// - one matrix row per line, entries separated by spaces or tabs; every row has as many
///   entries as the first;
/// - `#` starts a comment to the end of the line; blank and comment-only lines are ignored;
///   LF and CRLF line ends both work;
/// - entries are numbers in any C format (`1`, `-2.5e-3`, `.5`, `0x1.8p3`); `inf`, `-inf` and
///   `nan` (any case) are refused unless `MatrixReadOptions::allow_non_finite` is set (a gain
///   or model matrix with them is never meant; `write_matrix` writes them, so a round trip of
///   such a matrix reads with the option). A literal too large for the scalar type
///   (`1e999`), or so small that it would round to zero (`1e-400`), is an error, never
///   silently inf or 0; subnormals are fine;
/// - an empty matrix (0×n, n×0) has no rows to write: `write_matrix` writes only comments
///   (including `# empty 0x3 matrix`), and a text without rows reads as an empty matrix only
///   when the caller expects zero rows or zero columns; otherwise it is an error.
///
/// Errors (`Status::InvalidArgument`; lines and columns are 1-based, columns count bytes):
/// ```
/// gains.txt:3:14: expected a number, found "0.5x"
/// gains.txt:3:14: number "1e999" is out of range for double
/// gains.txt:3:14: expected a finite number, found "nan"        (unless allow_non_finite)
/// gains.txt:4: row has 3 entries but row 1 has 2
/// gains.txt: expected 2x8 matrix, found 2x6
/// gains.txt: no rows (the text is empty or holds only comments and blank lines)
/// gains.txt: cannot open file (No such file or directory)
/// fifo: not a regular file (a FIFO); give a regular file
/// big.txt: 80 MiB is above the 64 MiB cap for matrix files
/// ```
/// Files are read through `detail::read_text_file` with `kMatrixFileLimit` (64 MiB, regular
/// files only; io/detail/untrusted_file.hpp).
///
/// Design-time code: allocates, never throws, never prints.

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "tiltctl/core/result.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/io/detail/text_reader.hpp"

namespace tiltctl::io {

/// What `parse_matrix`/`read_matrix` check beyond the format itself.
struct MatrixReadOptions {
  Eigen::Index expected_rows = -1;  ///< required number of rows; -1: any
  Eigen::Index expected_cols = -1;  ///< required number of columns; -1: any
  bool allow_non_finite = false;    ///< true: `inf` and `nan` entries are accepted
};

namespace detail {

inline std::string expected_size_text(Eigen::Index rows, Eigen::Index cols) {
  if (rows >= 0 && cols >= 0) {
    return tiltctl::detail::format("%ldx%ld matrix", static_cast<long>(rows),
                                   static_cast<long>(cols));
  }
  if (rows >= 0) {
    return tiltctl::detail::format("a matrix with %ld row%s", static_cast<long>(rows),
                                   rows == 1 ? "" : "s");
  }
  return tiltctl::detail::format("a matrix with %ld column%s", static_cast<long>(cols),
                                 cols == 1 ? "" : "s");
}

/// Appends `comment` as comment lines: each of its lines prefixed with "# " ("#" when blank).
inline void append_comment(std::string& out, const std::string& comment) {
  if (comment.empty()) return;
  std::string_view rest = comment;
  if (rest.back() == '\n') rest.remove_suffix(1);  // "text\n" is one line, not two
  for (;;) {
    const std::size_t end = rest.find('\n');
    std::string_view line = rest.substr(0, end);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    out += line.empty() ? "#" : "# ";
    out += line;
    out += '\n';
    if (end == std::string_view::npos) break;
    rest.remove_prefix(end + 1);
  }
}

}  // namespace detail

/// \brief Parses a matrix from text (the format of this file's header).
/// \designtime
/// \tparam Scalar float, double or long double; each entry is rounded once, directly from
///         its decimal text to Scalar.
/// \param[in] text    the file contents
/// \param[in] source  the name messages start with (a file name, or "<string>")
/// \param[in] options expected size (-1: any) and whether `inf`/`nan` are allowed (default:
///                    refused)
/// \return the matrix, or `Status::InvalidArgument` with a message naming source, line,
///         column and the offending field.
template <class Scalar = double>
Result<MatrixX<Scalar>> parse_matrix(std::string_view text, const std::string& source,
                                     const MatrixReadOptions& options) {
  static_assert(std::is_floating_point<Scalar>::value, "parse_matrix: floating-point types only");
  using R = Result<MatrixX<Scalar>>;
  detail::LineCursor cursor(text);
  std::vector<detail::Token> tokens;
  std::vector<Scalar> values;  // row-major, as read
  Eigen::Index rows = 0;
  Eigen::Index cols = 0;
  while (cursor.next_tokens(tokens)) {
    // Fields first: "1 2,3" is better reported as a bad field than as a short row.
    for (const detail::Token& token : tokens) {
      Scalar v{};
      const detail::NumberStatus st = detail::parse_number(token.text, v);
      if (st != detail::NumberStatus::Ok) {
        return R::failure(Status::InvalidArgument, detail::number_error<Scalar>(source, token, st));
      }
      if (!options.allow_non_finite && !std::isfinite(v)) {
        return R::failure(Status::InvalidArgument,
                          detail::number_error<Scalar>(
                              source, token, detail::NumberStatus::NotANumber, "a finite number"));
      }
      values.push_back(v);
    }
    const auto n = static_cast<Eigen::Index>(tokens.size());
    if (rows == 0) {
      cols = n;
    } else if (n != cols) {
      return R::failure(
          Status::InvalidArgument,
          detail::location(source, cursor.line_number()) +
              tiltctl::detail::format(": row has %ld %s but row 1 has %ld", static_cast<long>(n),
                                      n == 1 ? "entry" : "entries", static_cast<long>(cols)));
    }
    ++rows;
  }
  const Eigen::Index er = options.expected_rows;
  const Eigen::Index ec = options.expected_cols;
  if (rows == 0) {
    // The text cannot hold an empty row, so "no rows" is an empty matrix only when the caller
    // says one is expected.
    if (er == 0 || ec == 0) {
      return MatrixX<Scalar>(er < 0 ? 0 : er, ec < 0 ? 0 : ec);
    }
    return R::failure(Status::InvalidArgument,
                      source +
                          ": no rows (the text is empty or holds only comments and blank "
                          "lines)");
  }
  if ((er >= 0 && er != rows) || (ec >= 0 && ec != cols)) {
    return R::failure(Status::InvalidArgument,
                      source + ": expected " + detail::expected_size_text(er, ec) +
                          tiltctl::detail::format(", found %ldx%ld", static_cast<long>(rows),
                                                  static_cast<long>(cols)));
  }
  using RowMajor = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  return MatrixX<Scalar>(Eigen::Map<const RowMajor>(values.data(), rows, cols));
}

/// \brief Parses a matrix from text, optionally of a required size (-1: any).
/// \designtime
/// \return the matrix, or `Status::InvalidArgument` with a message as described above.
template <class Scalar = double>
Result<MatrixX<Scalar>> parse_matrix(std::string_view text, const std::string& source = "<string>",
                                     Eigen::Index expected_rows = -1,
                                     Eigen::Index expected_cols = -1) {
  MatrixReadOptions options;
  options.expected_rows = expected_rows;
  options.expected_cols = expected_cols;
  return parse_matrix<Scalar>(text, source, options);
}

/// \brief Reads a matrix file; messages start with `path`.
/// \designtime
/// \return the matrix, or `Status::InvalidArgument` (unreadable file, or as `parse_matrix`).
template <class Scalar = double>
Result<MatrixX<Scalar>> read_matrix(const std::string& path, const MatrixReadOptions& options) {
  const Result<std::string> text = detail::read_text_file(path, kMatrixFileLimit);
  if (!text.ok()) return tiltctl::detail::forward_failure<MatrixX<Scalar>>(text);
  return parse_matrix<Scalar>(text.value(), detail::escape_unsafe(path), options);
}

/// \brief Reads a matrix file, optionally of a required size (-1: any).
/// \designtime
template <class Scalar = double>
Result<MatrixX<Scalar>> read_matrix(const std::string& path, Eigen::Index expected_rows = -1,
                                    Eigen::Index expected_cols = -1) {
  MatrixReadOptions options;
  options.expected_rows = expected_rows;
  options.expected_cols = expected_cols;
  return read_matrix<Scalar>(path, options);
}

/// \brief The text `write_matrix` writes: `comment` as `# ` lines, then one line per row,
/// entries separated by one space, each with max_digits10 significant digits (`%.17g` for
/// double, `%.9g` for float; `inf`, `-inf`, `nan`, `-nan`), LF line ends, independent of the
/// C locale. `parse_matrix<Scalar>` of the result gives back `M` bit for bit (NaN payloads
/// aside). An empty matrix gives only comment lines, ending with `# empty RxC matrix`.
/// \designtime
template <class Derived>
std::string format_matrix(const Eigen::MatrixBase<Derived>& M, const std::string& comment = "") {
  using Scalar = typename Derived::Scalar;
  static_assert(std::is_floating_point<Scalar>::value, "format_matrix: floating-point types only");
  const auto& A = M.eval();  // expressions (products, ...) are evaluated once
  std::string out;
  detail::append_comment(out, comment);
  if (A.rows() == 0 || A.cols() == 0) {
    out += tiltctl::detail::format("# empty %ldx%ld matrix\n", static_cast<long>(A.rows()),
                                   static_cast<long>(A.cols()));
    return out;
  }
  out.reserve(out.size() + static_cast<std::size_t>(A.size()) * 26);
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    for (Eigen::Index j = 0; j < A.cols(); ++j) {
      if (j > 0) out += ' ';
      detail::append_number(out, A(i, j));
    }
    out += '\n';
  }
  return out;
}

/// \brief Writes `M` to the file at `path` (replacing it) in the form `format_matrix` gives.
/// \designtime
/// \return true, or `Status::InvalidArgument` with `path: cannot open file for writing (...)`
///         or `path: cannot write file (...)`.
template <class Derived>
Result<bool> write_matrix(const std::string& path, const Eigen::MatrixBase<Derived>& M,
                          const std::string& comment = "") {
  const std::string text = format_matrix(M, comment);
  std::FILE* file = std::fopen(path.c_str(), "wb");  // binary: LF line ends on every platform
  if (file == nullptr) {
    const int err = errno;
    return Result<bool>::failure(
        Status::InvalidArgument,
        path + ": cannot open file for writing (" + std::strerror(err) + ")");
  }
  const std::size_t written = std::fwrite(text.data(), 1, text.size(), file);
  int err = errno;
  bool failed = written != text.size();
  // fclose flushes: a full disk may only show here.
  if (std::fclose(file) != 0 && !failed) {
    err = errno;
    failed = true;
  }
  if (failed) {
    return Result<bool>::failure(Status::InvalidArgument,
                                 path + ": cannot write file (" + std::strerror(err) + ")");
  }
  return true;
}

}  // namespace tiltctl::io
