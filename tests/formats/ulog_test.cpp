// The native ULog reader (lib/io/ulog.*) on logs written from the specification by
// tests/formats/ulog_writer.hpp. tests/data/ulog/spec_sample.ulg is sample_log() below, written to a
// file; tests/data/ulog/ulog2csv/ holds what pyulog's ulog2csv (v1.2.3, commit 3cf1779) wrote
// for it (`python3 -m pyulog.ulog2csv spec_sample.ulg -o ulog2csv`): the reader must give the
// same files byte for byte (docs/ulog.md).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "formats/ulog.hpp"
#include "ulog_writer.hpp"

namespace ffibvs::io::ulog {
namespace {

namespace fs = std::filesystem;
using test::Payload;
using test::UlogWriter;

const fs::path kUlogData = fs::path(FFIBVS_SOURCE_DIR) / "tests" / "data" / "ulog";

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

constexpr float kFloatNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kFloatInf = std::numeric_limits<float>::infinity();

/// Formats of the sample log: nested types (with their own padding), arrays of them, top-level
/// padding in the middle and at the end (the end one not logged), a char array, a single char,
/// a topic whose name has a '/', timestamp not the first field.
void sample_formats(UlogWriter& w) {
  w.format("vec3:uint64_t timestamp;float[3] v;uint8_t[4] _padding0;");
  w.format("arm:vec3 pos;int16_t[2] temp_cdeg;bool ok;uint8_t[1] _padding0;");
  w.format("vehicle_local_position:uint64_t timestamp;uint64_t timestamp_sample;float x;float y;float z;float vx;"
           "float vy;float vz;double ref_lat;double ref_lon;float ref_alt;bool xy_valid;bool v_xy_valid;"
           "uint8_t[2] _padding0;");
  w.format("sensor_gps:uint64_t timestamp;uint64_t time_utc_usec;int32_t lat;int32_t lon;int32_t alt;"
           "float vel_n_m_s;uint8_t fix_type;char[8] device;int8_t[3] _padding0;");
  w.format("nested_demo:uint64_t timestamp;arm[2] arms;vec3 pose;char c;uint8_t[3] _padding0;double tail;"
           "int64_t big;uint32_t[1] one;");
  w.format("late_stamp:float value;uint8_t[4] _padding0;uint64_t timestamp;uint16_t count;uint8_t[6] _padding1;");
  w.format("ns/debug:uint64_t timestamp;int8_t level;uint8_t[7] _padding0;");
  w.format("never_logged:uint64_t timestamp;float v;");
}

Payload local_position(std::uint64_t t, float x, float vx, bool valid) {
  Payload p;
  p.u64(t).u64(t - 5000).f32(x).f32(-5.0f + 0.5f * x).f32(-12.0f).f32(vx).f32(0.5f).f32(0.25f);
  p.f64(48.1173).f64(11.5166667).f32(545.4f).u8(valid).u8(1);  // trailing _padding0 not logged
  return p;
}

Payload gps(std::uint64_t t, std::int32_t lat, std::uint8_t fix, std::string_view device) {
  Payload p;
  p.u64(t).u64(1600000000000000ULL + t).i32(lat).i32(115166667).i32(545400).f32(5.125f).u8(fix);
  p.chars(device, 8);  // trailing int8_t[3] _padding0 not logged
  return p;
}

Payload vec3(std::uint64_t t, float a, float b, float c) {
  return std::move(Payload().u64(t).f32(a).f32(b).f32(c).u8(0xaa).u8(0xbb).u8(0).u8(0));  // nested: padding kept
}

Payload nested(std::uint64_t t, float k, double tail) {
  Payload p;
  p.u64(t);
  for (int i = 0; i < 2; ++i) {
    p.raw(vec3(t - 10 - i, k * (i + 1), -k, 1e-5f * static_cast<float>(i + 1)).bytes());
    p.i16(static_cast<std::int16_t>(-1234 + i)).i16(2500).u8(i == 0).u8(0);
  }
  p.raw(vec3(t - 1, 0.1f, 1e16f, -0.0f).bytes());
  p.i8('Z').u8(1).u8(2).u8(3).f64(tail).i64(-9007199254740993LL).u32(4294967295u);
  return p;
}

/// The sample log (tests/data/ulog/spec_sample.ulg).
UlogWriter sample_log() {
  UlogWriter w(1000000);
  w.flag_bits();
  sample_formats(w);
  w.info_string("sys_name", "PX4");
  w.info("uint32_t ver_sw_release", Payload().u32(0x010402ff).bytes());
  w.info("int32_t time_ref_utc", Payload().i32(-3600).bytes());
  w.info_multiple(false, "char[6] perf_top", "line 1");
  w.info_multiple(true, "char[6] perf_top", "line 2");
  w.info_multiple(false, "char[6] perf_top", "again!");
  w.param_f32("MPC_XY_VEL_MAX", 12.0f);
  w.param_i32("SYS_AUTOSTART", 4001);
  w.param_default_f32(0b11, "MPC_XY_VEL_MAX", 10.0f);
  w.add_logged(0, 0, "vehicle_local_position");
  w.add_logged(0, 1, "sensor_gps");
  w.add_logged(1, 2, "sensor_gps");
  w.add_logged(0, 3, "nested_demo");
  w.add_logged(0, 4, "late_stamp");
  w.add_logged(2, 5, "ns/debug");
  w.add_logged(0, 6, "never_logged");
  w.logging('6', 1000500, "logger started");
  w.data(0, local_position(1100000, 10.0f, 1.0f, true));
  w.data(1, gps(1100100, 481173000, 3, "ublox"));
  w.data(2, gps(1100200, 481173001, 2, "ublox-fw"));  // fills all 8 chars: no NUL
  w.data(3, nested(1100300, 2.5f, 1.0 / 3.0));
  w.data(4, Payload().f32(kFloatNaN).u8(9).u8(9).u8(9).u8(9).u64(1100400).u16(7));  // trailing padding not logged
  w.data(5, Payload().u64(1100500).i8(-7));
  w.sync();
  w.data(0, local_position(1200000, 11.0f, -kFloatInf, false));
  w.dropout(35);
  w.message('X', "a message type from the future");  // unknown: skipped by spec
  w.data(1, gps(1200100, -481173000, 3, ""));
  w.param_f32("MPC_XY_VEL_MAX", 8.0f);
  w.logging_tagged('4', 3, 1200150, "camera: frame dropped");
  w.data(2, gps(1200200, 481173002, 3, "u"));
  w.data(3, nested(1200300, 1e-4f, 1e22));
  w.data(4, Payload().f32(0.0001f).u8(0).u8(0).u8(0).u8(0).u64(1200400).u16(65535));
  w.info_string("vehicle_uuid", "0123456789");
  w.data(0, local_position(1300000, 123456789.0f, 3.4e38f, true));
  w.data(5, Payload().u64(1300500).i8(127));
  return w;
}

/// A log with one topic "t" of format `fields` subscribed as msg_id 0, instance 0.
UlogWriter one_topic_log(std::string_view fields) {
  UlogWriter w(0);
  w.flag_bits();
  w.format("t:" + std::string(fields));
  w.add_logged(0, 0, "t");
  return w;
}

std::map<std::string, std::string> ulog2csv_outputs() {
  std::map<std::string, std::string> out;  // by table key
  const std::string prefix = "spec_sample_";
  for (const auto& e : fs::directory_iterator(kUlogData / "ulog2csv")) {
    const std::string name = e.path().filename().string();
    out[name.substr(prefix.size(), name.size() - prefix.size() - 4)] = read_bytes(e.path());
  }
  return out;
}

// --- against ulog2csv -----------------------------------------------------------------------

TEST(Ulog, SampleFileIsWhatTheWriterWrites) {
  if (std::getenv("FFIBVS_REGENERATE_ULOG_SAMPLE")) {  // docs/ulog.md, "Tests"
    std::ofstream(kUlogData / "spec_sample.ulg", std::ios::binary) << sample_log().bytes();
  }
  EXPECT_EQ(read_bytes(kUlogData / "spec_sample.ulg"), sample_log().bytes())
      << "regenerate tests/data/ulog (docs/ulog.md, 'Tests') after changing sample_log()";
}

TEST(Ulog, TablesAreUlog2csvsFilesByteForByte) {
  const Log log = read_file(kUlogData / "spec_sample.ulg");
  const auto want = ulog2csv_outputs();
  ASSERT_EQ(want.size(), 6u);
  std::set<std::string> keys;
  for (const auto& [k, t] : log.tables) keys.insert(k);
  std::set<std::string> want_keys;
  for (const auto& [k, csv] : want) want_keys.insert(k);
  EXPECT_EQ(keys, want_keys);  // never_logged has no rows: no file, no table
  for (const auto& [k, csv] : want) {
    ASSERT_TRUE(log.tables.count(k)) << k;
    EXPECT_EQ(log.tables.at(k).csv(), csv) << k;
  }
}

// --- structure ----------------------------------------------------------------------------------

TEST(Ulog, MultiInstanceTopicsAreSeparateTables) {
  const Log log = read(sample_log().bytes(), "mem.ulg");
  const Table& g0 = log.tables.at("sensor_gps_0");
  const Table& g1 = log.tables.at("sensor_gps_1");
  EXPECT_EQ(g0.multi_id, 0);
  EXPECT_EQ(g1.multi_id, 1);
  ASSERT_EQ(g0.rows(), 2u);
  ASSERT_EQ(g1.rows(), 2u);
  const std::size_t lat = *g0.column("lat");
  EXPECT_EQ(g0.number(1, lat), -481173000.0);
  EXPECT_EQ(g1.number(1, lat), 481173002.0);
  EXPECT_EQ(g1.text(0, *g1.column("device")), "ublox-fw");  // all 8 chars, no NUL
  EXPECT_EQ(g0.text(1, *g0.column("device")), "");
  EXPECT_EQ(log.tables.at("ns_debug_2").topic, "ns/debug");  // '/' -> '_' in the key only
}

TEST(Ulog, NestedTypesAndArraysAreFlattenedAsUlog2csvNamesThem) {
  const Log log = read(sample_log().bytes(), "mem.ulg");
  const Table& t = log.tables.at("nested_demo_0");
  std::vector<std::string> names;
  for (const Column& c : t.columns) names.push_back(c.name);
  std::vector<std::string> want{"timestamp"};
  for (int i = 0; i < 2; ++i) {
    const std::string a = "arms[" + std::to_string(i) + "].";
    for (const char* s : {"pos.timestamp", "pos.v[0]", "pos.v[1]", "pos.v[2]", "pos._padding0[0]", "pos._padding0[1]",
                          "pos._padding0[2]", "pos._padding0[3]", "temp_cdeg[0]", "temp_cdeg[1]", "ok", "_padding0[0]"})
      want.push_back(a + s);
  }
  for (const char* s : {"pose.timestamp", "pose.v[0]", "pose.v[1]", "pose.v[2]", "pose._padding0[0]",
                        "pose._padding0[1]", "pose._padding0[2]", "pose._padding0[3]", "c", "tail", "big", "one[0]"})
    want.push_back(s);
  EXPECT_EQ(names, want);  // nested padding is a column (ulog2csv skips only top-level _padding)
  EXPECT_EQ(t.row_size, 8u + 2 * (24 + 2 * 2 + 2) + 24 + 1 + 3 + 8 + 8 + 4);
  EXPECT_EQ(t.number(0, *t.column("arms[1].pos.v[0]")), 5.0);
  EXPECT_EQ(t.text(0, *t.column("arms[0].temp_cdeg[0]")), "-1234");
  EXPECT_EQ(t.text(0, *t.column("c")), "90");  // a single char is a number (int8), as in ulog2csv
  EXPECT_EQ(t.text(0, *t.column("big")), "-9007199254740993");
  EXPECT_EQ(t.text(0, *t.column("one[0]")), "4294967295");
  EXPECT_EQ(t.text(1, *t.column("tail")), "1e+22");
  // Timestamp first even when it is not the first field; top-level padding has no column.
  const Table& late = log.tables.at("late_stamp_0");
  ASSERT_EQ(late.columns.size(), 3u);
  EXPECT_EQ(late.columns[0].name, "timestamp");
  EXPECT_EQ(late.columns[1].name, "value");
  EXPECT_EQ(late.columns[2].name, "count");
  EXPECT_EQ(late.row_size, 4u + 4 + 8 + 2);  // trailing _padding1 not logged
  EXPECT_EQ(late.text(0, 1), "nan");
  EXPECT_EQ(late.text(1, 2), "65535");
}

TEST(Ulog, InfoParametersStringsAndDropouts) {
  const Log log = read(sample_log().bytes(), "mem.ulg");
  EXPECT_EQ(log.version, 1);
  EXPECT_EQ(log.start_timestamp_us, 1000000u);
  EXPECT_EQ(log.info.at("sys_name").text(), "PX4");
  EXPECT_EQ(log.info.at("sys_name").type, "char[3]");
  EXPECT_EQ(*log.info.at("ver_sw_release").number(), double(0x010402ff));
  EXPECT_EQ(*log.info.at("time_ref_utc").number(), -3600.0);
  EXPECT_EQ(log.info.at("vehicle_uuid").text(), "0123456789");  // an info in the data section
  const auto& perf = log.info_multiple.at("perf_top");
  ASSERT_EQ(perf.size(), 2u);
  ASSERT_EQ(perf[0].size(), 2u);  // "line 2" continues "line 1"
  EXPECT_EQ(perf[0][1].text(), "line 2");
  EXPECT_EQ(perf[1][0].text(), "again!");
  EXPECT_EQ(*log.initial_parameters.at("MPC_XY_VEL_MAX").number(), 12.0);
  EXPECT_EQ(*log.initial_parameters.at("SYS_AUTOSTART").number(), 4001.0);
  EXPECT_EQ(*log.default_parameters.at(0).at("MPC_XY_VEL_MAX").number(), 10.0);
  EXPECT_EQ(*log.default_parameters.at(1).at("MPC_XY_VEL_MAX").number(), 10.0);
  ASSERT_EQ(log.changed_parameters.size(), 1u);
  EXPECT_EQ(log.changed_parameters[0].timestamp_us, 1200100u);  // the last data timestamp before it
  EXPECT_EQ(*log.changed_parameters[0].value.number(), 8.0);
  ASSERT_EQ(log.logged_strings.size(), 2u);
  EXPECT_EQ(log.logged_strings[0].level, '6');
  EXPECT_FALSE(log.logged_strings[0].tag);
  EXPECT_EQ(log.logged_strings[0].timestamp_us, 1000500u);
  EXPECT_EQ(log.logged_strings[0].message, "logger started");
  EXPECT_EQ(*log.logged_strings[1].tag, 3);
  EXPECT_EQ(log.logged_strings[1].message, "camera: frame dropped");
  ASSERT_EQ(log.dropouts.size(), 1u);
  EXPECT_EQ(log.dropouts[0].duration_ms, 35);
  EXPECT_EQ(log.dropouts[0].timestamp_us, 1200000u);
  EXPECT_EQ(log.sync_messages, 1);
  EXPECT_EQ(log.last_timestamp_us, 1300500u);
  EXPECT_FALSE(log.truncation);
  // The one issue: the unknown message type, skipped (the data after it is read).
  ASSERT_EQ(log.issues.size(), 1u) << log.issues[0].what;
  EXPECT_NE(log.issues[0].what.find("'X'"), std::string::npos) << log.issues[0].what;
  EXPECT_EQ(log.tables.at("sensor_gps_0").rows(), 2u);
}

TEST(Ulog, TopicFilterKeepsOnlyTheNamedTopics) {
  const Log log = read(sample_log().bytes(), "mem.ulg", ReadOptions{{"sensor_gps"}});
  ASSERT_EQ(log.tables.size(), 2u);
  EXPECT_TRUE(log.tables.count("sensor_gps_0"));
  EXPECT_TRUE(log.tables.count("sensor_gps_1"));
  EXPECT_EQ(log.issues.size(), 1u);  // filtered topics' data is not an issue
}

// --- damaged files --------------------------------------------------------------------------

TEST(Ulog, TruncatedAnywhereKeepsEveryCompleteMessage) {
  const std::string full = sample_log().bytes();
  const Log whole = read(full, "full.ulg");
  // Where messages end (a cut there loses nothing that was written).
  std::set<std::size_t> boundaries{16};
  for (std::size_t p = 16; p + 3 <= full.size();) {
    p += 3 + (static_cast<std::uint8_t>(full[p]) | static_cast<std::uint8_t>(full[p + 1]) << 8);
    boundaries.insert(p);
  }
  for (std::size_t cut = 16; cut < full.size(); ++cut) {
    const Log log = read(std::string_view(full).substr(0, cut), "cut.ulg");
    EXPECT_EQ(log.truncation.has_value(), !boundaries.count(cut)) << cut;
    if (log.truncation) {
      EXPECT_NE(log.truncation->what.find("discarded"), std::string::npos);
    }
    for (const auto& [key, t] : log.tables) {  // every table is a prefix of the whole file's
      const Table& w = whole.tables.at(key);
      ASSERT_LE(t.data.size(), w.data.size());
      EXPECT_TRUE(std::equal(t.data.begin(), t.data.end(), w.data.begin())) << key << " cut " << cut;
    }
  }
  // Cut inside the last message: everything before it is there.
  const Log last = read(std::string_view(full).substr(0, full.size() - 3), "cut.ulg");
  ASSERT_TRUE(last.truncation);
  EXPECT_EQ(last.truncation->offset, *std::prev(boundaries.end(), 2));
  EXPECT_EQ(describe(last, *last.truncation).rfind("cut.ulg: byte " + std::to_string(last.truncation->offset) +
                                                       ": the file ends inside message 'D'", 0), 0u)
      << describe(last, *last.truncation);
  EXPECT_EQ(last.tables.at("ns_debug_2").rows(), 1u);
  EXPECT_EQ(last.tables.at("vehicle_local_position_0").rows(), 3u);
}

TEST(Ulog, BadMagicAndShortHeaderAreRefusedNamingTheByte) {
  std::string bad = sample_log().bytes();
  bad[3] = 'X';
  try {
    read(bad, "logs/bad.ulg");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("logs/bad.ulg: byte 0: not a ULog file", 0), 0u) << e.what();
  }
  try {
    read(sample_log().bytes().substr(0, 10), "short.ulg");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "short.ulg: byte 10: truncated header: 10 of 16 bytes");
  }
  EXPECT_THROW(read("", "empty.ulg"), InputError);
  EXPECT_THROW(read_file("/nonexistent/x.ulg"), InputError);
}

TEST(Ulog, UnknownIncompatibleFlagsAreRefused) {
  UlogWriter w(0);
  w.flag_bits(0, 0b10);  // bit 1 of incompat_flags[0]: undefined
  sample_formats(w);
  try {
    read(w.bytes(), "new.ulg");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("new.ulg: byte 27: unknown incompatible flag bits"), std::string::npos)
        << e.what();
  }
  UlogWriter w2(0);
  w2.flag_bits(0xff, 0, 0, 0, 0, 0x01);  // incompat_flags[1..7]; unknown compat bits are fine
  EXPECT_THROW(read(w2.bytes(), "new2.ulg"), InputError);
  UlogWriter w3(0);
  w3.flag_bits(0xff);
  EXPECT_NO_THROW(read(w3.bytes(), "compat.ulg"));
  // Logs written before the flag bits message existed have none: read as they are.
  UlogWriter old(0);
  old.format("t:uint64_t timestamp;float v;").add_logged(0, 0, "t").data(0, Payload().u64(3).f32(0.5f));
  const Log l = read(old.bytes(), "old.ulg");
  EXPECT_TRUE(l.issues.empty());
  EXPECT_EQ(l.tables.at("t_0").csv(), "timestamp,v\n3,0.5\n");
}

TEST(Ulog, UnknownSubscriptionWrongSizeAndMissingFormatAreSkippedAndReported) {
  UlogWriter w = one_topic_log("uint64_t timestamp;float v;");
  w.add_logged(0, 1, "missing_format");
  w.data(0, Payload().u64(10).f32(1.0f));
  w.data(7, Payload().u64(11).f32(2.0f));          // no subscription 7
  w.data(0, Payload().u64(12).f32(3.0f).u8(0));    // one byte too many
  w.data(1, Payload().u64(13));                    // its format is missing
  w.data(0, Payload().u64(14).f32(4.0f));
  const Log log = read(w.bytes(), "x.ulg");
  ASSERT_EQ(log.tables.size(), 1u);
  EXPECT_EQ(log.tables.at("t_0").rows(), 2u);
  EXPECT_EQ(log.tables.at("t_0").text(1, 1), "4.0");
  ASSERT_EQ(log.issues.size(), 4u);
  EXPECT_NE(log.issues[0].what.find("'missing_format'"), std::string::npos) << log.issues[0].what;
  EXPECT_NE(log.issues[1].what.find("msg_id 7 without a subscription"), std::string::npos) << log.issues[1].what;
  EXPECT_NE(log.issues[2].what.find("has 13 bytes, its format 12"), std::string::npos) << log.issues[2].what;
  EXPECT_NE(log.issues[3].what.find("no usable format"), std::string::npos) << log.issues[3].what;
}

TEST(Ulog, DataWithItsTrailingPaddingIsAccepted) {
  // The specification lets a writer leave the trailing padding out; a message with it is read
  // and the padding dropped.
  UlogWriter w = one_topic_log("uint64_t timestamp;uint8_t v;uint8_t[7] _padding0;");
  w.data(0, Payload().u64(1).u8(5));
  w.data(0, Payload().u64(2).u8(6).raw(std::string(7, '\0')));
  const Log log = read(w.bytes(), "pad.ulg");
  EXPECT_TRUE(log.issues.empty());
  EXPECT_EQ(log.tables.at("t_0").csv(), "timestamp,v\n1,5\n2,6\n");
}

TEST(Ulog, CorruptHeaderResynchronisesAtTheNextSyncMessage) {
  UlogWriter w = one_topic_log("uint64_t timestamp;float v;");
  w.data(0, Payload().u64(1).f32(1.0f));
  w.raw(std::string("\x00\x00\x00garbage", 10));  // a message header of size 0, type 0
  w.data(0, Payload().u64(2).f32(2.0f));            // lost: before the sync
  w.sync();
  w.data(0, Payload().u64(3).f32(3.0f));
  const Log log = read(w.bytes(), "c.ulg");
  EXPECT_EQ(log.tables.at("t_0").csv(), "timestamp,v\n1,1.0\n3,3.0\n");
  ASSERT_EQ(log.issues.size(), 1u);
  EXPECT_NE(log.issues[0].what.find("resynchronised"), std::string::npos) << log.issues[0].what;
  // Without a sync message after the corruption, reading stops there (reported).
  UlogWriter w2 = one_topic_log("uint64_t timestamp;float v;");
  w2.data(0, Payload().u64(1).f32(1.0f));
  w2.raw(std::string("\x00\x00\x00", 3));
  w2.data(0, Payload().u64(2).f32(2.0f));
  const Log l2 = read(w2.bytes(), "c2.ulg");
  EXPECT_EQ(l2.tables.at("t_0").rows(), 1u);
  ASSERT_EQ(l2.issues.size(), 1u);
  EXPECT_NE(l2.issues[0].what.find("no sync message"), std::string::npos) << l2.issues[0].what;
}

TEST(Ulog, AppendedDataIsReadAfterTheCutMessage) {
  // A log cut in the middle of a message, then data appended (e.g. by hardfault_log): the
  // appended_offsets[0] points at the appended part; the cut message is discarded.
  UlogWriter w(0);
  w.flag_bits(0, 1, 0);  // offset patched below
  w.format("t:uint64_t timestamp;float v;");
  w.add_logged(0, 0, "t");
  w.data(0, Payload().u64(1).f32(1.0f));
  w.raw(std::string("\x0e\x00" "D\x00\x00\x02\x00", 7));  // a data message cut after 4 of 14 bytes
  const std::uint64_t offset = w.size();
  w.data(0, Payload().u64(5).f32(5.0f));
  w.logging('3', 6, "hardfault");
  std::string bytes = w.bytes();
  for (int i = 0; i < 8; ++i) bytes[16 + 3 + 16 + static_cast<std::size_t>(i)] = static_cast<char>((offset >> (8 * i)) & 0xff);
  const Log log = read(bytes, "a.ulg");
  ASSERT_EQ(log.appended_offsets.size(), 1u);
  EXPECT_EQ(log.appended_offsets[0], offset);
  EXPECT_EQ(log.tables.at("t_0").csv(), "timestamp,v\n1,1.0\n5,5.0\n");
  ASSERT_EQ(log.logged_strings.size(), 1u);
  ASSERT_EQ(log.issues.size(), 1u);
  EXPECT_NE(log.issues[0].what.find("cut by the appended data"), std::string::npos) << log.issues[0].what;
  EXPECT_FALSE(log.truncation);
}

// --- numbers as numpy writes them ---------------------------------------------------------------

TEST(Ulog, NumbersAreWrittenAsNumpyStr) {
  // str(numpy.float64(v)) / str(numpy.float32(v)), numpy 1.24.
  EXPECT_EQ(numpy_str(0.0), "0.0");
  EXPECT_EQ(numpy_str(-0.0), "-0.0");
  EXPECT_EQ(numpy_str(1.0), "1.0");
  EXPECT_EQ(numpy_str(0.1), "0.1");
  EXPECT_EQ(numpy_str(1.0 / 3.0), "0.3333333333333333");
  EXPECT_EQ(numpy_str(0.0001), "0.0001");
  EXPECT_EQ(numpy_str(9.999e-05), "9.999e-05");
  EXPECT_EQ(numpy_str(1e-05), "1e-05");
  EXPECT_EQ(numpy_str(1e16), "1e+16");
  EXPECT_EQ(numpy_str(9999999000000000.0), "9999999000000000.0");
  EXPECT_EQ(numpy_str(1.5e16), "1.5e+16");
  EXPECT_EQ(numpy_str(2.5e-300), "2.5e-300");
  EXPECT_EQ(numpy_str(5e-324), "5e-324");
  EXPECT_EQ(numpy_str(std::nan("")), "nan");
  EXPECT_EQ(numpy_str(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(numpy_str_float32(123456789.0f), "123456790.0");
  EXPECT_EQ(numpy_str_float32(0.33333334f), "0.33333334");
  EXPECT_EQ(numpy_str_float32(0.0001f), "1e-04");  // binary32 0.0001 is below 1e-4
  EXPECT_EQ(numpy_str_float32(9.9999e-5f), "9.9999e-05");
  EXPECT_EQ(numpy_str_float32(1e16f), "1e+16");
  EXPECT_EQ(numpy_str_float32(3.4e38f), "3.4e+38");
  EXPECT_EQ(numpy_str_float32(1e-45f), "1e-45");
  EXPECT_EQ(numpy_str_float32(16777216.0f), "16777216.0");
}

}  // namespace
}  // namespace ffibvs::io::ulog
