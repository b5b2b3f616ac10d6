#pragma once

/// \file
/// Reader for standard QPS files: the free-format MPS extension of Maros & Mészáros (1999)
/// in which the convex QP test set is distributed (docs/qp-files.md). Not the project's own
/// `.qps` sequence format (io/qp_file.hpp), which shares the extension only.
///
/// The problem read is the one of io/qp_file.hpp, made dense:
///
///     minimize 1/2 x'Hx + f'x + c0   s.t.  lb <= x <= ub,  lbA <= A x <= ubA
///
/// - ROWS: the first N row is the objective (f from COLUMNS, c0 = -RHS of that row); further
///   N rows are dropped with their entries; L, G, E rows become the rows of A, in order.
/// - RHS r and RANGES R on a row: L: [r - |R|, r]; G: [r, r + |R|]; E: [r, r + |R|] when
///   R > 0, [r - |R|, r] when R < 0, [r, r] when R = 0 or absent; L without range:
///   [-inf, r]; G: [r, +inf]. A row without RHS has r = 0.
/// - BOUNDS (default 0 <= x < +inf): UP, LO, FX, FR, MI, PL, and BV [0, 1], LI, UI read as
///   bounds (integrality, like MARKER lines in COLUMNS, is not kept: the problem read is the
///   continuous relaxation; MpsQpInfo::integer_columns counts them). UP with a negative value
///   on a column whose lower bound is still the default 0 sets that lower bound to -inf.
/// - QUADOBJ: the lower (or upper) triangle of H, each off-diagonal entry once, H filled
///   symmetrically. QMATRIX: all of H, each off-diagonal entry twice, equal. QSECTION (with
///   the objective row's name): either form, entry pair by entry pair.
/// - |values| >= 1e20 in RHS, RANGES, BOUNDS are infinite; everything else must be finite.
///
/// Refused, with `source:line[:column]: section "X": field: what` (Status::InvalidArgument):
/// unknown or misplaced sections, wrong field counts, unknown names, names declared twice,
/// duplicate entries, numbers that are not numbers or not finite, a second RHS/RANGES/BOUNDS
/// set, crossed bounds and empty rows intervals, H not symmetric (QMATRIX), more than
/// kMpsQpMaxDenseEntries entries in H and A, a missing ENDATA. Names are single tokens
/// (fixed-MPS names with spaces are not read); data lines start with a blank.
///
/// Design-time code: allocates, never throws, never prints.

#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "tiltctl/core/result.hpp"
#include "tiltctl/io/detail/mps_parser.hpp"
#include "tiltctl/io/detail/text_reader.hpp"
#include "tiltctl/io/qp_file.hpp"

namespace tiltctl::io {

/// What a standard QPS file says beyond the problem itself.
struct MpsQpInfo {
  std::string name;                        ///< the NAME line's argument
  std::string objective_row;               ///< the N row read as the objective
  std::vector<std::string> columns;        ///< the name of each entry of x, in order
  std::vector<std::string> rows;           ///< the name of each row of A, in order
  std::size_t integer_columns = 0;         ///< columns marked integer, read as continuous
  std::size_t dropped_free_rows = 0;       ///< N rows after the first
  std::size_t negative_upper_columns = 0;  ///< columns freed below by a negative UP bound
};

namespace detail {

inline std::string mps_entry_name(const std::vector<std::string_view>& names, long k) {
  return quote(names[static_cast<std::size_t>(k)]);
}

/// Builds the dense problem from what the parser read; false with `error` on a check that
/// needs the whole file.
template <class Scalar>
bool assemble_mps_qp(const MpsParser<Scalar>& p, QpProblem<Scalar>& q, std::string& error) {
  const auto n = static_cast<Eigen::Index>(p.columns.size());
  const auto m = static_cast<Eigen::Index>(p.a_rows.size());
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  constexpr std::size_t npos = std::numeric_limits<std::size_t>::max();
  auto at = [&](const Token& t, const char* section, const std::string& what) {
    error = location(p.source(), t) + ": section \"" + section + "\": " + what;
    return false;
  };
  auto col = [&](long j) { return mps_entry_name(p.columns, j); };

  // f and A, each (row, column) at most once.
  for (const auto* entries : {&p.f_entries, &p.a_entries}) {
    const auto d = first_duplicate(*entries, false);
    if (d.first != npos) {
      const auto& e = (*entries)[d.second];
      const std::string row =
          entries == &p.f_entries ? quote(p.objective_row) : mps_entry_name(p.a_rows, e.row);
      return at(e.token, "COLUMNS",
                "row name: column " + col(e.col) + " gives row " + row + " twice (first at line " +
                    std::to_string((*entries)[d.first].token.line) + ")");
    }
  }
  q.f = VectorX<Scalar>::Zero(n);
  q.A = MatrixX<Scalar>::Zero(m, n);
  for (const auto& e : p.f_entries) q.f(e.col) = e.value;
  for (const auto& e : p.a_entries) q.A(e.row, e.col) = e.value;
  q.c0 = p.c0;

  // H: QUADOBJ one triangle, QMATRIX everything, QSECTION either, pair by pair.
  const char* qs = mps_section_name(p.q_section);
  const bool triangle = p.q_section == MpsSection::QuadObj;
  const auto d = first_duplicate(p.q_entries, triangle);
  if (d.first != npos) {
    const auto& e = p.q_entries[d.second];
    return at(e.token, qs,
              "column name: H(" + col(e.row) + ", " + col(e.col) + ") given twice (first at line " +
                  std::to_string(p.q_entries[d.first].token.line) + ")" +
                  (triangle ? "; QUADOBJ gives each off-diagonal entry once" : ""));
  }
  q.H = MatrixX<Scalar>::Zero(n, n);
  std::vector<char> given(p.q_entries.empty() ? 0 : static_cast<std::size_t>(n * n), 0);
  auto idx = [&](long i, long j) { return static_cast<std::size_t>(i * n + j); };
  for (const auto& e : p.q_entries) {
    q.H(e.row, e.col) = e.value;
    given[idx(e.row, e.col)] = 1;
  }
  for (const auto& e : p.q_entries) {
    if (e.row == e.col || given[idx(e.col, e.row)]) continue;
    if (p.q_section == MpsSection::QMatrix) {
      return at(e.token, qs,
                "column name: H(" + col(e.row) + ", " + col(e.col) + ") is given but H(" +
                    col(e.col) + ", " + col(e.row) + ") is not (QMATRIX lists all of H)");
    }
    q.H(e.col, e.row) = e.value;
  }
  if (q.H.size() > 0) {
    const Scalar tol =
        Scalar(100) * Eigen::NumTraits<Scalar>::epsilon() * q.H.cwiseAbs().maxCoeff();
    for (const auto& e : p.q_entries) {
      if (std::abs(q.H(e.row, e.col) - q.H(e.col, e.row)) > tol) {
        return at(e.token, qs,
                  "value: H(" + col(e.row) + ", " + col(e.col) + ") differs from H(" + col(e.col) +
                      ", " + col(e.row) + "): H must be symmetric");
      }
    }
  }

  // Simple bounds.
  q.lb.resize(n);
  q.ub.resize(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const auto& b = p.bounds[static_cast<std::size_t>(j)];
    if (!(b.lb <= b.ub) || b.lb == inf || b.ub == -inf) {
      std::string what = "column " + col(static_cast<long>(j)) + ": lower bound ";
      append_number(what, b.lb);
      what += " and upper bound ";
      append_number(what, b.ub);
      what += " leave no value";
      return at(b.token, "BOUNDS", what);
    }
    q.lb(j) = b.lb;
    q.ub(j) = b.ub;
  }

  // Row intervals from type, RHS and RANGES.
  q.lbA.resize(m);
  q.ubA.resize(m);
  for (const auto& row : p.rows) {
    if (row.index < 0) continue;
    const auto& rd = p.row_data[static_cast<std::size_t>(row.index)];
    const Scalar r = rd.rhs, R = std::abs(rd.range);
    Scalar lo = row.type == 'L' ? -inf : r;
    Scalar hi = row.type == 'G' ? inf : r;
    if (rd.has_range) {
      if (row.type == 'L' || (row.type == 'E' && rd.range < 0)) lo = r - R;
      if (row.type == 'G' || (row.type == 'E' && rd.range > 0)) hi = r + R;
    }
    if (!(lo <= hi) || lo == inf || hi == -inf) {
      const bool ranged = rd.has_range;
      std::string what =
          "row name: row " + quote(row.token.text) + " (" + row.type + "): right-hand side ";
      append_number(what, r);
      if (ranged) {
        what += " and range ";
        append_number(what, rd.range);
      }
      what += " leave no value of the row";
      return at(ranged ? rd.range_token : rd.rhs_token, ranged ? "RANGES" : "RHS", what);
    }
    q.lbA(row.index) = lo;
    q.ubA(row.index) = hi;
  }
  return true;
}

}  // namespace detail

/// Parses the text of a standard QPS file; `source` names it in messages; `info` (optional)
/// receives the names and what was read loosely.
/// \return the dense problem (n columns, m = rows besides N rows), or InvalidArgument with
///         "source:line[:column]: section "X": field: what".
template <class Scalar = double>
Result<QpProblem<Scalar>> parse_mps_qp(std::string_view text, const std::string& source = "<text>",
                                       MpsQpInfo* info = nullptr) {
  detail::MpsParser<Scalar> p(text, source);
  QpProblem<Scalar> q;
  std::string error;
  if (!p.run()) return Result<QpProblem<Scalar>>::failure(Status::InvalidArgument, p.error());
  if (!detail::assemble_mps_qp(p, q, error)) {
    return Result<QpProblem<Scalar>>::failure(Status::InvalidArgument, error);
  }
  if (info != nullptr) {
    info->name = p.name;
    info->objective_row = std::string(p.objective_row);
    info->columns.assign(p.columns.begin(), p.columns.end());
    info->rows.assign(p.a_rows.begin(), p.a_rows.end());
    info->integer_columns = 0;
    for (const bool b : p.integer) info->integer_columns += b ? 1 : 0;
    info->dropped_free_rows = p.dropped_free_rows;
    info->negative_upper_columns = p.negative_upper;
  }
  return q;
}

/// Reads a standard QPS file through the shared text reader (its size and file-type checks
/// apply); messages name `path`.
template <class Scalar = double>
Result<QpProblem<Scalar>> read_mps_qp(const std::string& path, MpsQpInfo* info = nullptr) {
  Result<std::string> text = detail::read_text_file(path, kQpFileLimit);
  if (!text.ok()) return Result<QpProblem<Scalar>>::failure(text.status(), text.message());
  return parse_mps_qp<Scalar>(text.value(), detail::escape_unsafe(path), info);
}

}  // namespace tiltctl::io
