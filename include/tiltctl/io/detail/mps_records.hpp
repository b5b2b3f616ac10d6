#pragma once

/// \file
/// The record level of the standard QPS reader (io/mps_qp_file.hpp): which lines carry data,
/// which open a section, and the sparse data each section leaves behind before the problem is
/// made dense. Every record keeps the token it came from, so that the checks made after the
/// whole file is read (duplicates, crossed bounds, symmetry) can still name line and column.
///
/// Line rules (free MPS): a line whose first byte is `*` is a comment; a line without tokens is
/// blank; a line whose first byte is not a blank opens a section (its first token is the
/// section's name); every other line is a data record of the open section, its fields separated
/// by blanks. Names are single tokens: fixed-MPS names containing spaces cannot be read.
///
/// Design-time code: allocates, never throws, never prints.

#include <algorithm>
#include <cstddef>
#include <limits>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "tiltctl/io/detail/text_reader.hpp"

namespace tiltctl::io {

/// The largest dense problem the standard QPS reader builds: n·n + m·n entries of H and A
/// (n columns, m rows besides the objective). 4e6 entries are 32 MB of doubles; every
/// dense-friendly Maros–Mészáros problem (n <= 1000) fits.
constexpr double kMpsQpMaxDenseEntries = 4.0e6;

/// Right-hand sides, ranges and bounds of this magnitude or more are infinite (the MPS
/// convention; the Maros–Mészáros files write 1e20 or 1e30 for "no bound").
constexpr double kMpsInfinity = 1.0e20;

}  // namespace tiltctl::io

namespace tiltctl::io::detail {

/// The sections of a standard QPS file, in the order the Maros–Mészáros files use.
enum class MpsSection {
  None,
  Name,
  Rows,
  Columns,
  Rhs,
  Ranges,
  Bounds,
  QuadObj,
  QMatrix,
  QSection,
  EndData
};

/// The section name as it appears in the file.
constexpr const char* mps_section_name(MpsSection s) noexcept {
  switch (s) {
    case MpsSection::None:
      return "(before NAME)";
    case MpsSection::Name:
      return "NAME";
    case MpsSection::Rows:
      return "ROWS";
    case MpsSection::Columns:
      return "COLUMNS";
    case MpsSection::Rhs:
      return "RHS";
    case MpsSection::Ranges:
      return "RANGES";
    case MpsSection::Bounds:
      return "BOUNDS";
    case MpsSection::QuadObj:
      return "QUADOBJ";
    case MpsSection::QMatrix:
      return "QMATRIX";
    case MpsSection::QSection:
      return "QSECTION";
    case MpsSection::EndData:
      return "ENDATA";
  }
  return "?";
}

/// The section a header token opens, or `None` when the token names no section.
inline MpsSection mps_section_of(std::string_view token) noexcept {
  for (MpsSection s : {MpsSection::Name, MpsSection::Rows, MpsSection::Columns, MpsSection::Rhs,
                       MpsSection::Ranges, MpsSection::Bounds, MpsSection::QuadObj,
                       MpsSection::QMatrix, MpsSection::QSection, MpsSection::EndData}) {
    if (token == mps_section_name(s)) return s;
  }
  return MpsSection::None;
}

/// One line of a QPS file, classified.
struct MpsLine {
  bool header = false;        ///< opens a section (first byte not a blank)
  std::vector<Token> tokens;  ///< the line's fields
  std::size_t line = 0;       ///< 1-based line number
};

/// Walks the lines of a QPS text, skipping `*` comments and blank lines.
class MpsLineReader {
 public:
  explicit MpsLineReader(std::string_view text) noexcept : cursor_(text) {}

  /// The next line holding a field; false at the end of the text.
  bool next(MpsLine& out) {
    std::string_view line;
    while (cursor_.next_line(line)) {
      if (!line.empty() && line[0] == '*') continue;
      out.tokens.clear();
      split_tokens(line, cursor_.line_number(), out.tokens);
      if (out.tokens.empty()) continue;
      out.header = !is_separator(line[0]);
      out.line = cursor_.line_number();
      return true;
    }
    return false;
  }

 private:
  LineCursor cursor_;
};

/// A value at (row, column) and the token it was read from.
template <class Scalar>
struct MpsEntry {
  long row = 0;
  long col = 0;
  Scalar value{};
  Token token;
};

/// The first pair of entries with the same (row, col) — in file order, the later one second —
/// or {npos, npos} when all differ. `symmetric`: (i, j) and (j, i) count as the same place.
template <class Scalar>
std::pair<std::size_t, std::size_t> first_duplicate(const std::vector<MpsEntry<Scalar>>& entries,
                                                    bool symmetric) {
  std::vector<std::size_t> order(entries.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  auto key = [&](std::size_t k) {
    long r = entries[k].row, c = entries[k].col;
    if (symmetric && c > r) std::swap(r, c);
    return std::make_pair(r, c);
  };
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  constexpr std::size_t npos = std::numeric_limits<std::size_t>::max();
  std::pair<std::size_t, std::size_t> found{npos, npos};
  for (std::size_t k = 1; k < order.size(); ++k) {
    if (key(order[k]) == key(order[k - 1])) {
      // Of all duplicate pairs, report the one whose second entry comes first in the file.
      if (found.second == npos || order[k] < found.second) found = {order[k - 1], order[k]};
    }
  }
  return found;
}

/// Names to indices for the ROWS and COLUMNS sections. The views point into the file's text.
using MpsNameIndex = std::unordered_map<std::string_view, long>;

/// A row of the ROWS section.
struct MpsRow {
  char type = 'N';  ///< 'N', 'L', 'G' or 'E'
  long index = -1;  ///< row of A; -1 for the objective row, -2 for a dropped free row
  Token token;      ///< where the row was declared
};

/// What the RHS and RANGES sections set on one row of A, and where.
template <class Scalar>
struct MpsRowData {
  Scalar rhs{0};
  Scalar range{0};
  bool has_range = false;
  Token rhs_token, range_token;  ///< line 0: not set
};

/// What the BOUNDS section set on one column, and where (the last bound record that touched
/// it, for the crossed-bounds message).
template <class Scalar>
struct MpsColumnBounds {
  Scalar lb{0};
  Scalar ub{std::numeric_limits<Scalar>::infinity()};
  bool lb_set = false;  ///< a record other than UP set the lower bound
  Token token;          ///< line 0: no bound record
};

}  // namespace tiltctl::io::detail
