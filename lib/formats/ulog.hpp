#pragma once
/// \file ulog.hpp
/// A reader of PX4's ULog format (.ulg), from its specification (PX4 docs, "ULog File Format";
/// docs/ulog.md is this project's account of it and of every rule below). It gives, per topic
/// instance, the table pyulog's `ulog2csv` (v1.2.3) writes as `<log>_<topic>_<instance>.csv`,
/// cell for cell, plus the log's info, parameters, logged strings and dropouts.
///
/// Self-contained: only the standard library and core/error.hpp. Pure apart from read_file
/// (which reads the file it is given); nothing is printed. Little-endian throughout.
///
/// Errors: a file that cannot be a readable ULog (bad magic, a header cut short, incompatible
/// flag bits the specification says a reader must refuse) throws InputError
/// "<file>: byte <offset>: <what>". Everything else is read past and recorded in Log::issues
/// with its byte offset: unknown message types (skipped, as the specification requires), data
/// of an unknown subscription, a subscription without a usable format, a corrupt message
/// (resynchronised at the next sync message). A file that ends in the middle of a message
/// (a log cut off by a power loss) is read up to its last complete message and
/// Log::truncation says where and what was lost.

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ffibvs::io::ulog {

/// The ULog basic types (spec "Data types"), all little-endian.
enum class Type : std::uint8_t { Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float, Double, Bool, Char };

/// The type of a basic type name ("uint64_t", "float", "bool", ...); nullopt for any other name.
std::optional<Type> type_from_name(std::string_view name);
/// Size in bytes of one value of `t` (1, 2, 4 or 8).
std::size_t type_size(Type t);

/// A number as numpy's str() writes it, which is how ulog2csv writes every numeric cell:
/// integers in decimal; float (binary32) and double by their shortest round-trip digits,
/// positional when 1e-4 <= |v| < 1e16 or v = 0 (always with a decimal point: "1.0", "-0.0"),
/// else scientific with a signed exponent of at least two digits ("1e-05", "1.5e+16");
/// "nan", "inf", "-inf". A float is formatted as binary32 (its own shortest digits).
std::string numpy_str(double v);
std::string numpy_str_float32(float v);

/// One column of a topic table, in ulog2csv's naming: arrays flattened as `name[i]`, nested
/// types as `name.sub` (`name[i].sub` for arrays of them), a char array as one text column
/// `name`. Top-level `_padding*` fields are not columns (their bytes are skipped).
struct Column {
  std::string name;
  Type type = Type::UInt8;
  std::uint32_t offset = 0;  ///< Byte offset of the (first) value in a row.
  std::uint32_t length = 1;  ///< Characters of a text column; 1 for a numeric column.
  bool text = false;         ///< A char array shown as text (up to its first NUL).
};

/// One topic instance: its rows as ulog2csv writes them. Invariants: data.size() ==
/// rows() * row_size; every column lies within row_size; columns[0] is `timestamp`.
struct Table {
  std::string topic;          ///< Message name, e.g. "vehicle_local_position".
  int multi_id = 0;           ///< Instance.
  std::vector<Column> columns;
  std::size_t row_size = 0;   ///< Bytes of one row (the message without trailing padding).
  std::vector<std::uint8_t> data;  ///< The rows' bytes, as logged, in log order.

  std::size_t rows() const { return row_size == 0 ? 0 : data.size() / row_size; }
  /// Index of the column called `name`; nullopt if there is none.
  std::optional<std::size_t> column(std::string_view name) const;
  /// The value of a numeric column as a double (exact for every float and for integers up to
  /// 2^53; a uint64 above that is rounded). NaN for a text column.
  double number(std::size_t row, std::size_t col) const;
  /// A cell exactly as ulog2csv writes it (numpy_str of the value, or the text).
  std::string text(std::size_t row, std::size_t col) const;
  /// The whole CSV file ulog2csv writes for this table: header line, then one line per row,
  /// cells joined by `delimiter`, each line ending in '\n'.
  std::string csv(char delimiter = ',') const;
};

/// The key of a topic instance, as in ulog2csv's file names `<log>_<key>.csv`: the topic with
/// '/' replaced by '_', '_', the instance ("vehicle_gps_position_0").
std::string table_key(std::string_view topic, int multi_id);

/// A typed value of an info, multi-info or parameter message: its declared type ("char[5]",
/// "int32_t", "float[3]", ...) and its bytes.
struct Value {
  std::string type;
  std::string bytes;
  /// The text of a char[] value; a scalar number by numpy_str; other arrays as hex bytes.
  std::string text() const;
  /// A scalar numeric value as a double; nullopt for text and arrays.
  std::optional<double> number() const;
};

/// A logged string ('L', or tagged 'C' with its tag).
struct LoggedString {
  std::uint8_t level = 0;           ///< '0' (EMERG) .. '7' (DEBUG), as in the Linux kernel.
  std::optional<std::uint16_t> tag; ///< Tagged messages only.
  std::uint64_t timestamp_us = 0;
  std::string message;
};

/// A dropout ('O'): logging messages lost for duration_ms, after the last data timestamp seen.
struct Dropout {
  std::uint64_t timestamp_us = 0;  ///< The largest data timestamp before it (the log start if none).
  std::uint16_t duration_ms = 0;
};

/// A parameter changed in the data section, at the largest data timestamp seen before it.
struct ParameterChange {
  std::uint64_t timestamp_us = 0;
  std::string name;
  Value value;
};

/// Something read past, with the byte offset of the message it concerns.
struct Issue {
  std::uint64_t offset = 0;
  std::string what;
};

/// What to read.
struct ReadOptions {
  /// Only these topics (message names) get tables (ulog2csv -m); empty: every topic.
  std::vector<std::string> topics;
};

/// A whole log.
struct Log {
  std::string file;                     ///< Name used in messages.
  int version = 0;                      ///< Header's format version (1 today).
  std::uint64_t start_timestamp_us = 0; ///< Header's timestamp: logging start [us].
  std::array<std::uint8_t, 8> compat_flags{}, incompat_flags{};
  std::vector<std::uint64_t> appended_offsets;  ///< Non-zero appended-data offsets, in order.
  std::map<std::string, Value> info;            ///< 'I' by key (a repeated key: the last).
  /// 'M' by key: a list of values per message series (is_continued joins a series).
  std::map<std::string, std::vector<std::vector<Value>>> info_multiple;
  std::map<std::string, Value> initial_parameters;  ///< 'P' in the definitions section.
  std::vector<ParameterChange> changed_parameters;  ///< 'P' in the data section.
  /// 'Q' by default type bit (0: system, 1: current setup), then name.
  std::map<int, std::map<std::string, Value>> default_parameters;
  std::vector<LoggedString> logged_strings;     ///< 'L' and 'C', in log order.
  std::vector<Dropout> dropouts;
  std::map<std::string, Table> tables;          ///< By table_key(topic, multi_id); only topics with rows.
  std::uint64_t last_timestamp_us = 0;          ///< Largest data timestamp (the start without data).
  int sync_messages = 0;
  std::vector<Issue> issues;                    ///< In file order.
  std::optional<Issue> truncation;              ///< Set when the file ends inside a message.
};

/// Reads a ULog held in memory; `file` names it in messages. Throws InputError (see above).
Log read(std::string_view bytes, std::string file, const ReadOptions& options = {});
/// Reads the ULog file `path`. Throws InputError if it cannot be read or is not a ULog.
Log read_file(const std::filesystem::path& path, const ReadOptions& options = {});

/// "<file>: byte <offset>: <what>".
std::string describe(const Log& log, const Issue& issue);

}  // namespace ffibvs::io::ulog
