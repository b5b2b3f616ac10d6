#pragma once

/// \file
/// The section level of the standard QPS reader (io/mps_qp_file.hpp): reads a QPS text record
/// by record into sparse, located data (detail/mps_records.hpp), checking each record as it
/// comes — section order, field counts, names declared before use, numbers. What can only be
/// checked once everything is read (duplicates, crossed bounds, symmetry of H) is left to the
/// assembly in io/mps_qp_file.hpp.
///
/// Messages: `source:line:column: section "COLUMNS": <field>: <what>`, as the other readers.
/// Design-time code: allocates, never throws, never prints.

#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tiltctl/io/detail/mps_records.hpp"
#include "tiltctl/io/detail/text_reader.hpp"

namespace tiltctl::io::detail {

/// Reads a QPS text into located sparse data; the members are the result.
template <class Scalar>
class MpsParser {
 public:
  MpsParser(std::string_view text, std::string source) : lines_(text), source_(std::move(source)) {}

  /// Reads every record up to ENDATA. False with error() set on the first bad record.
  bool run() {
    MpsLine l;
    while (lines_.next(l)) {
      if (l.header) {
        if (!open_section(l)) return false;
        if (section_ == MpsSection::EndData) break;
        continue;
      }
      if (!record(l)) return false;
    }
    if (section_ != MpsSection::EndData) {
      return fail(source_ + ": unexpected end of file in section \"" + mps_section_name(section_) +
                  "\": expected ENDATA");
    }
    if (lines_.next(l)) {
      return fail(location(source_, l.tokens[0]) +
                  ": unexpected content after ENDATA: " + quote(l.tokens[0].text));
    }
    return true;
  }

  const std::string& error() const { return error_; }
  const std::string& source() const { return source_; }

  std::string name;                       ///< NAME's argument ("" if none)
  std::string_view objective_row;         ///< the first N row ("" if none)
  std::vector<MpsRow> rows;               ///< ROWS, in file order
  MpsNameIndex row_index;                 ///< row name -> position in rows
  std::vector<std::string_view> a_rows;   ///< names of A's rows
  std::vector<std::string_view> columns;  ///< names of x's entries
  MpsNameIndex column_index;              ///< column name -> index
  std::vector<bool> integer;              ///< per column: marked integer
  std::vector<MpsEntry<Scalar>> a_entries, f_entries, q_entries;
  std::vector<MpsRowData<Scalar>> row_data;     ///< per row of A
  std::vector<MpsColumnBounds<Scalar>> bounds;  ///< per column
  Scalar c0{0};                                 ///< the objective constant (-RHS of N row)
  Token c0_token;
  MpsSection q_section = MpsSection::None;  ///< QUADOBJ, QMATRIX, QSECTION or None
  std::size_t dropped_free_rows = 0;        ///< N rows after the first
  std::size_t negative_upper = 0;           ///< columns whose UP < 0 freed the lower bound

 private:
  bool fail(std::string message) {
    error_ = std::move(message);
    return false;
  }
  bool fail_at(const Token& t, const std::string& what) {
    return fail(location(source_, t) + ": section \"" + mps_section_name(section_) + "\": " + what);
  }
  bool fail_line(const MpsLine& l, const std::string& what) {
    return fail(location(source_, l.line) + ": section \"" + mps_section_name(section_) +
                "\": " + what);
  }

  bool open_section(const MpsLine& l) {
    const Token& t = l.tokens[0];
    const MpsSection s = mps_section_of(t.text);
    if (s == MpsSection::None) {
      return fail(location(source_, t) + ": unknown section " + quote(t.text) +
                  " (sections: NAME, ROWS, COLUMNS, RHS, RANGES, BOUNDS, QUADOBJ, QMATRIX, "
                  "QSECTION, ENDATA; data lines start with a blank)");
    }
    const auto idx = static_cast<std::size_t>(s);
    if (seen_[idx]) return fail(location(source_, t) + ": section " + quote(t.text) + " twice");
    const bool is_q =
        s == MpsSection::QuadObj || s == MpsSection::QMatrix || s == MpsSection::QSection;
    const char* needs = nullptr;
    if (s == MpsSection::Name && section_ != MpsSection::None) needs = "NAME comes first";
    if (s == MpsSection::Rows && section_ != MpsSection::None && section_ != MpsSection::Name)
      needs = "ROWS comes right after NAME";
    if (s == MpsSection::Columns && section_ != MpsSection::Rows) needs = "COLUMNS follows ROWS";
    if (s > MpsSection::Columns && !seen_[static_cast<std::size_t>(MpsSection::Columns)])
      needs = "this section follows COLUMNS";
    if (is_q && q_section != MpsSection::None) needs = "one of QUADOBJ, QMATRIX, QSECTION only";
    if (needs != nullptr) {
      return fail(location(source_, t) + ": section " + quote(t.text) + " out of order (" + needs +
                  ")");
    }
    if (s == MpsSection::Name) {
      for (std::size_t k = 1; k < l.tokens.size(); ++k) {
        if (k > 1) name += ' ';
        name += std::string(l.tokens[k].text);
      }
    } else if (s == MpsSection::QSection) {
      // QSECTION names the row its matrix belongs to; only the objective's is a QP.
      if (l.tokens.size() != 2 || l.tokens[1].text != objective_row) {
        const Token& at = l.tokens.size() > 1 ? l.tokens[1] : t;
        return fail(location(source_, at) +
                    ": section \"QSECTION\": expected the objective "
                    "row " +
                    quote(objective_row) + " (quadratic constraints are not read)");
      }
    } else if (l.tokens.size() != 1) {
      return fail(location(source_, l.tokens[1]) + ": unexpected " + quote(l.tokens[1].text) +
                  " after section " + quote(t.text));
    }
    if (section_ == MpsSection::Columns && !end_columns(l)) return false;
    if (s == MpsSection::Columns) columns_line_ = l.line;
    seen_[idx] = true;
    section_ = s;
    if (is_q) q_section = s;
    return true;
  }

  /// After COLUMNS: n and m are known; refuse what is not a dense problem before any
  /// n·n or m·n storage exists.
  bool end_columns(const MpsLine& next) {
    const double n = static_cast<double>(columns.size());
    const double m = static_cast<double>(a_rows.size());
    if (columns.empty()) {
      return fail(location(source_, next.line) + ": section \"COLUMNS\": no columns");
    }
    if (n * n + m * n > kMpsQpMaxDenseEntries) {
      return fail(location(source_, columns_line_) +
                  ": section \"COLUMNS\": " + std::to_string(columns.size()) + " columns and " +
                  std::to_string(a_rows.size()) + " rows need n*n + m*n = " +
                  std::to_string(static_cast<long long>(n * n + m * n)) +
                  " dense entries, more than this dense reader takes (" +
                  std::to_string(static_cast<long long>(kMpsQpMaxDenseEntries)) + ")");
    }
    bounds.resize(columns.size());
    return true;
  }

  bool record(const MpsLine& l) {
    switch (section_) {
      case MpsSection::Rows:
        return row_record(l);
      case MpsSection::Columns:
        return column_record(l);
      case MpsSection::Rhs:
      case MpsSection::Ranges:
        return rhs_record(l);
      case MpsSection::Bounds:
        return bound_record(l);
      case MpsSection::QuadObj:
      case MpsSection::QMatrix:
      case MpsSection::QSection:
        return q_record(l);
      default:
        return fail(location(source_, l.tokens[0]) + ": data line " + quote(l.tokens[0].text) +
                    (section_ == MpsSection::None ? " before the first section"
                                                  : " in section \"NAME\", which has none") +
                    " (a section name starts in column 1)");
    }
  }

  bool row_record(const MpsLine& l) {
    if (l.tokens.size() != 2) {
      return fail_line(
          l, "expected 2 fields (type, row name), found " + std::to_string(l.tokens.size()));
    }
    const Token& type = l.tokens[0];
    const Token& nm = l.tokens[1];
    if (type.text.size() != 1 ||
        std::string_view("NLGE").find(type.text[0]) == std::string_view::npos) {
      return fail_at(type, "row type: expected N, L, G or E, found " + quote(type.text));
    }
    const auto [it, inserted] = row_index.emplace(nm.text, static_cast<long>(rows.size()));
    if (!inserted) {
      return fail_at(nm, "row name: " + quote(nm.text) + " declared twice (first at line " +
                             std::to_string(rows[static_cast<std::size_t>(it->second)].token.line) +
                             ")");
    }
    MpsRow row{type.text[0], -1, nm};
    if (row.type == 'N') {
      if (objective_row.empty()) {
        objective_row = nm.text;
      } else {
        row.index = -2;  // free rows constrain nothing; the objective is the first N row
        ++dropped_free_rows;
      }
    } else {
      row.index = static_cast<long>(a_rows.size());
      a_rows.push_back(nm.text);
      row_data.emplace_back();
    }
    rows.push_back(row);
    return true;
  }

  bool find(const MpsNameIndex& index, const Token& t, const char* field, long& out) {
    const auto it = index.find(t.text);
    if (it == index.end()) {
      const bool row = std::string_view(field) == "row name";
      return fail_at(t, std::string(field) + ": unknown " + (row ? "row " : "column ") +
                            quote(t.text) + (row ? " (not in ROWS)" : " (not in COLUMNS)"));
    }
    out = it->second;
    return true;
  }

  /// A number of field `field`; `bound`: infinities allowed, |v| >= kMpsInfinity is infinite.
  bool value(const Token& t, const char* field, bool bound, Scalar& out) {
    const NumberStatus st = parse_number(t.text, out);
    if (st != NumberStatus::Ok) {
      return fail_at(
          t, std::string(field) + ": " +
                 (st == NumberStatus::OutOfRange
                      ? "number " + quote(t.text) + " is out of range for " + scalar_name<Scalar>()
                      : "expected a number, found " + quote(t.text)));
    }
    if (std::isnan(out) || (!bound && std::isinf(out))) {
      return fail_at(t, std::string(field) + ": expected a " +
                            (bound ? "number (not nan)" : "finite number") + ", found " +
                            quote(t.text));
    }
    if (bound && std::abs(static_cast<double>(out)) >= kMpsInfinity) {
      out = std::copysign(std::numeric_limits<Scalar>::infinity(), out);
    }
    return true;
  }

  bool column_record(const MpsLine& l) {
    if (l.tokens.size() >= 2 && l.tokens[1].text == "'MARKER'") {
      const std::string_view kind = l.tokens.size() == 3 ? l.tokens[2].text : "";
      if (kind != "'INTORG'" && kind != "'INTEND'") {
        return fail_line(l,
                         "expected a marker line \"NAME 'MARKER' 'INTORG'\" or "
                         "\"NAME 'MARKER' 'INTEND'\"");
      }
      in_integer_ = kind == "'INTORG'";
      return true;
    }
    if (l.tokens.size() != 3 && l.tokens.size() != 5) {
      return fail_line(l, "expected 3 or 5 fields (column, row, value[, row, value]), found " +
                              std::to_string(l.tokens.size()));
    }
    const Token& col = l.tokens[0];
    const auto [it, inserted] = column_index.emplace(col.text, static_cast<long>(columns.size()));
    if (inserted) {
      columns.push_back(col.text);
      integer.push_back(in_integer_);
    }
    const long j = it->second;
    if (in_integer_) integer[static_cast<std::size_t>(j)] = true;
    for (std::size_t k = 1; k + 1 < l.tokens.size(); k += 2) {
      long r = 0;
      Scalar v{};
      if (!find(row_index, l.tokens[k], "row name", r)) return false;
      if (!value(l.tokens[k + 1], "value", false, v)) return false;
      const MpsRow& row = rows[static_cast<std::size_t>(r)];
      if (row.index == -1) f_entries.push_back({0, j, v, l.tokens[k]});
      if (row.index >= 0) a_entries.push_back({row.index, j, v, l.tokens[k]});
    }
    return true;
  }

  /// RHS and RANGES: set name, then one or two (row, value) pairs. One set only.
  bool rhs_record(const MpsLine& l) {
    const bool ranges = section_ == MpsSection::Ranges;
    if (l.tokens.size() != 3 && l.tokens.size() != 5) {
      return fail_line(l, "expected 3 or 5 fields (set name, row, value[, row, value]), found " +
                              std::to_string(l.tokens.size()) +
                              " (the set name is required; names hold no spaces)");
    }
    if (!one_set(l.tokens[0], ranges ? range_set_ : rhs_set_)) return false;
    for (std::size_t k = 1; k + 1 < l.tokens.size(); k += 2) {
      const Token& rt = l.tokens[k];
      long r = 0;
      Scalar v{};
      if (!find(row_index, rt, "row name", r)) return false;
      if (!value(l.tokens[k + 1], "value", true, v)) return false;
      const MpsRow& row = rows[static_cast<std::size_t>(r)];
      if (row.index == -2) continue;  // a dropped free row
      if (row.index == -1) {
        if (ranges)
          return fail_at(rt, "row name: the objective row " + quote(rt.text) + " has no range");
        if (c0_token.line != 0) return twice(rt, c0_token);
        if (std::isinf(v))
          return fail_at(l.tokens[k + 1],
                         "value: the objective constant "
                         "(minus this RHS) must be finite");
        c0 = -v;  // the objective row's RHS is minus the objective constant
        c0_token = rt;
        continue;
      }
      MpsRowData<Scalar>& d = row_data[static_cast<std::size_t>(row.index)];
      Token& at = ranges ? d.range_token : d.rhs_token;
      if (at.line != 0) return twice(rt, at);
      at = rt;
      if (ranges) {
        d.range = v;
        d.has_range = true;
      } else {
        d.rhs = v;
      }
    }
    return true;
  }

  bool twice(const Token& t, const Token& first) {
    return fail_at(t, "row name: row " + quote(t.text) + " given twice (first at line " +
                          std::to_string(first.line) + ")");
  }

  bool one_set(const Token& t, std::string_view& set) {
    if (set.empty()) set = t.text;
    if (t.text == set) return true;
    return fail_at(t, "set name: a second set " + quote(t.text) + " (the first is " + quote(set) +
                          "; one set is read)");
  }

  bool bound_record(const MpsLine& l) {
    static constexpr std::string_view with_value[] = {"UP", "LO", "FX", "LI", "UI"};
    static constexpr std::string_view without[] = {"FR", "MI", "PL", "BV"};
    const Token& type = l.tokens[0];
    std::size_t fields = 0;
    for (auto s : with_value) fields = type.text == s ? 4 : fields;
    for (auto s : without) fields = type.text == s ? 3 : fields;
    if (fields == 0) {
      return fail_at(type, "bound type: expected UP, LO, FX, FR, MI, PL, BV, LI or UI, found " +
                               quote(type.text));
    }
    if (l.tokens.size() != fields) {
      return fail_line(l, "expected " + std::to_string(fields) +
                              " fields (type, set name, "
                              "column" +
                              (fields == 4 ? ", value" : "") + ") for " + std::string(type.text) +
                              ", found " + std::to_string(l.tokens.size()));
    }
    if (!one_set(l.tokens[1], bound_set_)) return false;
    long j = 0;
    if (!find(column_index, l.tokens[2], "column name", j)) return false;
    Scalar v{0};
    if (fields == 4 && !value(l.tokens[3], "value", true, v)) return false;
    const Scalar inf = std::numeric_limits<Scalar>::infinity();
    MpsColumnBounds<Scalar>& b = bounds[static_cast<std::size_t>(j)];
    const std::string_view k = type.text;
    if (k == "FX" && std::isinf(v)) return fail_at(l.tokens[3], "value: FX needs a finite value");
    if (k == "UP" || k == "UI") {
      b.ub = v;
      // A negative upper bound on a column whose lower bound is still the default 0 makes
      // the lower bound -inf (the rule of CPLEX-style readers), rather than an empty box.
      if (v < 0 && !b.lb_set && b.lb == Scalar(0)) {
        b.lb = -inf;
        ++negative_upper;
      }
    }
    if (k == "LO" || k == "LI" || k == "FX") b.lb = v;
    if (k == "FX") b.ub = v;
    if (k == "FR" || k == "MI") b.lb = -inf;
    if (k == "FR" || k == "PL") b.ub = inf;
    if (k == "BV") {
      b.lb = 0;
      b.ub = 1;
    }
    if (k != "UP" && k != "UI" && k != "PL") b.lb_set = true;
    if (k == "BV" || k == "LI" || k == "UI") integer[static_cast<std::size_t>(j)] = true;
    b.token = type;
    return true;
  }

  bool q_record(const MpsLine& l) {
    if (l.tokens.size() != 3) {
      return fail_line(
          l, "expected 3 fields (column, column, value), found " + std::to_string(l.tokens.size()));
    }
    long i = 0, j = 0;
    Scalar v{};
    if (!find(column_index, l.tokens[0], "column name", i) ||
        !find(column_index, l.tokens[1], "column name", j) ||
        !value(l.tokens[2], "value", false, v))
      return false;
    q_entries.push_back({i, j, v, l.tokens[0]});
    return true;
  }

  MpsLineReader lines_;
  std::string source_;
  std::string error_;
  MpsSection section_ = MpsSection::None;
  bool seen_[11] = {};
  bool in_integer_ = false;
  std::size_t columns_line_ = 0;
  std::string_view rhs_set_, range_set_, bound_set_;
};

}  // namespace tiltctl::io::detail
