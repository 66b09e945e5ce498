#include "formats/ulog.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>

#include "core/error.hpp"

namespace ffibvs::io::ulog {

namespace {

constexpr std::array<std::uint8_t, 7> kMagic{0x55, 0x4c, 0x6f, 0x67, 0x01, 0x12, 0x35};
constexpr std::array<std::uint8_t, 8> kSyncMagic{0x2f, 0x73, 0x13, 0x20, 0x25, 0x0c, 0xbb, 0x12};
constexpr std::size_t kHeaderSize = 16;    // magic, version, timestamp
constexpr std::size_t kMsgHeaderSize = 3;  // uint16 msg_size, uint8 msg_type
constexpr std::size_t kFlagBitsSize = 40;  // compat[8], incompat[8], appended_offsets[3]
/// An unknown message type larger than this is taken for corruption (as pyulog does): real ULog
/// messages are far smaller, and a garbage header most often claims a large size.
constexpr std::size_t kMaxPlausibleUnknownSize = 10000;
constexpr int kMaxNesting = 32;  // deeper nesting than this is taken for a circular definition

/// Little-endian unsigned integer of N bytes at p.
template <typename T>
T le(const char* p) {
  static_assert(std::is_integral_v<T>);
  std::make_unsigned_t<T> v = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i)
    v |= static_cast<std::make_unsigned_t<T>>(static_cast<std::uint8_t>(p[i])) << (8 * i);
  return static_cast<T>(v);
}

float le_float(const char* p) {
  const std::uint32_t u = le<std::uint32_t>(p);
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

double le_double(const char* p) {
  const std::uint64_t u = le<std::uint64_t>(p);
  double d;
  std::memcpy(&d, &u, sizeof d);
  return d;
}

std::string hex(std::string_view bytes) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    if (i) s += ' ';
    const auto b = static_cast<std::uint8_t>(bytes[i]);
    s += digits[b >> 4];
    s += digits[b & 15];
  }
  return s;
}

std::string printable_type(std::uint8_t t) {
  if (t >= 0x20 && t < 0x7f) return "'" + std::string(1, static_cast<char>(t)) + "'";
  return "0x" + hex(std::string(1, static_cast<char>(t)));
}

/// numpy's str() of a binary32 or binary64 value (see numpy_str).
template <typename F>
std::string numpy_float(F v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v < 0 ? "-inf" : "inf";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific);
  const std::string_view s(buf, static_cast<std::size_t>(res.ptr - buf));
  // s = [-]d[.ddd]e(+|-)XX: the shortest round-trip digits and the decimal exponent.
  const bool negative = s.front() == '-';
  const std::size_t e = s.find('e');
  std::string digits;
  for (char c : s.substr(negative ? 1 : 0, e - (negative ? 1 : 0)))
    if (c != '.') digits += c;
  int exp10 = 0;
  std::from_chars(s.data() + e + (s[e + 1] == '+' ? 2 : 1), s.data() + s.size(), exp10);
  const long double a = std::fabs(static_cast<long double>(v));
  std::string out = negative ? "-" : "";
  if (a == 0.0L || (a >= 1e-4L && a < 1e16L)) {  // positional, as numpy's scalar str()
    const int point = exp10 + 1;                   // digits before the decimal point
    const int n = static_cast<int>(digits.size());
    if (point <= 0) out += "0." + std::string(static_cast<std::size_t>(-point), '0') + digits;
    else if (point >= n) out += digits + std::string(static_cast<std::size_t>(point - n), '0') + ".0";
    else out += digits.substr(0, static_cast<std::size_t>(point)) + "." + digits.substr(static_cast<std::size_t>(point));
  } else {  // scientific: trailing zeros and a bare decimal point trimmed, exponent >= 2 digits
    out += digits.substr(0, 1);
    if (digits.size() > 1) out += "." + digits.substr(1);
    const int ae = exp10 < 0 ? -exp10 : exp10;
    out += exp10 < 0 ? "e-" : "e+";
    if (ae < 10) out += '0';
    out += std::to_string(ae);
  }
  return out;
}

/// The value of basic type t at p, as ulog2csv writes it.
std::string cell_text(Type t, const char* p) {
  switch (t) {
    case Type::Int8:
    case Type::Bool:  // pyulog reads bool and char as int8
    case Type::Char: return std::to_string(static_cast<int>(static_cast<std::int8_t>(p[0])));
    case Type::UInt8: return std::to_string(static_cast<unsigned>(static_cast<std::uint8_t>(p[0])));
    case Type::Int16: return std::to_string(le<std::int16_t>(p));
    case Type::UInt16: return std::to_string(le<std::uint16_t>(p));
    case Type::Int32: return std::to_string(le<std::int32_t>(p));
    case Type::UInt32: return std::to_string(le<std::uint32_t>(p));
    case Type::Int64: return std::to_string(le<std::int64_t>(p));
    case Type::UInt64: return std::to_string(le<std::uint64_t>(p));
    case Type::Float: return numpy_float(le_float(p));
    case Type::Double: return numpy_float(le_double(p));
  }
  return "";
}

double cell_number(Type t, const char* p) {
  switch (t) {
    case Type::Int8:
    case Type::Bool:
    case Type::Char: return static_cast<std::int8_t>(p[0]);
    case Type::UInt8: return static_cast<std::uint8_t>(p[0]);
    case Type::Int16: return le<std::int16_t>(p);
    case Type::UInt16: return le<std::uint16_t>(p);
    case Type::Int32: return le<std::int32_t>(p);
    case Type::UInt32: return le<std::uint32_t>(p);
    case Type::Int64: return static_cast<double>(le<std::int64_t>(p));
    case Type::UInt64: return static_cast<double>(le<std::uint64_t>(p));
    case Type::Float: return le_float(p);
    case Type::Double: return le_double(p);
  }
  return std::nan("");
}

// --- format definitions ---------------------------------------------------------------------

struct FieldDef {
  std::string type;    ///< basic type name or a format name
  int array_size = 0;  ///< 0: not an array
  std::string name;
};

struct Format {
  std::string name;
  std::vector<FieldDef> fields;
};

/// Parses "name:type field;type[n] field;..." (spec 'F'). Returns an error text on failure.
std::optional<std::string> parse_format(std::string_view text, Format& f) {
  const std::size_t colon = text.find(':');
  if (colon == std::string_view::npos || colon == 0) return "format without 'name:'";
  f.name = std::string(text.substr(0, colon));
  std::string_view rest = text.substr(colon + 1);
  while (!rest.empty()) {
    const std::size_t semi = rest.find(';');
    const std::string_view field = rest.substr(0, semi);
    rest = semi == std::string_view::npos ? std::string_view() : rest.substr(semi + 1);
    if (field.empty()) continue;
    const std::size_t space = field.find(' ');
    if (space == std::string_view::npos || space == 0 || space + 1 >= field.size())
      return "field '" + std::string(field) + "' is not 'type name'";
    FieldDef d;
    std::string_view type = field.substr(0, space);
    d.name = std::string(field.substr(space + 1));
    const std::size_t lb = type.find('[');
    if (lb != std::string_view::npos) {
      const std::size_t rb = type.find(']', lb);
      int n = -1;
      const auto r = std::from_chars(type.data() + lb + 1, type.data() + (rb == std::string_view::npos ? lb + 1 : rb), n);
      if (rb == std::string_view::npos || rb + 1 != type.size() || r.ec != std::errc() ||
          r.ptr != type.data() + rb || n < 1)
        return "field '" + std::string(field) + "': bad array length";
      d.array_size = n;
      type = type.substr(0, lb);
    }
    d.type = std::string(type);
    f.fields.push_back(std::move(d));
  }
  if (f.fields.empty()) return "format '" + f.name + "' has no fields";
  return std::nullopt;
}

struct FlatField {
  std::string name;
  Type type;
  std::uint32_t offset;
};

/// Flattens a format as pyulog does: arrays of basic types as name[i], nested types as
/// prefix.name (prefix.name[i]. for arrays of them), in definition order, packed.
std::optional<std::string> flatten(const std::map<std::string, Format>& formats, const std::string& type_name,
                                   const std::string& prefix, int depth, std::vector<FlatField>& out,
                                   std::uint32_t& offset) {
  if (depth > kMaxNesting) return "nesting deeper than " + std::to_string(kMaxNesting) + " (a circular definition?)";
  const auto it = formats.find(type_name);
  if (it == formats.end()) return "no format definition of '" + type_name + "'";
  for (const FieldDef& d : it->second.fields) {
    if (const std::optional<Type> t = type_from_name(d.type)) {
      const auto size = static_cast<std::uint32_t>(type_size(*t));
      if (d.array_size > 0) {
        for (int i = 0; i < d.array_size; ++i) {
          out.push_back({prefix + d.name + "[" + std::to_string(i) + "]", *t, offset});
          offset += size;
        }
      } else {
        out.push_back({prefix + d.name, *t, offset});
        offset += size;
      }
    } else if (d.array_size > 0) {
      for (int i = 0; i < d.array_size; ++i)
        if (auto e = flatten(formats, d.type, prefix + d.name + "[" + std::to_string(i) + "].", depth + 1, out, offset))
          return e;
    } else if (auto e = flatten(formats, d.type, prefix + d.name + ".", depth + 1, out, offset)) {
      return e;
    }
  }
  return std::nullopt;
}

bool starts_with(std::string_view s, std::string_view p) { return s.substr(0, p.size()) == p; }

/// The layout of a subscribed topic: its columns (ulog2csv's), its row size without trailing
/// padding (what PX4 logs) and with it (also accepted, the padding then dropped).
struct Layout {
  std::vector<Column> columns;
  std::size_t size = 0, size_with_padding = 0;
  Type timestamp_type = Type::UInt64;
  std::uint32_t timestamp_offset = 0;
};

std::optional<std::string> make_layout(const std::map<std::string, Format>& formats, const std::string& topic,
                                       Layout& layout) {
  std::vector<FlatField> flat;
  std::uint32_t offset = 0;
  if (auto e = flatten(formats, topic, "", 0, flat, offset)) return e;
  layout.size_with_padding = offset;
  // Trailing top-level padding is not logged (spec); pyulog drops it from the fields.
  while (!flat.empty() && starts_with(flat.back().name, "_padding")) flat.pop_back();
  layout.size = flat.empty() ? 0 : flat.back().offset + type_size(flat.back().type);
  // ulog2csv's columns: fields in order, top-level _padding skipped, a char array as one text
  // column at the place of its element [0], then timestamp moved to the front.
  std::map<std::string, std::size_t> text_columns;
  for (const FlatField& f : flat) {
    if (starts_with(f.name, "_padding")) continue;
    if (f.type == Type::Char && f.name.back() == ']') {
      const std::size_t lb = f.name.rfind('[');
      const std::string base = f.name.substr(0, lb);
      const auto found = text_columns.find(base);
      if (found == text_columns.end()) {
        text_columns[base] = layout.columns.size();
        layout.columns.push_back({base, Type::Char, f.offset, 1, true});
      } else {
        ++layout.columns[found->second].length;
      }
      continue;
    }
    layout.columns.push_back({f.name, f.type, f.offset, 1, false});
  }
  const auto ts = std::find_if(layout.columns.begin(), layout.columns.end(),
                               [](const Column& c) { return c.name == "timestamp" && !c.text; });
  if (ts == layout.columns.end()) return "format '" + topic + "' has no timestamp field";
  const Column t = *ts;
  layout.columns.erase(ts);
  layout.columns.insert(layout.columns.begin(), t);
  if (t.type != Type::UInt64 && t.type != Type::UInt32 && t.type != Type::UInt16 && t.type != Type::UInt8)
    return "format '" + topic + "': timestamp must be uint64_t, uint32_t, uint16_t or uint8_t";
  layout.timestamp_type = t.type;
  layout.timestamp_offset = t.offset;
  return std::nullopt;
}

// --- the reader -------------------------------------------------------------------------------

struct Subscription {
  std::string topic;
  int multi_id = 0;
  bool usable = false;      ///< a layout was made
  bool filtered = false;    ///< not among ReadOptions::topics
  bool reported = false;    ///< its first unusable data message was reported
  Layout layout;
  Table table;
};

class Reader {
 public:
  Reader(std::string_view bytes, const ReadOptions& options, Log& log)
      : b_(bytes), options_(options), log_(log) {}

  void run() {
    header();
    std::size_t pos = messages(kHeaderSize, b_.size(), true);
    if (stopped_) return finish();
    // Appended data: the data section up to each appended offset, then from it.
    std::vector<std::uint64_t> ends;
    if (log_.incompat_flags[0] & 1) ends = log_.appended_offsets;
    for (std::size_t i = 0; i < ends.size() && !stopped_; ++i) {
      if (ends[i] < pos) {
        issue(kHeaderSize, "appended_offsets[" + std::to_string(i) + "] = " + std::to_string(ends[i]) +
                               " lies before byte " + std::to_string(pos) + " already read: ignored");
        continue;
      }
      if (ends[i] > b_.size()) {
        truncate(ends[i], "appended data at byte " + std::to_string(ends[i]) + " lies beyond the end of the file (" +
                              std::to_string(b_.size()) + " bytes)");
        messages(pos, b_.size(), false);
        return finish();
      }
      messages(pos, static_cast<std::size_t>(ends[i]), false);
      pos = static_cast<std::size_t>(ends[i]);
    }
    if (!stopped_) messages(pos, b_.size(), false);
    finish();
  }

 private:
  [[noreturn]] void fail(std::uint64_t offset, const std::string& what) const {
    throw InputError(log_.file + ": byte " + std::to_string(offset) + ": " + what);
  }
  void issue(std::uint64_t offset, std::string what) { log_.issues.push_back({offset, std::move(what)}); }
  void truncate(std::uint64_t offset, std::string what) {
    if (!log_.truncation) log_.truncation = Issue{offset, std::move(what)};
  }

  void header() {
    if (b_.size() < kMagic.size() || std::memcmp(b_.data(), kMagic.data(), kMagic.size()) != 0)
      fail(0, "not a ULog file: the file magic 55 4c 6f 67 01 12 35 expected, found " +
                  (b_.empty() ? std::string("nothing") : hex(b_.substr(0, std::min<std::size_t>(b_.size(), 7)))));
    if (b_.size() < kHeaderSize)
      fail(b_.size(), "truncated header: " + std::to_string(b_.size()) + " of 16 bytes");
    log_.version = static_cast<std::uint8_t>(b_[7]);
    log_.start_timestamp_us = le<std::uint64_t>(b_.data() + 8);
    log_.last_timestamp_us = log_.start_timestamp_us;
    if (log_.version > 1)
      issue(7, "file format version " + std::to_string(log_.version) + " is newer than 1: read as version 1");
  }

  /// Messages from `pos` up to `end` (a message that would end after `end` is discarded): the
  /// definitions section (which ends before the first 'A', 'L' or 'C') or the data section.
  /// Returns where it stopped.
  std::size_t messages(std::size_t pos, std::size_t end, bool definitions) {
    while (!stopped_) {
      if (pos >= end) return pos;
      if (pos + kMsgHeaderSize > b_.size()) return cut(pos, 0, 0), pos;
      const std::size_t size = le<std::uint16_t>(b_.data() + pos);
      const auto type = static_cast<std::uint8_t>(b_[pos + 2]);
      if (definitions && (type == 'A' || type == 'L' || type == 'C')) return pos;  // the data section begins
      if (pos + kMsgHeaderSize + size > b_.size()) return cut(pos, size, type), pos;
      if (pos + kMsgHeaderSize + size > end) {
        issue(pos, "message " + printable_type(type) + " of " + std::to_string(size) +
                       " bytes is cut by the appended data at byte " + std::to_string(end) + ": discarded");
        return pos;
      }
      const std::string_view msg = b_.substr(pos + kMsgHeaderSize, size);
      // Types of the other section are skipped (as pyulog does).
      const bool other_section = definitions ? std::strchr("DOSR", type) != nullptr : (type == 'B' || type == 'F');
      if (type != 0 && other_section) {
        issue(pos, "message type " + printable_type(type) + " does not belong in the " +
                       (definitions ? "definitions" : "data") + " section: skipped");
        pos += kMsgHeaderSize + size;
        continue;
      }
      switch (type) {
        case 'B': flag_bits(pos, msg); break;
        case 'F': format(pos, msg); break;
        case 'I': info(pos, msg); break;
        case 'M': info_multiple(pos, msg); break;
        case 'P': parameter(pos, msg, !definitions); break;
        case 'Q': parameter_default(pos, msg); break;
        case 'A': add_logged(pos, msg); break;
        case 'D': data_message(pos, msg); break;
        case 'L': logging(pos, msg, false); break;
        case 'C': logging(pos, msg, true); break;
        case 'O':
          if (msg.size() < 2) issue(pos, "dropout message of " + std::to_string(size) + " bytes (2 expected): skipped");
          else log_.dropouts.push_back({log_.last_timestamp_us, le<std::uint16_t>(msg.data())});
          break;
        case 'S':
          if (msg.size() < kSyncMagic.size() || std::memcmp(msg.data(), kSyncMagic.data(), kSyncMagic.size()) != 0)
            issue(pos, "sync message without the sync magic");
          ++log_.sync_messages;
          break;
        case 'R': break;  // unsubscribe: "not used currently"; ulog2csv keeps the topic's rows
        default:
          if (corrupt(type, size)) {
            pos = resync(pos, type, size);
            continue;
          }
          issue(pos, "message type " + printable_type(type) + " (" + std::to_string(size) +
                         " bytes) unknown: skipped");
      }
      pos += kMsgHeaderSize + size;
    }
    return pos;
  }

  /// The file ends inside the message at pos (of `size` bytes; 0/0: inside its header).
  void cut(std::size_t pos, std::size_t size, std::uint8_t type) {
    const std::size_t left = b_.size() - pos;
    if (size == 0 && type == 0)
      truncate(pos, "the file ends inside a message header (" + std::to_string(left) + " of 3 bytes): discarded");
    else
      truncate(pos, "the file ends inside message " + printable_type(type) + " of " + std::to_string(size) +
                        " bytes (" + std::to_string(left - kMsgHeaderSize) + " present): discarded");
    stopped_ = true;
  }

  static bool corrupt(std::uint8_t type, std::size_t size) {
    return type == 0 || size == 0 || size > kMaxPlausibleUnknownSize;
  }

  /// A corrupt message header at pos: continue after the next sync message, else stop.
  std::size_t resync(std::size_t pos, std::uint8_t type, std::size_t size) {
    const std::string_view magic(reinterpret_cast<const char*>(kSyncMagic.data()), kSyncMagic.size());
    const std::size_t found = b_.find(magic, pos + 1);
    const std::string what = "corrupt message header (type " + printable_type(type) + ", size " + std::to_string(size) + ")";
    if (found == std::string_view::npos) {
      issue(pos, what + " and no sync message after it: the last " + std::to_string(b_.size() - pos) +
                     " bytes are not read");
      stopped_ = true;
      return b_.size();
    }
    const std::size_t next = found + magic.size();
    issue(pos, what + ": resynchronised at the sync message ending at byte " + std::to_string(next) + " (" +
                   std::to_string(next - pos) + " bytes skipped)");
    ++log_.sync_messages;
    return next;
  }

  void flag_bits(std::size_t pos, std::string_view msg) {
    if (msg.size() < kFlagBitsSize)
      fail(pos, "flag bits message of " + std::to_string(msg.size()) + " bytes, at least 40 expected");
    if (pos != kHeaderSize) issue(pos, "flag bits message is not the first message (the specification requires it)");
    for (std::size_t i = 0; i < 8; ++i) {
      log_.compat_flags[i] = static_cast<std::uint8_t>(msg[i]);
      log_.incompat_flags[i] = static_cast<std::uint8_t>(msg[8 + i]);
    }
    log_.appended_offsets.clear();
    for (std::size_t i = 0; i < 3; ++i) log_.appended_offsets.push_back(le<std::uint64_t>(msg.data() + 16 + 8 * i));
    while (!log_.appended_offsets.empty() && log_.appended_offsets.back() == 0) log_.appended_offsets.pop_back();
    // Bit 0 of incompat_flags[0] (data appended) is the only one defined: any other means a
    // breaking change this reader cannot handle, and the specification says to refuse.
    for (std::size_t i = 0; i < 8; ++i) {
      const std::uint8_t unknown_bits = i == 0 ? log_.incompat_flags[0] & ~1u : log_.incompat_flags[i];
      if (unknown_bits)
        fail(pos + kMsgHeaderSize + 8 + i, "unknown incompatible flag bits set (incompat_flags[" + std::to_string(i) +
                                               "] = 0x" + hex(std::string(1, static_cast<char>(log_.incompat_flags[i]))) +
                                               "): the log cannot be read");
    }
  }

  void format(std::size_t pos, std::string_view msg) {
    Format f;
    if (auto e = parse_format(msg, f)) return issue(pos, "format definition: " + *e + ": ignored");
    formats_[f.name] = std::move(f);
  }

  /// key_len, "type name", value (spec 'I'; 'M' and 'Q' have one more leading byte).
  std::optional<std::pair<std::string, Value>> key_value(std::size_t pos, std::string_view msg, const char* what) {
    if (msg.empty()) return issue(pos, std::string(what) + " message without a key: skipped"), std::nullopt;
    const std::size_t key_len = static_cast<std::uint8_t>(msg[0]);
    if (1 + key_len > msg.size())
      return issue(pos, std::string(what) + " message: key of " + std::to_string(key_len) + " bytes exceeds the message"),
             std::nullopt;
    const std::string_view key = msg.substr(1, key_len);
    const std::size_t space = key.find(' ');
    if (space == std::string_view::npos || space == 0 || space + 1 == key.size())
      return issue(pos, std::string(what) + " message: key '" + std::string(key) + "' is not 'type name'"), std::nullopt;
    Value v{std::string(key.substr(0, space)), std::string(msg.substr(1 + key_len))};
    return std::make_pair(std::string(key.substr(space + 1)), std::move(v));
  }

  void info(std::size_t pos, std::string_view msg) {
    if (auto kv = key_value(pos, msg, "info")) log_.info[kv->first] = std::move(kv->second);
  }

  void info_multiple(std::size_t pos, std::string_view msg) {
    if (msg.empty()) return issue(pos, "info multiple message without content: skipped");
    const bool continued = msg[0] != 0;
    auto kv = key_value(pos, msg.substr(1), "info multiple");
    if (!kv) return;
    auto& series = log_.info_multiple[kv->first];
    if (continued && !series.empty()) series.back().push_back(std::move(kv->second));
    else series.push_back({std::move(kv->second)});
  }

  void parameter(std::size_t pos, std::string_view msg, bool changed) {
    auto kv = key_value(pos, msg, "parameter");
    if (!kv) return;
    if (changed) log_.changed_parameters.push_back({log_.last_timestamp_us, kv->first, std::move(kv->second)});
    else log_.initial_parameters[kv->first] = std::move(kv->second);
  }

  void parameter_default(std::size_t pos, std::string_view msg) {
    if (msg.empty()) return issue(pos, "default parameter message without content: skipped");
    const auto bits = static_cast<std::uint8_t>(msg[0]);
    auto kv = key_value(pos, msg.substr(1), "default parameter");
    if (!kv) return;
    for (int bit = 0; bit < 8; ++bit)
      if (bits & (1u << bit)) log_.default_parameters[bit][kv->first] = kv->second;
  }

  void add_logged(std::size_t pos, std::string_view msg) {
    if (msg.size() < 4) return issue(pos, "subscription message of " + std::to_string(msg.size()) + " bytes: skipped");
    Subscription s;
    s.multi_id = static_cast<std::uint8_t>(msg[0]);
    const auto msg_id = le<std::uint16_t>(msg.data() + 1);
    s.topic = std::string(msg.substr(3));
    s.filtered = !options_.topics.empty() &&
                 std::find(options_.topics.begin(), options_.topics.end(), s.topic) == options_.topics.end();
    if (!s.filtered) {
      if (auto e = make_layout(formats_, s.topic, s.layout))
        issue(pos, "subscription of '" + s.topic + "' (msg_id " + std::to_string(msg_id) + "): " + *e +
                       ": its data is skipped");
      else
        s.usable = true;
    }
    s.table.topic = s.topic;
    s.table.multi_id = s.multi_id;
    s.table.columns = s.layout.columns;
    s.table.row_size = s.layout.size;
    const auto it = subs_.find(msg_id);
    if (it != subs_.end()) {
      issue(pos, "msg_id " + std::to_string(msg_id) + " subscribed again (to '" + s.topic + "'): " +
                     std::to_string(it->second.table.rows()) + " earlier rows of '" + it->second.topic + "' dropped");
      it->second = std::move(s);
    } else {
      order_.push_back(msg_id);
      subs_.emplace(msg_id, std::move(s));
    }
  }

  void data_message(std::size_t pos, std::string_view msg) {
    if (msg.size() < 2) return issue(pos, "data message of " + std::to_string(msg.size()) + " bytes: skipped");
    const auto msg_id = le<std::uint16_t>(msg.data());
    const auto it = subs_.find(msg_id);
    if (it == subs_.end()) {
      if (unknown_ids_.insert(msg_id).second)
        issue(pos, "data of msg_id " + std::to_string(msg_id) + " without a subscription: skipped (and any later)");
      return;
    }
    Subscription& s = it->second;
    if (s.filtered) return;
    if (!s.usable) {
      if (!s.reported) issue(pos, "data of '" + s.topic + "' (no usable format): skipped (and any later)");
      s.reported = true;
      return;
    }
    const std::string_view row = msg.substr(2);
    if (row.size() < s.layout.size || row.size() > s.layout.size_with_padding) {
      issue(pos, "data of '" + s.topic + "' has " + std::to_string(row.size()) + " bytes, its format " +
                     std::to_string(s.layout.size) +
                     (s.layout.size_with_padding != s.layout.size
                          ? " (" + std::to_string(s.layout.size_with_padding) + " with trailing padding)"
                          : std::string()) +
                     ": skipped");
      return;
    }
    s.table.data.insert(s.table.data.end(), row.begin(), row.begin() + static_cast<std::ptrdiff_t>(s.layout.size));
    const char* t = row.data() + s.layout.timestamp_offset;
    std::uint64_t ts = 0;
    switch (s.layout.timestamp_type) {
      case Type::UInt8: ts = 1000u * static_cast<std::uint8_t>(*t); break;  // milliseconds (spec)
      case Type::UInt16: ts = le<std::uint16_t>(t); break;
      case Type::UInt32: ts = le<std::uint32_t>(t); break;
      default: ts = le<std::uint64_t>(t); break;
    }
    log_.last_timestamp_us = std::max(log_.last_timestamp_us, ts);
  }

  void logging(std::size_t pos, std::string_view msg, bool tagged) {
    const std::size_t head = tagged ? 11 : 9;
    if (msg.size() < head)
      return issue(pos, std::string(tagged ? "tagged " : "") + "logged string message of " + std::to_string(msg.size()) +
                            " bytes: skipped");
    LoggedString s;
    s.level = static_cast<std::uint8_t>(msg[0]);
    if (tagged) s.tag = le<std::uint16_t>(msg.data() + 1);
    s.timestamp_us = le<std::uint64_t>(msg.data() + (tagged ? 3 : 1));
    s.message = std::string(msg.substr(head));
    log_.logged_strings.push_back(std::move(s));
  }

  /// ulog2csv's tables: per (topic, instance) the first subscription (in subscription order)
  /// that has rows; a later one with rows is reported, as ulog2csv overwrites its file with
  /// the first one's.
  void finish() {
    for (const std::uint16_t id : order_) {
      Subscription& s = subs_.at(id);
      if (!s.usable || s.table.rows() == 0) continue;
      const std::string key = table_key(s.topic, s.multi_id);
      if (log_.tables.count(key)) {
        issue(0, "'" + key + "' has a second subscription (msg_id " + std::to_string(id) + ") with " +
                     std::to_string(s.table.rows()) + " rows: only the first subscription's rows are kept, as ulog2csv does");
        continue;
      }
      log_.tables.emplace(key, std::move(s.table));
    }
  }

  std::string_view b_;
  const ReadOptions& options_;
  Log& log_;
  bool stopped_ = false;
  std::map<std::string, Format> formats_;
  std::map<std::uint16_t, Subscription> subs_;
  std::vector<std::uint16_t> order_;  // msg_ids in order of first subscription
  std::set<std::uint16_t> unknown_ids_;
};

}  // namespace

std::optional<Type> type_from_name(std::string_view n) {
  static constexpr std::pair<std::string_view, Type> kTypes[] = {
      {"int8_t", Type::Int8},     {"uint8_t", Type::UInt8},   {"int16_t", Type::Int16}, {"uint16_t", Type::UInt16},
      {"int32_t", Type::Int32},   {"uint32_t", Type::UInt32}, {"int64_t", Type::Int64}, {"uint64_t", Type::UInt64},
      {"float", Type::Float},     {"double", Type::Double},   {"bool", Type::Bool},     {"char", Type::Char}};
  for (const auto& [name, t] : kTypes)
    if (name == n) return t;
  return std::nullopt;
}

std::size_t type_size(Type t) {
  switch (t) {
    case Type::Int8:
    case Type::UInt8:
    case Type::Bool:
    case Type::Char: return 1;
    case Type::Int16:
    case Type::UInt16: return 2;
    case Type::Int32:
    case Type::UInt32:
    case Type::Float: return 4;
    case Type::Int64:
    case Type::UInt64:
    case Type::Double: return 8;
  }
  return 1;
}

std::string numpy_str(double v) { return numpy_float(v); }
std::string numpy_str_float32(float v) { return numpy_float(v); }

std::optional<std::size_t> Table::column(std::string_view name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i].name == name) return i;
  return std::nullopt;
}

double Table::number(std::size_t row, std::size_t col) const {
  const Column& c = columns.at(col);
  if (c.text) return std::nan("");
  return cell_number(c.type, reinterpret_cast<const char*>(data.data()) + row * row_size + c.offset);
}

std::string Table::text(std::size_t row, std::size_t col) const {
  const Column& c = columns.at(col);
  const char* p = reinterpret_cast<const char*>(data.data()) + row * row_size + c.offset;
  if (!c.text) return cell_text(c.type, p);
  std::size_t n = 0;  // up to the first NUL, as ulog2csv
  while (n < c.length && p[n] != '\0') ++n;
  return std::string(p, n);
}

std::string Table::csv(char delimiter) const {
  std::string out;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i) out += delimiter;
    out += columns[i].name;
  }
  out += '\n';
  const std::size_t n = rows();
  for (std::size_t r = 0; r < n; ++r) {
    for (std::size_t i = 0; i < columns.size(); ++i) {
      if (i) out += delimiter;
      out += text(r, i);
    }
    out += '\n';
  }
  return out;
}

std::string table_key(std::string_view topic, int multi_id) {
  std::string k(topic);
  std::replace(k.begin(), k.end(), '/', '_');
  return k + "_" + std::to_string(multi_id);
}

std::string Value::text() const {
  if (starts_with(type, "char[")) return bytes;
  if (const std::optional<Type> t = type_from_name(type); t && bytes.size() == type_size(*t))
    return cell_text(*t, bytes.data());
  return hex(bytes);
}

std::optional<double> Value::number() const {
  const std::optional<Type> t = type_from_name(type);
  if (!t || *t == Type::Char || bytes.size() != type_size(*t)) return std::nullopt;
  return cell_number(*t, bytes.data());
}

Log read(std::string_view bytes, std::string file, const ReadOptions& options) {
  Log log;
  log.file = std::move(file);
  Reader(bytes, options, log).run();
  return log;
}

Log read_file(const std::filesystem::path& path, const ReadOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(path.string() + ": read error");
  return read(bytes, path.string(), options);
}

std::string describe(const Log& log, const Issue& issue) {
  return log.file + ": byte " + std::to_string(issue.offset) + ": " + issue.what;
}

}  // namespace ffibvs::io::ulog
