// NMEA import rules of issue 19 (items 1-6): epoch assembly of untimed sentences, headings and
// altitudes that are not available, streams that do not belong to the dataset, the PX4 clock
// link, diagnostics. Every fixture is written here from a known ship motion (the ground truth).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "formats/csv_reader.hpp"
#include "formats/importers.hpp"
#include "input_error.hpp"

namespace ffibvs::io {
namespace {

namespace fs = std::filesystem;
using test::input_error;
const fs::path kData = fs::path(FFIBVS_SOURCE_DIR) / "tests" / "data" / "import";
constexpr double kDegRad = kPi / 180.0;

// "$body*hh\n" with the NMEA checksum.
std::string sentence(const std::string& body) {
  unsigned x = 0;
  for (char c : body) x ^= static_cast<unsigned char>(c);
  char buf[8];
  std::snprintf(buf, sizeof buf, "*%02X", x);
  return "$" + body + buf + "\n";
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// (d)ddmm.mmmmmm,H
std::string angle(double deg, int deg_digits, char pos, char neg) {
  const double a = std::abs(deg);
  const double d = std::floor(a), m = (a - d) * 60.0;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%0*d%09.6f,%c", deg_digits, static_cast<int>(d), m, deg >= 0 ? pos : neg);
  return buf;
}

// The ship's truth at epoch k: 5 Hz from 12:00:00.0 UTC on 2026-12-22, accelerating and turning,
// so that one epoch of offset changes the velocity by 0.25 m/s and the course by 3 deg.
struct Truth {
  double sod, lat_deg, lon_deg, alt_m, speed_mps, course_deg, heading_deg;
};
std::vector<Truth> ship_truth(int n, double heading_minus_course_deg = 5.0, double course0_deg = 30.0) {
  std::vector<Truth> v;
  double lat = 54.1, lon = 10.2;
  for (int k = 0; k < n; ++k) {
    Truth t;
    t.sod = 12 * 3600 + 0.2 * k;
    t.speed_mps = 1.5 + 0.25 * k;
    t.course_deg = course0_deg + 3.0 * k;
    t.heading_deg = t.course_deg + heading_minus_course_deg;
    t.alt_m = 12.0 + 0.1 * k;
    t.lat_deg = lat, t.lon_deg = lon;
    v.push_back(t);
    lat += t.speed_mps * 0.2 * std::cos(t.course_deg * kDegRad) / 111200.0;
    lon += t.speed_mps * 0.2 * std::sin(t.course_deg * kDegRad) / (111200.0 * std::cos(lat * kDegRad));
  }
  return v;
}

std::string hhmmss(double sod) {
  const int h = static_cast<int>(sod / 3600), m = static_cast<int>((sod - h * 3600) / 60);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02d%02d%05.2f", h, m, sod - h * 3600 - m * 60);
  return buf;
}
double wrap360(double d) { return std::fmod(std::fmod(d, 360.0) + 360.0, 360.0); }
std::string gga(const Truth& t) {
  return sentence("GPGGA," + hhmmss(t.sod) + "," + angle(t.lat_deg, 2, 'N', 'S') + "," + angle(t.lon_deg, 3, 'E', 'W') +
                  ",1,12,0.8," + fmt("%.2f", t.alt_m) + ",M,40.1,M,,");
}
std::string rmc(const Truth& t) {
  return sentence("GPRMC," + hhmmss(t.sod) + ",A," + angle(t.lat_deg, 2, 'N', 'S') + "," + angle(t.lon_deg, 3, 'E', 'W') +
                  "," + fmt("%.3f", t.speed_mps * 3600.0 / 1852.0) + "," + fmt("%.2f", wrap360(t.course_deg)) +
                  ",221226,,");
}
std::string vtg(const Truth& t) {
  return sentence("GPVTG," + fmt("%.2f", wrap360(t.course_deg)) + ",T,,M," + fmt("%.3f", t.speed_mps * 3600.0 / 1852.0) +
                  ",N," + fmt("%.3f", t.speed_mps * 3.6) + ",K");
}
std::string hdt(const Truth& t) { return sentence("HEHDT," + fmt("%.2f", wrap360(t.heading_deg)) + ",T"); }

enum class Style { TimedFirst, UntimedFirst };  // GGA,RMC,VTG,HDT or VTG,HDT,GGA,RMC
std::string receiver_log(const std::vector<Truth>& truth, Style style) {
  std::string s;
  for (const Truth& t : truth)
    s += style == Style::TimedFirst ? gga(t) + rmc(t) + vtg(t) + hdt(t) : vtg(t) + hdt(t) + gga(t) + rmc(t);
  return s;
}

std::vector<stack::Received<stack::ShipNavSample>> run(const std::string& text, ImportFrame& frame,
                                                       const NmeaOptions& o, ImportStats& st) {
  std::istringstream in(text);
  return import_nmea(in, frame, o, st);
}

bool has_note(const ImportStats& st, const std::string& part) {
  for (const std::string& n : st.notes)
    if (n.find(part) != std::string::npos) return true;
  return false;
}

// Item 1: both receiver styles under way; each sample's velocity and heading are its own epoch's.
TEST(ImportNmea, UntimedSentencesJoinTheirEpochInBothReceiverStyles) {
  const auto truth = ship_truth(20);
  for (const Style style : {Style::TimedFirst, Style::UntimedFirst}) {
    SCOPED_TRACE(style == Style::TimedFirst ? "GGA,RMC,VTG,HDT" : "VTG,HDT,GGA,RMC");
    ImportFrame frame;
    ImportStats st;
    const auto v = run(receiver_log(truth, style), frame, NmeaOptions{}, st);
    ASSERT_EQ(v.size(), truth.size());
    EXPECT_EQ(st.unjoined, 0);
    for (std::size_t k = 0; k < v.size(); ++k) {
      const double c = truth[k].course_deg * kDegRad, sp = truth[k].speed_mps;
      EXPECT_NEAR(v[k].m.v_W_mps.x(), sp * std::cos(c), 2e-3) << k;
      EXPECT_NEAR(v[k].m.v_W_mps.y(), sp * std::sin(c), 2e-3) << k;
      EXPECT_NEAR(std::remainder(v[k].m.heading_rad - truth[k].heading_deg * kDegRad, 2 * kPi), 0.0, 1e-4) << k;
    }
    const std::string join = style == Style::TimedFirst ? "previous" : "next";
    EXPECT_TRUE(has_note(st, "join the " + join + " epoch: inferred (19 of 19")) << st.notes.front();
    EXPECT_TRUE(has_note(st, style == Style::TimedFirst ? "receiver cycle: GGA,RMC,VTG,HDT"
                                                        : "receiver cycle: VTG,HDT,GGA,RMC"));
  }
}

// Item 1: the override is obeyed, and the wrong join really is one epoch (0.25 m/s, 3 deg) off.
TEST(ImportNmea, UntimedJoinOverride) {
  const auto truth = ship_truth(20);
  NmeaOptions o;
  o.untimed_joins = UntimedJoin::Previous;
  ImportFrame frame;
  ImportStats st;
  const auto v = run(receiver_log(truth, Style::UntimedFirst), frame, o, st);
  ASSERT_EQ(v.size(), truth.size());
  EXPECT_EQ(st.unjoined, 2);  // the file's first VTG and HDT: no epoch before them
  // Epoch k takes the VTG of epoch k + 1; the last one has only its RMC, and no heading.
  for (std::size_t k = 0; k < v.size(); ++k)
    EXPECT_NEAR(v[k].m.v_W_mps.norm(), truth[std::min(k + 1, truth.size() - 1)].speed_mps, 2e-3) << k;
  EXPECT_TRUE(std::isnan(v.back().m.heading_rad));
  EXPECT_TRUE(has_note(st, "join the previous epoch (--untimed-joins)"));
  // Not under way, the file does not tell: previous, and the summary says it is assumed.
  auto still = truth;
  for (auto& t : still) t.speed_mps = 0.0;
  ImportFrame f2;
  ImportStats s2;
  run(receiver_log(still, Style::UntimedFirst), f2, NmeaOptions{}, s2);
  EXPECT_TRUE(has_note(s2, "join the previous epoch: assumed")) << s2.notes.front();
}

// Item 2: an empty HDT stays not available (counted), the course only on request; the offset
// applies to measured headings and wraps; a persistent heading/course disagreement is stated.
TEST(ImportNmea, EmptyHeadingStaysNotAvailable) {
  const auto truth = ship_truth(12, 5.0, 170.0);
  std::string text;
  for (std::size_t k = 0; k < truth.size(); ++k)
    text += gga(truth[k]) + rmc(truth[k]) + vtg(truth[k]) + (k == 3 || k == 4 ? sentence("HEHDT,,T") : hdt(truth[k]));
  ImportFrame frame;
  ImportStats st;
  const auto v = run(text, frame, NmeaOptions{}, st);
  ASSERT_EQ(v.size(), truth.size());
  EXPECT_TRUE(std::isnan(v[3].m.heading_rad));
  EXPECT_TRUE(std::isnan(v[4].m.heading_rad));
  EXPECT_EQ(st.empty_heading, 2);
  EXPECT_EQ(st.no_heading, 2);
  EXPECT_EQ(st.heading_from_course, 0);
  EXPECT_FALSE(has_note(st, "WARNING"));
  EXPECT_TRUE(has_note(st, "heading - course over 10 epochs under way (>= 1 m/s): median 5 deg"));
  // The CSV cell is empty, not "nan" and not the course.
  const std::string csv = ship_nav_csv(v, "nmea");
  std::istringstream lines(csv);
  std::string l;
  for (int i = 0; i < 5; ++i) std::getline(lines, l);  // header + samples 0..3
  // (heading_rad empty before the source; roll_rad, pitch_rad empty after it: NMEA has no INS attitude)
  EXPECT_EQ(l.substr(l.size() - 8), ",,nmea,,") << l;
  // Explicit fallback: the course.
  NmeaOptions o;
  o.heading_from_course = true;
  o.heading_offset_deg = 10.0;
  ImportFrame f2;
  ImportStats s2;
  const auto w = run(text, f2, o, s2);
  EXPECT_NEAR(w[3].m.heading_rad, wrap_pi(truth[3].course_deg * kDegRad), 1e-9);
  EXPECT_EQ(s2.heading_from_course, 2);
  EXPECT_EQ(s2.no_heading, 0);
  // Offset: 170 + 5 + 10 = 185 deg -> -175 deg.
  EXPECT_NEAR(w[0].m.heading_rad, -175.0 * kDegRad, 1e-9);
  // 45 deg between heading and course: warned.
  o.heading_offset_deg = 40.0;
  ImportFrame f3;
  ImportStats s3;
  run(text, f3, o, s3);
  EXPECT_TRUE(has_note(s3, "WARNING: heading - course")) << s3.notes.back();
}

// Item 2: THS (true, mode V = not valid) and HDG (magnetic + deviation + variation; without a
// variation not available); an untimed sentence inside an epoch joins it whatever the rule.
TEST(ImportNmea, ThsHdgAndSentencesInsideAnEpoch) {
  const auto truth = ship_truth(4);
  const std::string text = gga(truth[0]) + sentence("HETHS,45.50,A") + rmc(truth[0]) +   //
                           gga(truth[1]) + sentence("HETHS,45.50,V") + rmc(truth[1]) +   //
                           gga(truth[2]) + sentence("HCHDG,98.3,1.0,E,12.6,W") + rmc(truth[2]) +  //
                           gga(truth[3]) + sentence("HCHDG,98.3,,,,") + rmc(truth[3]);
  for (const UntimedJoin j : {UntimedJoin::Previous, UntimedJoin::Next}) {
    NmeaOptions o;
    o.untimed_joins = j;
    ImportFrame frame;
    ImportStats st;
    const auto v = run(text, frame, o, st);
    ASSERT_EQ(v.size(), 4u);
    EXPECT_NEAR(v[0].m.heading_rad, 45.5 * kDegRad, 1e-12);
    EXPECT_TRUE(std::isnan(v[1].m.heading_rad));
    EXPECT_NEAR(v[2].m.heading_rad, (98.3 + 1.0 - 12.6) * kDegRad, 1e-12);
    EXPECT_TRUE(std::isnan(v[3].m.heading_rad));
    EXPECT_EQ(st.empty_heading, 2);
    EXPECT_EQ(st.unjoined, 0);
    EXPECT_EQ(st.malformed, 0);
  }
}

// Item 3: an RMC-only epoch has no altitude (empty d_m), and the origin is the first GGA's.
TEST(ImportNmea, MissingAltitudeIsEmptyAndOriginComesFromGga) {
  const auto truth = ship_truth(4);
  const std::string text = rmc(truth[0]) + vtg(truth[0]) + gga(truth[1]) + rmc(truth[1]) + rmc(truth[2]) +
                           gga(truth[3]) + rmc(truth[3]);
  ImportFrame frame;
  ImportStats st;
  const auto v = run(text, frame, NmeaOptions{}, st);
  ASSERT_EQ(v.size(), 4u);
  ASSERT_TRUE(frame.origin);
  EXPECT_NEAR(frame.origin->alt_m, truth[1].alt_m, 1e-9);
  EXPECT_EQ(frame.origin_from, "nmea");
  EXPECT_NEAR(v[1].m.p_W_m.norm(), 0.0, 1e-6);
  EXPECT_TRUE(std::isnan(v[0].m.p_W_m.z()));
  EXPECT_TRUE(std::isnan(v[2].m.p_W_m.z()));
  EXPECT_NEAR(v[3].m.p_W_m.z(), -0.2, 2e-3);
  EXPECT_TRUE(std::isfinite(v[0].m.p_W_m.x()) && std::isfinite(v[2].m.p_W_m.y()));
  EXPECT_NEAR(v[2].m.p_W_m.head<2>().norm(), truth[1].speed_mps * 0.2, 0.05);  // one step from the origin
  EXPECT_EQ(st.no_altitude, 2);
  const std::string csv = ship_nav_csv(v, "nmea");
  EXPECT_EQ(csv.find("nan"), std::string::npos);
  // Only RMC and no origin: refused, never altitude 0.
  ImportFrame f2;
  ImportStats s2;
  EXPECT_NE(input_error([&] { run(rmc(truth[0]) + rmc(truth[1]), f2, NmeaOptions{}, s2); }).find("altitude"),
            std::string::npos);
  EXPECT_FALSE(f2.origin);
}

// Item 4: a log from elsewhere or from another time is refused; the thresholds are options.
TEST(ImportNmea, MismatchedLogsRefused) {
  const auto truth = ship_truth(5);
  const std::string text = receiver_log(truth, Style::TimedFirst);
  ImportFrame frame;
  frame.origin = Geodetic{54.1, 10.2 + 0.3, 0.0};  // ~20 km east
  ImportStats st;
  EXPECT_EQ(run(text, frame, NmeaOptions{}, st).size(), 5u);
  frame.origin = Geodetic{45.0, 2.0, 0.0};  // ~1000 km away
  const std::string far = input_error([&] { run(text, frame, NmeaOptions{}, st); });
  EXPECT_NE(far.find("no position within 50 km of the dataset origin"), std::string::npos) << far;
  NmeaOptions wide;
  wide.fit.max_distance_km = 2000.0;
  EXPECT_EQ(run(text, frame, wide, st).size(), 5u);
  // On the dataset clock (UTC link): the dataset's streams span [0, 100] s.
  const long long day = 20444;  // 2025-12-22; the log is 2026-12-22 = day 20809 since 1970
  const long long utc_log_us = (20809LL * 86400 + 12 * 3600) * 1'000'000;
  ImportFrame on;
  on.origin = Geodetic{54.1, 10.2, 0.0};
  on.t0_us = 1'000'000;
  on.utc_minus_clock_us = utc_log_us - 51'000'000;  // the log starts at t = 50 s
  NmeaOptions o;
  o.fit.existing = TimeSpan{0.0, 100.0, "uav_nav.csv"};
  const auto v = run(text, on, o, st);
  EXPECT_NEAR(v.front().m.t_s, 50.0, 1e-6);
  ImportFrame late = on;
  late.utc_minus_clock_us = (day * 86400 + 12 * 3600) * 1'000'000LL - 51'000'000;  // 365 days apart
  const std::string apart = input_error([&] { run(text, late, o, st); });
  EXPECT_NE(apart.find("from the dataset's streams (uav_nav.csv"), std::string::npos) << apart;
  // Dates needed with a UTC link; a clock needed to join streams.
  std::string undated;
  for (const auto& t : truth) undated += gga(t) + vtg(t);
  EXPECT_NE(input_error([&] { run(undated, on, NmeaOptions{}, st); }).find("no RMC date"), std::string::npos);
  ImportFrame no_link;
  EXPECT_NE(input_error([&] { run(text, no_link, o, st); }).find("no UTC link"), std::string::npos);
}

// Item 4: the dataset's existing span, and --force forgetting exactly what an import set.
TEST(ImportFrame, SpanAndForget) {
  const fs::path dir = fs::temp_directory_path() / "ffibvs_nmea_span";
  fs::remove_all(dir);
  fs::create_directories(dir);
  EXPECT_FALSE(dataset_time_span(dir, {}));
  std::vector<stack::Received<stack::UavNavSample>> u(3);
  u[0].m.t_s = 2.0, u[1].m.t_s = 3.0, u[2].m.t_s = 7.5;
  std::ofstream(dir / "uav_nav.csv") << uav_nav_csv(u);
  const auto span = dataset_time_span(dir, {"ship_nav.csv"});
  ASSERT_TRUE(span);
  EXPECT_EQ(span->first_s, 2.0);
  EXPECT_EQ(span->last_s, 7.5);
  EXPECT_EQ(span->files, "uav_nav.csv");
  EXPECT_FALSE(dataset_time_span(dir, {"uav_nav.csv"}));
  ImportFrame f;
  f.origin = Geodetic{1, 2, 3};
  f.origin_from = "nmea";
  f.t0_us = 5;
  f.t0_from = "px4";
  std::ofstream(dir / "import.json") << import_frame_json(f);
  ImportFrame back = read_import_frame(dir);
  EXPECT_EQ(back.origin_from, "nmea");
  EXPECT_EQ(back.t0_from, "px4");
  forget_import(back, "nmea");
  EXPECT_FALSE(back.origin);
  EXPECT_TRUE(back.t0_us);
  fs::remove_all(dir);
}

// Item 4: PX4 positions are relative to their own reference; another origin would mix frames.
TEST(ImportPx4, OriginOfAnotherImportRefused) {
  Px4Options o;
  o.uav_prefix = (kData / "px4_uav").string();
  ImportFrame frame;
  frame.origin = Geodetic{48.2, 11.5166667, 545.4};
  frame.origin_from = "nmea";
  const std::string e = input_error([&] { import_px4(o, frame); });
  EXPECT_NE(e.find("mix two frames"), std::string::npos) << e;
  EXPECT_NE(e.find("import nmea"), std::string::npos) << e;
  ImportFrame same;
  same.origin = Geodetic{48.1173, 11.5166667, 545.4};
  EXPECT_EQ(import_px4(o, same).uav_nav.size(), 4u);
}

// Item 4: a ship Pixhawk log from elsewhere (1 deg = 111 km north) is refused.
TEST(ImportPx4, ShipFarAwayRefused) {
  const fs::path dir = fs::temp_directory_path() / "ffibvs_px4_far";
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const char* t : {"vehicle_local_position", "vehicle_attitude", "vehicle_gps_position"})
    fs::copy_file(kData / (std::string("px4_uav_") + t + "_0.csv"), dir / (std::string("u_") + t + "_0.csv"));
  fs::copy_file(kData / "px4_ship_vehicle_attitude_0.csv", dir / "s_vehicle_attitude_0.csv");
  {
    std::ifstream in(kData / "px4_ship_sensor_gps_0.csv");
    std::ofstream out(dir / "s_sensor_gps_0.csv");
    std::string l;
    while (std::getline(in, l)) {
      if (const auto k = l.find(",48.11"); k != std::string::npos) l.replace(k, 3, ",49");
      out << l << "\n";
    }
  }
  Px4Options o;
  o.uav_prefix = (dir / "u").string();
  o.ship_prefix = (dir / "s").string();
  ImportFrame frame;
  const std::string e = input_error([&] { import_px4(o, frame); });
  EXPECT_NE(e.find("no ship position within 50 km of the dataset origin (nearest 111."), std::string::npos) << e;
  o.fit.max_distance_km = 200.0;
  ImportFrame f2;
  EXPECT_EQ(import_px4(o, f2).ship_nav.size(), 3u);
  fs::remove_all(dir);
}

// Item 5: the clock link is the median over all rows, with its spread; the first row's offset
// (67 ms off here) does not decide it.
TEST(ClockLink, MedianAndSpreadOverAllRows) {
  std::vector<std::pair<long long, long long>> rows;
  const long long base = 1'600'000'000'000'000LL;
  for (int i = 0; i < 101; ++i) {
    const long long t = 1'000'000 + 200'000LL * i;
    static constexpr long long kJitter_us[5] = {0, -5000, -2000, 2000, 5000};  // symmetric, period 5
    const long long jitter = kJitter_us[i % 5];
    rows.emplace_back(t, t + base + (i == 0 ? 67'000 : jitter));
  }
  rows.emplace_back(30'000'000, 0);  // no UTC: ignored
  const auto c = fit_clock_link(rows);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->rows, 101);
  EXPECT_EQ(c->median_us, base);
  EXPECT_EQ(c->p5_us, base - 5000);
  EXPECT_EQ(c->p95_us, base + 5000);
  EXPECT_EQ(c->mad_us, 2000);
  EXPECT_NEAR(c->drift_ppm, 0.0, 1e-9);
  EXPECT_NE(describe(*c).find("p5-p95 -5 .. 5 ms"), std::string::npos) << describe(*c);
  // A drifting clock: 20 ppm.
  std::vector<std::pair<long long, long long>> drift;
  for (int i = 0; i < 100; ++i) {
    const long long t = 200'000LL * i;
    drift.emplace_back(t, t + base + t / 50'000);  // +20 us per second
  }
  EXPECT_NEAR(fit_clock_link(drift)->drift_ppm, 20.0, 0.1);
  EXPECT_FALSE(fit_clock_link({{1, 0}}));
  // The PX4 import uses it: the fixture's first GPS row 67 ms late does not move the link.
  const fs::path dir = fs::temp_directory_path() / "ffibvs_px4_clock";
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const char* t : {"vehicle_local_position", "vehicle_attitude"})
    fs::copy_file(kData / (std::string("px4_uav_") + t + "_0.csv"), dir / (std::string("u_") + t + "_0.csv"));
  {
    std::ifstream in(kData / "px4_uav_vehicle_gps_position_0.csv");
    std::ofstream out(dir / "u_vehicle_gps_position_0.csv");
    std::string l;
    for (int n = 0; std::getline(in, l); ++n) {
      if (n == 1) l.replace(l.find(",1600000001000000,"), 18, ",1600000001067000,");
      out << l << "\n";
    }
  }
  Px4Options o;
  o.uav_prefix = (dir / "u").string();
  ImportFrame frame;
  const Px4Import r = import_px4(o, frame);
  fs::remove_all(dir);
  ASSERT_TRUE(r.uav_clock);
  EXPECT_EQ(r.uav_clock->rows, 3);
  EXPECT_EQ(*frame.utc_minus_clock_us, 1600000000000000LL);
  EXPECT_EQ(r.uav_clock->p95_us - r.uav_clock->median_us, 67000);
  EXPECT_EQ(frame.utc_from, "px4");
  ASSERT_FALSE(r.uav_stats.notes.empty());
  EXPECT_NE(r.uav_stats.notes.front().find("UTC - clock: median"), std::string::npos);
}

// Item 6: the first bad lines with file:line and why; a file that is not NMEA says so.
TEST(ImportNmea, BadLinesListedAndNotNmeaNamed) {
  std::ifstream in(kData / "ship.nmea");
  ImportFrame frame;
  ImportStats st;
  NmeaOptions o;
  o.source = "ship.nmea";
  import_nmea(in, frame, o, st);
  ASSERT_EQ(st.bad_lines.size(), 4u);
  EXPECT_EQ(st.bad_lines[0].rfind("ship.nmea:10: bad checksum: *00 given, *", 0), 0u) << st.bad_lines[0];
  EXPECT_EQ(st.bad_lines[1].rfind("ship.nmea:11: partial: no '*hh' checksum", 0), 0u) << st.bad_lines[1];
  EXPECT_EQ(st.bad_lines[2], "ship.nmea:12: GGA: field 2 (latitude) '48xx.0580': not a number");
  EXPECT_EQ(st.bad_lines[3], "ship.nmea:13: GGA: field 10 (altitude unit) 'F': unit or flag other than 'M'");
  // At most kMaxBadLines listed.
  std::string many;
  for (int i = 0; i < 8; ++i) many += "$GPGGA,1*00\n";
  many += gga(ship_truth(1)[0]) + rmc(ship_truth(1)[0]);
  ImportFrame f2;
  ImportStats s2;
  run(many, f2, o, s2);
  EXPECT_EQ(s2.bad_lines.size(), kMaxBadLines);
  EXPECT_EQ(s2.bad_checksum, 8);
  // Not NMEA at all.
  ImportFrame f3;
  ImportStats s3;
  const std::string e = input_error([&] { run("t_s,n_m\n0,1\n", f3, o, s3); });
  EXPECT_NE(e.find("ship.nmea: no NMEA sentences found"), std::string::npos) << e;
  // NMEA without a usable epoch.
  const std::string e2 = input_error([&] { run(sentence("GPGGA,120000.00,,,,,0,00,,,M,,M,,"), f3, o, s3); });
  EXPECT_NE(e2.find("no usable epoch"), std::string::npos) << e2;
}

}  // namespace
}  // namespace ffibvs::io
