// Importers on small files in tests/data/import written from the formats' specifications.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "formats/csv_reader.hpp"
#include "formats/importers.hpp"
#include "formats/ulog.hpp"
#include "ulog_writer.hpp"

namespace ffibvs::io {
namespace {

namespace fs = std::filesystem;
const fs::path kData = fs::path(FFIBVS_SOURCE_DIR) / "tests" / "data" / "import";
constexpr double kDegRad = kPi / 180.0;

// WGS-84 radii of curvature (independent of the ECEF route the importer takes); at height h the
// arc length of a small angle is (radius + h) * angle.
double meridian_radius(double lat_deg) {
  const double e2 = 6.69437999014e-3, s = std::sin(lat_deg * kDegRad);
  return 6378137.0 * (1 - e2) / std::pow(1 - e2 * s * s, 1.5);
}
double normal_radius(double lat_deg) {
  const double e2 = 6.69437999014e-3, s = std::sin(lat_deg * kDegRad);
  return 6378137.0 / std::sqrt(1 - e2 * s * s);
}

TEST(CheckNmea, FramingAndChecksum) {
  NmeaSentence s;
  EXPECT_EQ(check_nmea("$HEHDT,92.5,T*11\r\n", s), NmeaCheck::Ok);
  EXPECT_EQ(s.type, "HDT");
  ASSERT_EQ(s.fields.size(), 2u);
  EXPECT_EQ(s.fields[0], "92.5");
  EXPECT_EQ(check_nmea("$HEHDT,92.5,T*12", s), NmeaCheck::BadChecksum);
  EXPECT_EQ(check_nmea("$HEHDT,92.6,T*11", s), NmeaCheck::BadChecksum);
  EXPECT_EQ(check_nmea("$HEHDT,92.5,T", s), NmeaCheck::Partial);
  EXPECT_EQ(check_nmea("HEHDT,92.5,T*11", s), NmeaCheck::Partial);
  EXPECT_EQ(check_nmea("$HEHDT,92.5,T*1", s), NmeaCheck::Partial);
  EXPECT_EQ(check_nmea("$HEHDT,92.5,T*ZZ", s), NmeaCheck::Partial);
}

TEST(ImportNmea, ShipFileEpochsAndCounts) {
  std::ifstream in(kData / "ship.nmea");
  ASSERT_TRUE(in);
  ImportFrame frame;
  ImportStats st;
  NmeaOptions o;
  o.rx_latency_s = 0.05;
  const auto v = import_nmea(in, frame, o, st);
  EXPECT_EQ(st.lines, 17);
  EXPECT_EQ(st.bad_checksum, 1);
  EXPECT_EQ(st.partial, 1);
  EXPECT_EQ(st.malformed, 2);    // a bad latitude, an altitude in feet
  EXPECT_EQ(st.unsupported, 1);  // GSV
  EXPECT_EQ(st.no_fix, 1);       // quality 0 / status V
  EXPECT_EQ(st.no_heading, 1);   // epoch 3: no HDT
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(st.used, 3);
  ASSERT_TRUE(frame.origin);
  EXPECT_NEAR(frame.origin->lat_deg, 48.0 + 7.038 / 60.0, 1e-12);
  EXPECT_NEAR(frame.origin->lon_deg, 11.0 + 31.0 / 60.0, 1e-12);
  EXPECT_DOUBLE_EQ(frame.origin->alt_m, 545.4);
  // Epoch 1: the origin, VTG 18 km/h at 90 deg (VTG is preferred over RMC), HDT 92.5 deg.
  EXPECT_DOUBLE_EQ(v[0].m.t_s, 0.0);
  EXPECT_DOUBLE_EQ(v[0].t_rx_s, 0.05);
  EXPECT_NEAR(v[0].m.p_W_m.norm(), 0.0, 1e-9);
  EXPECT_NEAR(v[0].m.v_W_mps.x(), 0.0, 1e-12);
  EXPECT_NEAR(v[0].m.v_W_mps.y(), 5.0, 1e-12);
  EXPECT_NEAR(v[0].m.heading_rad, 92.5 * kDegRad, 1e-12);
  // Epoch 2: 0.01' north, 0.5 m up, speed 0.
  EXPECT_DOUBLE_EQ(v[1].m.t_s, 1.0);
  const double lat0 = frame.origin->lat_deg;
  EXPECT_NEAR(v[1].m.p_W_m.x(), (meridian_radius(lat0) + 545.4) * (0.01 / 60.0) * kDegRad, 1e-3);
  EXPECT_NEAR(v[1].m.p_W_m.y(), 0.0, 1e-6);
  EXPECT_NEAR(v[1].m.p_W_m.z(), -0.5, 1e-3);
  EXPECT_NEAR(v[1].m.v_W_mps.norm(), 0.0, 1e-12);
  EXPECT_NEAR(v[1].m.heading_rad, 93.0 * kDegRad, 1e-12);
  // Epoch 3 (GN talker): 0.01' east; RMC 1.944 kn at 180 deg; no HDT: heading not available
  // (issue 19 item 2: it used to be the course over ground).
  EXPECT_DOUBLE_EQ(v[2].m.t_s, 6.0);
  EXPECT_NEAR(v[2].m.p_W_m.y(), (normal_radius(lat0) + 545.4) * std::cos(lat0 * kDegRad) * (0.01 / 60.0) * kDegRad, 1e-3);
  EXPECT_NEAR(v[2].m.v_W_mps.x(), -1.944 * 1852.0 / 3600.0, 1e-12);
  EXPECT_TRUE(std::isnan(v[2].m.heading_rad));
}

TEST(ImportNmea, UtcPlacedOnUavClockAndMidnightWrap) {
  // 23:59:59 then 00:00:01 the next day (dated by RMC): 2 s apart; on the UAV clock via the frame.
  const auto s = [](const std::string& body) {
    unsigned x = 0;
    for (char c : body) x ^= static_cast<unsigned char>(c);
    char buf[8];
    std::snprintf(buf, sizeof buf, "*%02X", x);
    return "$" + body + buf + "\n";
  };
  std::stringstream in(s("GPRMC,235959.00,A,4807.0380,N,01131.0000,E,0.0,0.0,230394,,") +
                       s("GPRMC,000001.00,A,4807.0380,N,01131.0000,E,0.0,0.0,240394,,"));
  ImportFrame frame;
  frame.origin = Geodetic{48.1173, 11.5166667, 545.4};  // RMC has no altitude: it cannot set the origin
  frame.t0_us = 5'000'000;
  const long long utc_0 = (8847LL * 86400 + 86399) * 1'000'000;  // 1994-03-23 23:59:59 UTC
  frame.utc_minus_clock_us = utc_0 - 6'000'000;                  // = UAV clock 6 s
  ImportStats st;
  const auto v = import_nmea(in, frame, {}, st);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_NEAR(v[0].m.t_s, 1.0, 1e-9);
  EXPECT_NEAR(v[1].m.t_s, 3.0, 1e-9);
}

TEST(ImportPx4, UavAndShipTopics) {
  Px4Options o;
  o.uav_prefix = (kData / "px4_uav").string();
  o.ship_prefix = (kData / "px4_ship").string();
  o.link_latency_s = 0.05;
  ImportFrame frame;
  const Px4Import r = import_px4(o, frame);
  ASSERT_EQ(r.uav_nav.size(), 4u);  // one row with xy_valid = 0 skipped
  EXPECT_EQ(r.uav_stats.invalid_rows, 1);
  ASSERT_TRUE(frame.t0_us);
  EXPECT_EQ(*frame.t0_us, 995000);  // the first timestamp_sample
  EXPECT_DOUBLE_EQ(frame.origin->lat_deg, 48.1173);
  EXPECT_EQ(*frame.utc_minus_clock_us, 1600000000000000LL);
  EXPECT_DOUBLE_EQ(r.uav_nav[0].m.t_s, 0.0);
  EXPECT_DOUBLE_EQ(r.uav_nav[0].t_rx_s, 0.005);
  EXPECT_DOUBLE_EQ(r.uav_nav[2].m.t_s, 0.3);
  EXPECT_EQ(r.uav_nav[2].m.p_W_m, Vec3(13.0, -3.5, -11.25));
  EXPECT_EQ(r.uav_nav[0].m.v_W_mps, Vec3(1.0, 0.5, 0.25));
  // Attitude: the latest vehicle_attitude at or before the sample (q -> ZYX Euler).
  EXPECT_NEAR(r.uav_nav[0].m.attitude_rad.roll, 0.1, 1e-12);
  EXPECT_NEAR(r.uav_nav[0].m.attitude_rad.pitch, -0.05, 1e-12);
  EXPECT_NEAR(r.uav_nav[0].m.attitude_rad.yaw, 0.5, 1e-12);
  EXPECT_NEAR(r.uav_nav[1].m.attitude_rad.yaw, 1.0, 1e-12);
  EXPECT_NEAR(r.uav_nav[2].m.attitude_rad.yaw, -2.0, 1e-12);
  // Ship: clocks aligned by time_utc_usec (ship clock 7 s ahead), row without 3D fix skipped.
  ASSERT_EQ(r.ship_nav.size(), 3u);
  EXPECT_EQ(r.ship_stats.invalid_rows, 1);
  EXPECT_NEAR(r.ship_nav[0].m.t_s, 0.005, 1e-12);
  EXPECT_NEAR(r.ship_nav[1].m.t_s, 0.205, 1e-12);
  EXPECT_NEAR(r.ship_nav[1].t_rx_s, 0.255, 1e-12);
  EXPECT_NEAR(r.ship_nav[0].m.p_W_m.norm(), 0.0, 1e-6);
  EXPECT_NEAR(r.ship_nav[1].m.p_W_m.x(), (meridian_radius(48.1173 + 0.00045) + 545.4) * 0.0009 * kDegRad, 2e-3);
  EXPECT_EQ(r.ship_nav[1].m.v_W_mps, Vec3(5.0, 0.1, 0.0));
  EXPECT_NEAR(r.ship_nav[1].m.heading_rad, kPi / 4, 1e-12);
  // The ship log's vehicle_attitude gives the deck's roll and pitch too: the fixture's quaternion
  // is ZYX (roll, pitch, yaw) = (0.01, 0, pi/4) rad.
  for (const auto& x : r.ship_nav) {
    EXPECT_NEAR(x.m.roll_rad, 0.01, 1e-12);
    EXPECT_NEAR(x.m.pitch_rad, 0.0, 1e-12);
  }
  // Touchdown: landed at 1.3 s on the UAV clock; the last valid target position (0.3, -0.4).
  ASSERT_TRUE(r.touchdown);
  EXPECT_NEAR(r.touchdown->t_s, 0.305, 1e-12);
  EXPECT_NEAR(r.touchdown->error_m, 0.5, 1e-12);
  EXPECT_NEAR(r.touchdown->p_D_m.norm(), 0.5, 1e-12);
}

TEST(ImportPx4, MissingTopicOrColumn) {
  Px4Options o;
  o.uav_prefix = (kData / "px4_nothing").string();
  ImportFrame frame;
  try {
    import_px4(o, frame);
    ADD_FAILURE();
  } catch (const CsvError& e) {
    EXPECT_NE(std::string(e.what()).find("vehicle_attitude"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("missing stream"), std::string::npos);
  }
  // Ship without a UTC link and no offset given: refused, not guessed.
  const fs::path dir = fs::temp_directory_path() / "ffibvs_px4_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const char* t : {"vehicle_local_position", "vehicle_attitude"})
    fs::copy_file(kData / (std::string("px4_uav_") + t + "_0.csv"), dir / (std::string("u_") + t + "_0.csv"));
  fs::copy_file(kData / "px4_ship_vehicle_attitude_0.csv", dir / "s_vehicle_attitude_0.csv");
  fs::copy_file(kData / "px4_ship_sensor_gps_0.csv", dir / "s_sensor_gps_0.csv");
  o.uav_prefix = (dir / "u").string();
  o.ship_prefix = (dir / "s").string();
  ImportFrame f2;
  EXPECT_THROW(import_px4(o, f2), InputError);
  o.ship_clock_offset_s = 7.0;
  ImportFrame f3;
  const Px4Import r = import_px4(o, f3);
  ASSERT_EQ(r.ship_nav.size(), 3u);
  EXPECT_NEAR(r.ship_nav[0].m.t_s, 0.005, 1e-12);
  fs::remove_all(dir);
}

TEST(ImportDetections, FramesAndBadInput) {
  ImportFrame frame;
  frame.t0_us = 995000;
  ImportStats st;
  const auto v = import_detections(kData / "detections_mc.csv", frame, 0.0, st);
  ASSERT_EQ(v.size(), 3u);
  EXPECT_NEAR(v[0].m.t_s, 0.055, 1e-12);
  EXPECT_NEAR(v[0].t_rx_s, 0.095, 1e-12);
  EXPECT_EQ(v[0].m.count, 2);
  EXPECT_EQ(v[0].m.detections[1].id, 12);
  EXPECT_EQ(v[0].m.detections[0].corners_px[0], Vec2(100.5, 200.25));
  EXPECT_EQ(v[1].m.count, 0);
  EXPECT_EQ(v[2].m.detections[0].corners_px[3], Vec2(101, 251));
  const auto bad = [&](const char* file, long line, const char* column) {
    ImportFrame f;
    ImportStats s;
    try {
      import_detections(kData / file, f, 0.0, s);
      ADD_FAILURE() << file;
    } catch (const CsvError& e) {
      EXPECT_EQ(e.line(), line) << e.what();
      EXPECT_EQ(e.column(), column) << e.what();
    }
  };
  bad("detections_mc_empty_cell.csv", 2, "v0_px");
  bad("detections_mc_backwards.csv", 3, "time_us");
  bad("detections_mc_truncated.csv", 3, "");
}

TEST(DatasetCsv, ImportedStreamsReadBack) {
  ImportFrame frame;
  Px4Options o;
  o.uav_prefix = (kData / "px4_uav").string();
  o.ship_prefix = (kData / "px4_ship").string();
  const Px4Import r = import_px4(o, frame);
  ImportStats st;
  const auto det = import_detections(kData / "detections_mc.csv", frame, 0.0, st);
  const fs::path dir = fs::temp_directory_path() / "ffibvs_import_roundtrip";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "uav_nav.csv") << uav_nav_csv(r.uav_nav);
  std::ofstream(dir / "ship_nav.csv") << ship_nav_csv(r.ship_nav, "px4");
  std::ofstream(dir / "detections.csv") << detections_csv(det);
  const Dataset d = read_dataset(dir);
  ASSERT_EQ(d.uav_nav.size(), r.uav_nav.size());
  ASSERT_EQ(d.camera.size(), det.size());
  EXPECT_EQ(d.uav_nav[3].m.attitude_rad.yaw, r.uav_nav[3].m.attitude_rad.yaw);  // exact round trip
  EXPECT_EQ(d.ship_nav[2].m.p_W_m, r.ship_nav[2].m.p_W_m);
  // The PX4 ship importer's deck attitude (vehicle_attitude) round-trips exactly through the
  // roll_rad / pitch_rad columns.
  ASSERT_EQ(d.ship_nav.size(), r.ship_nav.size());
  for (std::size_t i = 0; i < d.ship_nav.size(); ++i) {
    EXPECT_EQ(d.ship_nav[i].m.roll_rad, r.ship_nav[i].m.roll_rad);
    EXPECT_EQ(d.ship_nav[i].m.pitch_rad, r.ship_nav[i].m.pitch_rad);
  }
  EXPECT_EQ(d.camera[0].m.detections[1].corners_px[2], det[0].m.detections[1].corners_px[2]);
  fs::remove_all(dir);
  const ImportFrame back = [&] {
    fs::create_directories(dir);
    std::ofstream(dir / "import.json") << import_frame_json(frame);
    return read_import_frame(dir);
  }();
  EXPECT_EQ(*back.t0_us, *frame.t0_us);
  EXPECT_EQ(back.origin->lat_deg, frame.origin->lat_deg);
  fs::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// Native ULog (issue 19 item 7): `import px4` of a .ulg gives the dataset of ulog2csv + prefix.

namespace ulg {

using test::Payload;
using test::UlogWriter;

// PX4-like formats (float positions, int32 1e-7 deg GPS on the UAV, sensor_gps degrees on the ship).
void px4_formats(UlogWriter& w) {
  w.format("vehicle_local_position:uint64_t timestamp;uint64_t timestamp_sample;bool xy_valid;bool z_valid;"
           "bool v_xy_valid;bool v_z_valid;float x;float y;float z;float vx;float vy;float vz;double ref_lat;"
           "double ref_lon;float ref_alt;uint8_t[4] _padding0;");
  w.format("vehicle_attitude:uint64_t timestamp;uint64_t timestamp_sample;float[4] q;float[4] delta_q_reset;"
           "uint8_t quat_reset_counter;uint8_t[7] _padding0;");
  w.format("vehicle_gps_position:uint64_t timestamp;uint64_t time_utc_usec;int32_t lat;int32_t lon;int32_t alt;"
           "float vel_n_m_s;float vel_e_m_s;float vel_d_m_s;uint8_t fix_type;uint8_t[7] _padding0;");
  w.format("sensor_gps:uint64_t timestamp;uint64_t time_utc_usec;double latitude_deg;double longitude_deg;"
           "double altitude_msl_m;float vel_n_m_s;float vel_e_m_s;float vel_d_m_s;uint8_t fix_type;"
           "uint8_t[7] _padding0;");
  w.format("landing_target_pose:uint64_t timestamp;bool rel_pos_valid;float x_rel;float y_rel;uint8_t[7] _padding0;");
  w.format("vehicle_land_detected:uint64_t timestamp;bool landed;uint8_t[7] _padding0;");
}

Payload attitude(std::uint64_t t, double yaw) {
  Payload p;
  p.u64(t).u64(t - 2000);
  p.f32(static_cast<float>(std::cos(yaw / 2))).f32(0.0f).f32(0.0f).f32(static_cast<float>(std::sin(yaw / 2)));
  for (int i = 0; i < 4; ++i) p.f32(0.0f);
  return std::move(p.u8(0));
}

// The UAV: 4 s at 10 Hz from 1 s on its clock, a second GPS instance (ignored), a dropout, a
// logged string, a landing at 4.0 s, and a last message cut in half (a log ended by power loss).
std::string uav_log() {
  UlogWriter w(900000);
  w.flag_bits();
  px4_formats(w);
  w.info_string("sys_name", "PX4");
  w.add_logged(0, 0, "vehicle_local_position");
  w.add_logged(0, 1, "vehicle_attitude");
  w.add_logged(0, 2, "vehicle_gps_position");
  w.add_logged(1, 3, "vehicle_gps_position");
  w.add_logged(0, 4, "landing_target_pose");
  w.add_logged(0, 5, "vehicle_land_detected");
  w.logging('6', 950000, "logger started");
  for (int k = 0; k <= 40; ++k) {
    const std::uint64_t t = 1000000 + 100000ULL * static_cast<std::uint64_t>(k);
    const float x = 10.0f + 0.5f * static_cast<float>(k);
    w.data(1, attitude(t - 1000, 0.5 + 0.01 * k));
    w.data(0, Payload().u64(t).u64(t - 5000).u8(k != 7).u8(1).u8(1).u8(1).f32(x).f32(-5.0f).f32(-12.0f + 0.25f * k)
                  .f32(5.0f).f32(0.0f).f32(0.25f).f64(48.1173).f64(11.5166667).f32(545.4f));
    // UTC - clock varies by a few ms (the clock link is a median).
    const std::uint64_t utc = 1600000000000000ULL + t + static_cast<std::uint64_t>((k * 7) % 5) * 1000;
    w.data(2, Payload().u64(t + 300).u64(utc).i32(481173000 + 45 * k).i32(115166667).i32(545400).f32(5.0f).f32(0.0f)
                  .f32(0.0f).u8(3));
    w.data(3, Payload().u64(t + 400).u64(utc + 999).i32(0).i32(0).i32(0).f32(0).f32(0).f32(0).u8(1));
    w.data(4, Payload().u64(t + 500).u8(k > 5).f32(0.3f - 0.005f * k).f32(-0.4f));
    w.data(5, Payload().u64(t + 600).u8(k >= 30));
    if (k == 20) w.dropout(120);
    if (k == 10) w.sync();
  }
  const std::string cut = Payload().u64(5200000).u64(5195000).bytes();
  w.raw(Payload().u16(64).u8('D').u16(0).bytes() + cut);  // declared 64 bytes, 18 present
  return w.bytes();
}

// The ship: sensor_gps in degrees (its clock 7 s ahead of the UAV's), attitude for the heading.
std::string ship_log() {
  UlogWriter w(7000000);
  w.flag_bits();
  px4_formats(w);
  w.add_logged(0, 0, "sensor_gps");
  w.add_logged(0, 1, "vehicle_attitude");
  for (int k = 0; k <= 40; ++k) {
    const std::uint64_t t = 8000000 + 100000ULL * static_cast<std::uint64_t>(k);
    w.data(1, attitude(t - 3000, 0.25 + 0.002 * k));
    w.data(0, Payload().u64(t).u64(1600000000000000ULL + t - 7000000).f64(48.1173 + 4.5e-6 * k).f64(11.5166667 + 1e-6 * k)
                  .f64(545.4 + 0.01 * k).f32(5.0f).f32(0.1f).f32(0.0f).u8(k == 3 ? 1 : 3));
  }
  return w.bytes();
}

fs::path write(const fs::path& dir, const std::string& name, const std::string& bytes) {
  const fs::path p = dir / name;
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

// What ulog2csv writes for the .ulg (every topic: no -m), as ulog::Table::csv() gives it
// (tests/formats/ulog_test.cpp holds that to pyulog's own output byte for byte).
std::string ulog2csv(const fs::path& ulg, const fs::path& dir, const std::string& prefix) {
  const ulog::Log log = ulog::read_file(ulg);
  for (const auto& [key, table] : log.tables) std::ofstream(dir / (prefix + "_" + key + ".csv"), std::ios::binary) << table.csv();
  return (dir / prefix).string();
}

struct Out {
  std::string uav, ship, frame;
  Px4Import r;
};
Out import_both(const std::string& uav, const std::string& ship) {
  Px4Options o;
  o.uav_prefix = uav;
  o.ship_prefix = ship;
  o.link_latency_s = 0.05;
  ImportFrame frame;
  Out out;
  out.r = import_px4(o, frame);
  out.uav = uav_nav_csv(out.r.uav_nav);
  out.ship = ship_nav_csv(out.r.ship_nav, "px4");
  out.frame = import_frame_json(frame);
  return out;
}

}  // namespace ulg

TEST(ImportPx4, UlogGivesTheDatasetOfUlog2csvByteForByte) {
  const fs::path dir = fs::temp_directory_path() / "ffibvs_import_ulog_test";
  fs::remove_all(dir);
  fs::create_directories(dir / "csv");
  const fs::path uav = ulg::write(dir, "uav.ulg", ulg::uav_log()), ship = ulg::write(dir, "ship.ulg", ulg::ship_log());
  ASSERT_TRUE(is_ulog_file(uav.string()));
  EXPECT_FALSE(is_ulog_file((dir / "csv" / "uav").string()));
  const ulg::Out a = ulg::import_both(ulg::ulog2csv(uav, dir / "csv", "uav"), ulg::ulog2csv(ship, dir / "csv", "ship"));
  const ulg::Out b = ulg::import_both(uav.string(), ship.string());
  // The log is what the test means it to be: rows, an invalid row, the second GPS instance.
  ASSERT_EQ(a.r.uav_nav.size(), 40u);
  EXPECT_EQ(a.r.uav_stats.invalid_rows, 1);
  ASSERT_EQ(a.r.ship_nav.size(), 40u);  // one row without a 3D fix
  ASSERT_TRUE(a.r.touchdown && a.r.touchdown->touchdown);
  EXPECT_NEAR(a.r.touchdown->t_s, 3.005 + 0.0006, 1e-9);  // landed row at 4.0006 s, t0 = 0.995 s
  // Byte for byte.
  EXPECT_EQ(b.uav, a.uav);
  EXPECT_EQ(b.ship, a.ship);
  EXPECT_EQ(b.frame, a.frame);
  ASSERT_TRUE(b.r.touchdown);
  EXPECT_EQ(b.r.touchdown->t_s, a.r.touchdown->t_s);
  EXPECT_EQ(b.r.touchdown->error_m, a.r.touchdown->error_m);
  EXPECT_EQ(b.r.touchdown->p_D_m, a.r.touchdown->p_D_m);
  EXPECT_EQ(b.r.uav_stats.invalid_rows, a.r.uav_stats.invalid_rows);
  // The ULog path states what the reader read past: the cut last message and the dropout.
  std::string notes;
  for (const auto& n : b.r.uav_stats.notes) notes += n + "\n";
  EXPECT_NE(notes.find("cut off"), std::string::npos) << notes;
  EXPECT_NE(notes.find("1 logging dropouts, 120 ms"), std::string::npos) << notes;
  // No temporary file is left, and none is named: an error names the .ulg and its table.
  for (const auto& e : fs::directory_iterator(fs::temp_directory_path()))
    EXPECT_EQ(e.path().filename().string().rfind("ffibvs_ulog_", 0), std::string::npos) << e.path();
  test::UlogWriter w(0);
  w.flag_bits();
  ulg::px4_formats(w);
  w.add_logged(0, 0, "vehicle_local_position");
  w.data(0, test::Payload().u64(1000).u64(900).u8(1).u8(1).u8(1).u8(1).f32(1).f32(2).f32(3).f32(0).f32(0).f32(0)
                .f64(48.1).f64(11.5).f32(500));
  const fs::path bad = ulg::write(dir, "no_attitude.ulg", w.bytes());
  try {
    ulg::import_both(bad.string(), ship.string());
    ADD_FAILURE() << "no error";
  } catch (const CsvError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(bad.string() + ": table vehicle_attitude_0.csv"), std::string::npos) << what;
    EXPECT_EQ(what.find("ffibvs_ulog_"), std::string::npos) << what;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ffibvs::io
