#pragma once
/// \file csv_reader.hpp
/// Strict CSV reading on top of fast-cpp-csv-parser (csv.h). Fields are read as text and
/// converted with std::from_chars (csv.h's own float parser loses precision, and it reads an
/// empty numeric cell as 0). Every error is a CsvError naming the file, the line and the column.
///
///   CsvReader<3> r(path, {"t_s", "n_m", "e_m"});         // header must hold these columns
///   while (r.next_row()) { double t = r.number(0); ... } // 0 = first requested column
///
/// Columns are found by name in the header (any order); a missing or duplicated requested
/// column is an error; extra columns are an error unless `allow_extra` (PX4 topics carry many).
/// A row with too few or too many cells, and a file whose last line does not end in a newline
/// (a truncated write), are errors.

#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>

#include "core/error.hpp"

namespace ffibvs::io {

/// A malformed input file: message "<file>:<line>: column '<col>': <what>" (line 0 or column ""
/// when not applicable). Derives from InputError (exit code 2 in the CLI).
class CsvError : public InputError {
 public:
  CsvError(std::string file, long line, std::string column, const std::string& what);
  const std::string& file() const { return file_; }
  long line() const { return line_; }            ///< 1-based line number (0: whole file).
  const std::string& column() const { return column_; }  ///< column name ("" if none).

 private:
  std::string file_;
  long line_;
  std::string column_;
};

/// How a numeric cell may look.
enum class CellRule {
  Finite,          ///< a finite number; empty, NaN and Inf are errors
  FiniteOrEmpty,   ///< empty gives NaN ("not available"); NaN/Inf text is an error
};

/// Parses a whole cell as a double with std::from_chars (no locale, round-trip exact).
/// Returns nullopt for empty, partial ("1.5x"), or out-of-range text; NaN/Inf text parses.
std::optional<double> parse_double(std::string_view s);
/// Parses a whole cell as a decimal integer (optional leading '-'); nullopt otherwise.
std::optional<long long> parse_integer(std::string_view s);

namespace detail {
/// Throws CsvError "<file>:<line>: column '<column>': '<text>' <what>".
[[noreturn]] void throw_cell(const std::string& file, long line, std::string_view column, std::string_view text,
                             const char* what);

/// Type-erased csv.h reader (implementation in csv_reader.cpp keeps csv.h out of this header).
class CsvCore {
 public:
  CsvCore(const std::filesystem::path& file, const std::string_view* columns, std::size_t n,
          bool allow_extra, bool allow_missing);
  ~CsvCore();
  CsvCore(const CsvCore&) = delete;
  CsvCore& operator=(const CsvCore&) = delete;
  bool next_row();
  std::string_view cell(std::size_t i) const;  ///< "" for a missing optional column
  bool has_column(std::size_t i) const;
  long line() const;
  const std::string& file() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};
}  // namespace detail

/// Reads N named columns of a CSV file as text, row by row (see file comment).
template <std::size_t N>
class CsvReader {
 public:
  /// Opens `file` and checks its header. Throws CsvError (missing file, missing header, missing
  /// or duplicated column, extra column unless allow_extra). With allow_missing, an absent
  /// column is allowed (has_column(i) false; its cells read as empty).
  CsvReader(const std::filesystem::path& file, const std::array<std::string_view, N>& columns,
            bool allow_extra = false, bool allow_missing = false)
      : columns_(columns), core_(file, columns_.data(), N, allow_extra, allow_missing) {}

  /// Reads the next row; false at the end of the file. Throws CsvError on a bad row.
  bool next_row() { return core_.next_row(); }
  /// Text of requested column i in the current row (trimmed of spaces and tabs).
  std::string_view text(std::size_t i) const { return core_.cell(i); }
  bool has_column(std::size_t i) const { return core_.has_column(i); }
  bool empty(std::size_t i) const { return core_.cell(i).empty(); }

  /// Column i as a double under `rule` (throws CsvError naming file, line and column).
  double number(std::size_t i, CellRule rule = CellRule::Finite) const {
    const std::string_view s = core_.cell(i);
    if (s.empty()) {
      if (rule == CellRule::FiniteOrEmpty) return std::nan("");
      fail(i, "empty cell where a number is required");
    }
    const std::optional<double> v = parse_double(s);
    if (!v) detail::throw_cell(core_.file(), core_.line(), columns_[i], s, "is not a number");
    if (!std::isfinite(*v)) detail::throw_cell(core_.file(), core_.line(), columns_[i], s, "NaN or Inf not allowed");
    return *v;
  }
  /// Column i as an integer (throws CsvError for empty or non-integer text).
  long long integer(std::size_t i) const {
    const std::string_view s = core_.cell(i);
    if (s.empty()) fail(i, "empty cell where an integer is required");
    const std::optional<long long> v = parse_integer(s);
    if (!v) detail::throw_cell(core_.file(), core_.line(), columns_[i], s, "is not an integer");
    return *v;
  }
  /// Throws CsvError for column i of the current line.
  [[noreturn]] void fail(std::size_t i, const std::string& what) const {
    throw CsvError(core_.file(), core_.line(), std::string(columns_[i]), what);
  }
  /// Throws CsvError for the current line (no particular column).
  [[noreturn]] void fail_line(const std::string& what) const {
    throw CsvError(core_.file(), core_.line(), "", what);
  }
  long line() const { return core_.line(); }       ///< 1-based line of the current row.
  const std::string& file() const { return core_.file(); }

 private:
  std::array<std::string_view, N> columns_;
  detail::CsvCore core_;
};

}  // namespace ffibvs::io
