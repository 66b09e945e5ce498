#pragma once
/// \file ulog_writer.hpp
/// A ULog writer for tests, written from the specification (PX4 docs, "ULog File Format") and
/// independent of lib/io/ulog.cpp: every integer is put byte by byte, little-endian; each
/// message is header (uint16 msg_size, uint8 msg_type) + payload. It writes what it is told,
/// also things the specification forbids, so tests can build broken files.

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

namespace ffibvs::test {

/// A message payload built field by field.
class Payload {
 public:
  Payload& u8(std::uint8_t v) { return put(v, 1); }
  Payload& i8(std::int8_t v) { return put(static_cast<std::uint8_t>(v), 1); }
  Payload& u16(std::uint16_t v) { return put(v, 2); }
  Payload& i16(std::int16_t v) { return put(static_cast<std::uint16_t>(v), 2); }
  Payload& u32(std::uint32_t v) { return put(v, 4); }
  Payload& i32(std::int32_t v) { return put(static_cast<std::uint32_t>(v), 4); }
  Payload& u64(std::uint64_t v) { return put(v, 8); }
  Payload& i64(std::int64_t v) { return put(static_cast<std::uint64_t>(v), 8); }
  Payload& f32(float v) {
    std::uint32_t u;
    std::memcpy(&u, &v, 4);
    return put(u, 4);
  }
  Payload& f64(double v) {
    std::uint64_t u;
    std::memcpy(&u, &v, 8);
    return put(u, 8);
  }
  /// `s` in a char[n] field: padded with NUL (or cut) to n bytes.
  Payload& chars(std::string_view s, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) bytes_ += i < s.size() ? s[i] : '\0';
    return *this;
  }
  /// Raw bytes (e.g. a string without a terminating NUL, as the specification has them).
  Payload& raw(std::string_view s) {
    bytes_ += s;
    return *this;
  }
  const std::string& bytes() const { return bytes_; }

 private:
  Payload& put(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) bytes_ += static_cast<char>((v >> (8 * i)) & 0xff);
    return *this;
  }
  std::string bytes_;
};

/// A whole ULog file, message by message.
class UlogWriter {
 public:
  /// Header: the magic, `version`, the logging start [us].
  explicit UlogWriter(std::uint64_t start_us, std::uint8_t version = 1) {
    const unsigned char magic[] = {0x55, 0x4c, 0x6f, 0x67, 0x01, 0x12, 0x35};
    out_.assign(reinterpret_cast<const char*>(magic), sizeof magic);
    out_ += static_cast<char>(version);
    out_ += Payload().u64(start_us).bytes();
  }

  /// Any message: header + payload.
  UlogWriter& message(char type, const std::string& payload) {
    out_ += Payload().u16(static_cast<std::uint16_t>(payload.size())).u8(static_cast<std::uint8_t>(type)).bytes();
    out_ += payload;
    return *this;
  }
  /// 'B': compat and incompat flags (byte 0 of each) and the three appended-data offsets.
  UlogWriter& flag_bits(std::uint8_t compat0 = 0, std::uint8_t incompat0 = 0, std::uint64_t off0 = 0,
                        std::uint64_t off1 = 0, std::uint64_t off2 = 0, std::uint8_t incompat_other = 0) {
    Payload p;
    p.u8(compat0);
    for (int i = 1; i < 8; ++i) p.u8(0);
    p.u8(incompat0);
    for (int i = 1; i < 8; ++i) p.u8(incompat_other);
    p.u64(off0).u64(off1).u64(off2);
    return message('B', p.bytes());
  }
  /// 'F': "name:type field;..." as given.
  UlogWriter& format(std::string_view definition) { return message('F', std::string(definition)); }
  /// 'I' (also 'P' and, with a leading byte, 'M' / 'Q'): key_len, "type name", value bytes.
  UlogWriter& info(std::string_view type_and_name, const std::string& value, char type = 'I') {
    return message(type, Payload().u8(static_cast<std::uint8_t>(type_and_name.size())).raw(type_and_name).raw(value).bytes());
  }
  UlogWriter& info_string(std::string_view name, std::string_view value) {
    return info("char[" + std::to_string(value.size()) + "] " + std::string(name), std::string(value));
  }
  /// 'M': is_continued, key_len, key, value.
  UlogWriter& info_multiple(bool continued, std::string_view type_and_name, const std::string& value) {
    return message('M', Payload()
                            .u8(continued ? 1 : 0)
                            .u8(static_cast<std::uint8_t>(type_and_name.size()))
                            .raw(type_and_name)
                            .raw(value)
                            .bytes());
  }
  UlogWriter& param_i32(std::string_view name, std::int32_t v) {
    return info("int32_t " + std::string(name), Payload().i32(v).bytes(), 'P');
  }
  UlogWriter& param_f32(std::string_view name, float v) {
    return info("float " + std::string(name), Payload().f32(v).bytes(), 'P');
  }
  /// 'Q': default_types bits, then as 'P'.
  UlogWriter& param_default_f32(std::uint8_t bits, std::string_view name, float v) {
    const std::string key = "float " + std::string(name);
    return message('Q', Payload().u8(bits).u8(static_cast<std::uint8_t>(key.size())).raw(key).f32(v).bytes());
  }
  /// 'A': multi_id, msg_id, message name.
  UlogWriter& add_logged(std::uint8_t multi_id, std::uint16_t msg_id, std::string_view name) {
    return message('A', Payload().u8(multi_id).u16(msg_id).raw(name).bytes());
  }
  /// 'D': msg_id, then the message's fields.
  UlogWriter& data(std::uint16_t msg_id, const Payload& fields) {
    return message('D', Payload().u16(msg_id).raw(fields.bytes()).bytes());
  }
  /// 'L': log_level, timestamp, text.
  UlogWriter& logging(char level, std::uint64_t t_us, std::string_view text) {
    return message('L', Payload().u8(static_cast<std::uint8_t>(level)).u64(t_us).raw(text).bytes());
  }
  /// 'C': log_level, tag, timestamp, text.
  UlogWriter& logging_tagged(char level, std::uint16_t tag, std::uint64_t t_us, std::string_view text) {
    return message('C', Payload().u8(static_cast<std::uint8_t>(level)).u16(tag).u64(t_us).raw(text).bytes());
  }
  /// 'O': a dropout of `ms` milliseconds.
  UlogWriter& dropout(std::uint16_t ms) { return message('O', Payload().u16(ms).bytes()); }
  /// 'S': the sync magic.
  UlogWriter& sync() {
    const unsigned char m[] = {0x2f, 0x73, 0x13, 0x20, 0x25, 0x0c, 0xbb, 0x12};
    return message('S', std::string(reinterpret_cast<const char*>(m), sizeof m));
  }
  /// Bytes as they are (a corrupt stretch, a cut message).
  UlogWriter& raw(std::string_view bytes) {
    out_ += bytes;
    return *this;
  }

  std::size_t size() const { return out_.size(); }
  const std::string& bytes() const { return out_; }

 private:
  std::string out_;
};

}  // namespace ffibvs::test
