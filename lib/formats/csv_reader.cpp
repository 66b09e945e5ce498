#include "formats/csv_reader.hpp"

#include "core/file_kind.hpp"

// csv.h copies file names into fixed 256-byte buffers with strncpy (its own error messages, which
// we replace): GCC's truncation warning fires where that code is inlined into this file.
#pragma GCC diagnostic ignored "-Wstringop-truncation"
#define CSV_IO_NO_THREAD
#include <libfccp/csv.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <unordered_set>
#include <vector>

namespace ffibvs::io {

namespace {
std::string format_error(const std::string& file, long line, const std::string& column,
                         const std::string& what) {
  std::string s = file;
  if (line > 0) s.append(":").append(std::to_string(line));
  s.append(": ");
  if (!column.empty()) s.append("column '").append(column).append("': ");
  s.append(what);
  return s;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}
}  // namespace

CsvError::CsvError(std::string file, long line, std::string column, const std::string& what)
    : InputError(format_error(file, line, column, what)),
      file_(std::move(file)),
      line_(line),
      column_(std::move(column)) {}

std::optional<double> parse_double(std::string_view s) {
  if (s.empty()) return std::nullopt;
  if (s.front() == '+') s.remove_prefix(1);  // from_chars rejects a leading '+'
  double v = 0.0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return v;
}

std::optional<long long> parse_integer(std::string_view s) {
  if (s.empty()) return std::nullopt;
  long long v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return v;
}

namespace detail {

void throw_cell(const std::string& file, long line, std::string_view column, std::string_view text,
                const char* what) {
  std::string m;
  m.append("'").append(text).append("' ").append(what);
  throw CsvError(file, line, std::string(column), m);
}

/// Lines of a file, read in 64 KiB blocks into one buffer that grows only for a longer line.
/// csv.h's own LineReader allocates 48 MiB per file (3 blocks of 16 MiB): glibc maps it fresh
/// for every file, so each page read pays a page fault, which made reading a dataset 2.4 times
/// slower than its parsing (docs/replay.md, "Speed"). Lines are found with memchr; "\r\n" ends
/// a line as "\n" does, as in csv.h.
class LineSource {
 public:
  explicit LineSource(const std::string& file) : f_(std::fopen(file.c_str(), "rb")), buf_(kBlock) {}
  ~LineSource() {
    if (f_) std::fclose(f_);
  }
  LineSource(const LineSource&) = delete;
  LineSource& operator=(const LineSource&) = delete;
  bool is_open() const { return f_ != nullptr; }

  /// The next line, NUL-terminated in place, without its end of line; nullptr at the end.
  char* next_line() {
    for (;;) {
      char* nl = static_cast<char*>(std::memchr(buf_.data() + scan_, '\n', end_ - scan_));
      if (nl) return take(nl);
      scan_ = end_;
      if (eof_) {
        if (begin_ == end_) return nullptr;
        return take(buf_.data() + end_);  // a last line without '\n' (refused by CsvCore)
      }
      refill();
    }
  }

 private:
  static constexpr std::size_t kBlock = std::size_t{1} << 16;  // small files stay cheap
  static constexpr std::size_t kMaxLine = std::size_t{1} << 26;

  char* take(char* line_end) {
    char* line = buf_.data() + begin_;
    const std::size_t n = static_cast<std::size_t>(line_end - line);
    if (line_end == buf_.data() + end_) {  // no newline: make room for the terminator
      buf_.push_back('\0');
      line = buf_.data() + begin_;
      line_end = line + n;
    }
    *line_end = '\0';
    if (n > 0 && line[n - 1] == '\r') line[n - 1] = '\0';
    begin_ = scan_ = std::min(begin_ + n + 1, end_);
    return line;
  }

  void refill() {
    if (begin_ > 0) {  // keep the partial line, at the front
      std::memmove(buf_.data(), buf_.data() + begin_, end_ - begin_);
      end_ -= begin_;
      scan_ -= begin_;
      begin_ = 0;
    }
    if (end_ == buf_.size()) {
      if (buf_.size() >= kMaxLine) throw std::runtime_error("line longer than 64 MiB");
      buf_.resize(buf_.size() * 2);
    }
    const std::size_t got = std::fread(buf_.data() + end_, 1, buf_.size() - end_, f_);
    if (got == 0) {
      if (std::ferror(f_)) throw std::runtime_error("read error");
      eof_ = true;
    }
    end_ += got;
  }

  std::FILE* f_;
  std::vector<char> buf_;
  std::size_t begin_ = 0, scan_ = 0, end_ = 0;  // current line start, search start, data end
  bool eof_ = false;
};

struct CsvCore::Impl {
  std::string file;
  std::unique_ptr<LineSource> in;
  std::vector<int> col_order;   // per file column: requested index or -1
  std::vector<char*> row;       // per requested column: cell text (nullptr: absent column)
  std::vector<bool> present;
  std::vector<std::string> names;
  long line = 0;
};

CsvCore::CsvCore(const std::filesystem::path& file, const std::string_view* columns, std::size_t n,
                 bool allow_extra, bool allow_missing)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.file = file.string();
  if (const std::string what = file_kind::problem(file, "CSV file"); !what.empty())
    throw CsvError(m.file, 0, "", what + (what.rfind("no such", 0) == 0 ? " (missing stream?)" : ""));
  {
    std::ifstream f(file, std::ios::binary | std::ios::ate);
    if (!f) throw CsvError(m.file, 0, "", "cannot open file (missing stream?)");
    const auto size = static_cast<long long>(f.tellg());
    if (size <= 0) throw CsvError(m.file, 1, "", "empty file: header missing");
    f.seekg(-1, std::ios::end);
    char last = 0;
    f.get(last);
    if (last != '\n') {
      // Count lines so the error names the last one.
      f.seekg(0);
      long lines = 1;
      for (char c; f.get(c);) lines += c == '\n';
      throw CsvError(m.file, lines, "", "truncated last line (no newline at the end of the file)");
    }
  }
  m.in = std::make_unique<LineSource>(m.file);
  if (!m.in->is_open()) throw CsvError(m.file, 0, "", std::string("cannot open file: ") + std::strerror(errno));
  char* header = nullptr;
  try {
    header = m.in->next_line();  // throws for a line longer than 64 MiB, or a read error
  } catch (const std::exception& e) {
    throw CsvError(m.file, 1, "", e.what());
  }
  m.line = 1;
  if (!header) throw CsvError(m.file, 1, "", "header missing");
  if (file_kind::starts_with_bom(header))
    throw CsvError(m.file, 1, "", file_kind::kBomProblem);
  std::vector<std::string> file_cols;
  {
    std::string_view h(header);
    for (;;) {
      const std::size_t k = h.find(',');
      file_cols.emplace_back(trim(h.substr(0, k)));
      if (k == std::string_view::npos) break;
      h.remove_prefix(k + 1);
    }
  }
  m.names.assign(columns, columns + n);
  m.present.assign(n, false);
  m.row.assign(n, nullptr);
  m.col_order.assign(file_cols.size(), -1);
  std::unordered_set<std::string_view> seen;  // linear in the header's width (was quadratic)
  seen.reserve(file_cols.size());
  for (std::size_t j = 0; j < file_cols.size(); ++j) {
    if (!seen.insert(file_cols[j]).second) throw CsvError(m.file, 1, file_cols[j], "duplicated column in header");
    for (std::size_t i = 0; i < n; ++i)
      if (file_cols[j] == columns[i]) {
        m.col_order[j] = static_cast<int>(i);
        m.present[i] = true;
      }
    if (m.col_order[j] < 0 && !allow_extra) {
      // Units are part of the names: the same stem with another suffix is an unknown unit.
      const std::string_view got(file_cols[j]);
      const std::string_view stem = got.substr(0, got.rfind('_'));
      for (std::size_t i = 0; i < n; ++i)
        if (got.rfind('_') != std::string_view::npos && columns[i].substr(0, columns[i].rfind('_')) == stem)
          throw CsvError(m.file, 1, file_cols[j],
                         "unknown unit (expected column '" + std::string(columns[i]) + "')");
      throw CsvError(m.file, 1, file_cols[j].empty() ? "(empty name)" : file_cols[j],
                     "unexpected column in header");
    }
  }
  for (std::size_t i = 0; i < n; ++i)
    if (!m.present[i] && !allow_missing)
      throw CsvError(m.file, 1, std::string(columns[i]), "missing column in header");
}

CsvCore::~CsvCore() = default;

bool CsvCore::next_row() {
  Impl& m = *impl_;
  char* line = nullptr;
  try {
    line = m.in->next_line();
  } catch (const std::exception& e) {
    throw CsvError(m.file, m.line + 1, "", e.what());
  }
  if (!line) return false;
  ++m.line;
  try {
    ::io::detail::parse_line<::io::trim_chars<' ', '\t'>, ::io::no_quote_escape<','>>(line, m.row.data(),
                                                                                      m.col_order);
  } catch (const ::io::error::too_few_columns&) {
    throw CsvError(m.file, m.line, "", "too few cells (expected " + std::to_string(m.col_order.size()) + ")");
  } catch (const ::io::error::too_many_columns&) {
    throw CsvError(m.file, m.line, "", "too many cells (expected " + std::to_string(m.col_order.size()) + ")");
  }
  return true;
}

std::string_view CsvCore::cell(std::size_t i) const {
  const char* c = impl_->row[i];
  return c ? std::string_view(c) : std::string_view();
}
bool CsvCore::has_column(std::size_t i) const { return impl_->present[i]; }
long CsvCore::line() const { return impl_->line; }
const std::string& CsvCore::file() const { return impl_->file; }

}  // namespace detail
}  // namespace ffibvs::io
