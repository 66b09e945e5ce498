#include "formats/importers.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <system_error>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/plausible.hpp"
#include "formats/csv_reader.hpp"
#include "formats/log_format.hpp"
#include "formats/ulog.hpp"

namespace ffibvs::io {

namespace fs = std::filesystem;

namespace {
constexpr double kDeg = kPi / 180.0;
}  // namespace

// ---------------------------------------------------------------------------------------------
// Microsecond clock arithmetic on values read from files: a result outside long long is bad input
// (InputError naming the file and line), never a wrap-around (signed overflow is undefined behaviour).

namespace {
std::string at(const std::string& file, long line) { return line > 0 ? file + ":" + std::to_string(line) : file; }
long long sub_us(long long a, long long b, const std::string& file, long line = 0) {
  long long d = 0;
  if (__builtin_sub_overflow(a, b, &d))
    throw InputError(at(file, line) + ": timestamps out of range (" + std::to_string(a) + " - " + std::to_string(b) +
                     " us overflows)");
  return d;
}
long long add_us(long long a, long long b, const std::string& file) {
  long long d = 0;
  if (__builtin_add_overflow(a, b, &d))
    throw InputError(file + ": timestamps out of range (" + std::to_string(a) + " + " + std::to_string(b) +
                     " us overflows)");
  return d;
}
/// "" for a position on Earth, else what is wrong: latitude outside [-90, 90] deg, longitude outside
/// [-180, 180] deg, an altitude beyond plausible::kDown_m, or a non-finite value.
std::string geodetic_problem(const Geodetic& g) {
  if (!(std::abs(g.lat_deg) <= 90.0)) return "latitude " + check::fmt(g.lat_deg) + " deg outside [-90, 90]";
  if (!(std::abs(g.lon_deg) <= 180.0)) return "longitude " + check::fmt(g.lon_deg) + " deg outside [-180, 180]";
  if (const std::string w = plausible::why_not(g.alt_m, plausible::kDown_m, "m"); !w.empty()) return "altitude " + w;
  return {};
}
/// A time [s] relative to the import's clock origin within plausible::kTime_s, else "" -> reason.
std::string time_problem(double t_s) {
  const std::string w = plausible::why_not(t_s, plausible::kTime_s, "s");
  return w.empty() ? w : "time " + w + " (a timestamp far from the log's first one)";
}
/// A JSON integer that fits long long (get<long long>() of a float or of a larger unsigned
/// would be undefined behaviour or a silent wrap).
long long json_integer(const nlohmann::json& v, const char* key) {
  if (!v.is_number_integer() || (v.is_number_unsigned() && v.get<unsigned long long>() > 9223372036854775807ULL))
    throw std::invalid_argument(std::string("'") + key + "' is not an integer within 64 bits");
  return v.get<long long>();
}
}  // namespace

// ---------------------------------------------------------------------------------------------
// import.json

ImportFrame read_import_frame(const fs::path& dir) {
  ImportFrame f;
  const fs::path p = dir / "import.json";
  if (!fs::exists(p)) return f;
  std::ifstream in(p);
  nlohmann::json j;
  try {
    in >> j;
    if (j.contains("origin")) {
      const auto& o = j["origin"];
      f.origin = Geodetic{o.at("lat_deg").get<double>(), o.at("lon_deg").get<double>(), o.at("alt_m").get<double>()};
      if (const std::string w = geodetic_problem(*f.origin); !w.empty()) throw std::invalid_argument("origin: " + w);
    }
    if (j.contains("t0_us")) f.t0_us = json_integer(j["t0_us"], "t0_us");
    if (j.contains("utc_minus_clock_us")) f.utc_minus_clock_us = json_integer(j["utc_minus_clock_us"], "utc_minus_clock_us");
    if (j.contains("set_by")) {
      const auto& b = j["set_by"];
      f.origin_from = b.value("origin", "");
      f.t0_from = b.value("t0_us", "");
      f.utc_from = b.value("utc_minus_clock_us", "");
    }
  } catch (const std::exception& e) {
    throw InputError(p.string() + ": invalid: " + e.what());
  }
  return f;
}

std::string import_frame_json(const ImportFrame& f) {
  nlohmann::json j = nlohmann::json::object();
  if (f.origin) j["origin"] = {{"lat_deg", f.origin->lat_deg}, {"lon_deg", f.origin->lon_deg}, {"alt_m", f.origin->alt_m}};
  if (f.t0_us) j["t0_us"] = *f.t0_us;
  if (f.utc_minus_clock_us) j["utc_minus_clock_us"] = *f.utc_minus_clock_us;
  nlohmann::json by = nlohmann::json::object();
  if (f.origin && !f.origin_from.empty()) by["origin"] = f.origin_from;
  if (f.t0_us && !f.t0_from.empty()) by["t0_us"] = f.t0_from;
  if (f.utc_minus_clock_us && !f.utc_from.empty()) by["utc_minus_clock_us"] = f.utc_from;
  if (!by.empty()) j["set_by"] = by;
  j["frame"] = "W: local NED tangent plane at origin (WGS-84); t = 0 at t0_us on the UAV clock";
  return j.dump(2) + "\n";
}

void forget_import(ImportFrame& f, const std::string& kind) {
  if (f.origin_from == kind) f.origin.reset(), f.origin_from.clear();
  if (f.t0_from == kind) f.t0_us.reset(), f.t0_from.clear();
  if (f.utc_from == kind) f.utc_minus_clock_us.reset(), f.utc_from.clear();
}

std::optional<TimeSpan> dataset_time_span(const fs::path& dir, const std::vector<std::string>& skip) {
  std::optional<TimeSpan> span;
  for (const std::string_view name : {logfmt::kShipNavFile, logfmt::kUavNavFile, logfmt::kDetectionsFile}) {
    const std::string n(name);
    if (std::find(skip.begin(), skip.end(), n) != skip.end() || !fs::exists(dir / n)) continue;
    static constexpr std::array<std::string_view, 1> cols{"t_s"};
    CsvReader<1> r(dir / n, cols, true);
    while (r.next_row()) {
      const double t = r.number(0);
      if (!span) span = TimeSpan{t, t, n};
      else if (span->files.find(n) == std::string::npos) span->files += "," + n;
      span->first_s = std::min(span->first_s, t);
      span->last_s = std::max(span->last_s, t);
    }
  }
  return span;
}

// ---------------------------------------------------------------------------------------------
// NMEA

namespace {

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

struct Malformed {  // a field that does not parse: the sentence is skipped
  std::string why;
};

std::string quoted(const std::vector<std::string>& f, std::size_t i) {
  return i < f.size() ? "'" + f[i] + "'" : "missing";
}
[[noreturn]] void bad_field(const std::vector<std::string>& f, std::size_t i, const char* name, const char* what) {
  throw Malformed{"field " + std::to_string(i + 1) + " (" + name + ") " + quoted(f, i) + ": " + what};
}

double field_number(const std::vector<std::string>& f, std::size_t i, const char* name) {
  if (i >= f.size()) bad_field(f, i, name, "sentence too short");
  const auto v = parse_double(f[i]);
  if (!v || !std::isfinite(*v)) bad_field(f, i, name, "not a number");
  return *v;
}

bool field_empty(const std::vector<std::string>& f, std::size_t i) { return i >= f.size() || f[i].empty(); }

void field_is(const std::vector<std::string>& f, std::size_t i, const char* name, const char* want) {
  if (i >= f.size() || f[i] != want)
    bad_field(f, i, name, (std::string("unit or flag other than '") + want + "'").c_str());
}

// hhmmss(.sss) -> seconds of day.
double field_time(const std::vector<std::string>& f, std::size_t i) {
  if (i >= f.size() || f[i].size() < 6) bad_field(f, i, "UTC time", "not hhmmss");
  const auto hh = parse_integer(std::string_view(f[i]).substr(0, 2));
  const auto mm = parse_integer(std::string_view(f[i]).substr(2, 2));
  const auto ss = parse_double(std::string_view(f[i]).substr(4));
  if (!hh || !mm || !ss || *hh > 23 || *mm > 59 || !(*ss >= 0.0 && *ss < 61.0))
    bad_field(f, i, "UTC time", "not hhmmss");
  return static_cast<double>(*hh * 3600 + *mm * 60) + *ss;
}

// (d)ddmm.mmmm + hemisphere -> degrees.
double field_angle(const std::vector<std::string>& f, std::size_t i, char pos, char neg, double max_deg,
                   const char* name) {
  const double v = field_number(f, i, name);
  if (i + 1 >= f.size() || f[i + 1].size() != 1) bad_field(f, i + 1, name, "no hemisphere");
  const double deg = std::floor(v / 100.0), min = v - 100.0 * deg;
  if (!(min >= 0.0 && min < 60.0) || deg > max_deg) bad_field(f, i, name, "not (d)ddmm.mmm");
  const double a = deg + min / 60.0;
  const char h = f[i + 1][0];
  if (h == pos) return a;
  if (h == neg) return -a;
  bad_field(f, i + 1, name, "hemisphere not one of the two allowed letters");
}

// ddmmyy -> days since 1970-01-01.
long field_date(const std::vector<std::string>& f, std::size_t i) {
  if (i >= f.size() || f[i].size() != 6) bad_field(f, i, "date", "not ddmmyy");
  const auto d = parse_integer(std::string_view(f[i]).substr(0, 2));
  const auto m = parse_integer(std::string_view(f[i]).substr(2, 2));
  const auto y2 = parse_integer(std::string_view(f[i]).substr(4, 2));
  if (!d || !m || !y2 || *d < 1 || *d > 31 || *m < 1 || *m > 12) bad_field(f, i, "date", "not ddmmyy");
  // days_from_civil (H. Hinnant); NMEA's two-digit year: 80..99 -> 1980..1999, 00..79 -> 2000..2079.
  long y = (*y2 >= 80 ? 1900 : 2000) + static_cast<long>(*y2);
  const long mo = static_cast<long>(*m), dd = static_cast<long>(*d);
  y -= mo <= 2;
  const long era = y / 400;
  const long yoe = y - era * 400;
  const long doy = (153 * (mo + (mo > 2 ? -3 : 9)) + 2) / 5 + dd - 1;
  const long doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

// One parsed sentence the import uses.
struct Item {
  enum Kind { Gga, Rmc, Vtg, Heading } kind = Gga;
  std::string type;  // as in the file (GGA, RMC, VTG, HDT, THS, HDG)
  long line = 0;
  double sod = 0.0;  // timed sentences: UTC seconds of day
  bool valid = false;  // GGA: quality > 0; RMC: status A; VTG: speed present; Heading: a heading
  Geodetic pos;        // GGA, RMC (alt NaN)
  long date_days = 0;  // RMC
  double speed_mps = 0.0, course_deg = 0.0;  // RMC, VTG
  double heading_deg = 0.0;                  // Heading
  bool true_heading = false;                 // HDT, THS (else HDG: magnetic + deviation + variation)
  bool timed() const { return kind == Gga || kind == Rmc; }
};

// Parses one checked sentence; nullopt for unsupported types. Throws Malformed.
std::optional<Item> parse_item(const NmeaSentence& s) {
  const auto& f = s.fields;
  Item it;
  it.type = s.type;
  if (s.type == "GGA") {
    // time, lat, N/S, lon, E/W, quality, sats, hdop, alt, M, geoid sep., M, ...
    it.kind = Item::Gga;
    it.sod = field_time(f, 0);
    if (f.size() < 11) throw Malformed{"GGA with " + std::to_string(f.size()) + " fields (at least 11)"};
    it.valid = field_number(f, 5, "fix quality") > 0;
    if (it.valid) {
      field_is(f, 9, "altitude unit", "M");
      it.pos = Geodetic{field_angle(f, 1, 'N', 'S', 90, "latitude"), field_angle(f, 3, 'E', 'W', 180, "longitude"),
                        field_number(f, 8, "altitude")};
    }
  } else if (s.type == "RMC") {
    // time, status, lat, N/S, lon, E/W, speed [kn], course [deg true], date, ...
    it.kind = Item::Rmc;
    it.sod = field_time(f, 0);
    if (f.size() < 9) throw Malformed{"RMC with " + std::to_string(f.size()) + " fields (at least 9)"};
    it.valid = f[1] == "A";
    if (!it.valid && f[1] != "V") bad_field(f, 1, "status", "not A or V");
    it.date_days = field_date(f, 8);
    if (it.valid) {
      it.pos = Geodetic{field_angle(f, 2, 'N', 'S', 90, "latitude"), field_angle(f, 4, 'E', 'W', 180, "longitude"),
                        std::nan("")};
      const double kn = field_number(f, 6, "speed [kn]");
      it.speed_mps = kn * 1852.0 / 3600.0;
      it.course_deg = field_empty(f, 7) && kn == 0.0 ? 0.0 : field_number(f, 7, "course [deg true]");
    }
  } else if (s.type == "VTG") {
    // course [deg true], T, course [deg magnetic], M, speed [kn], N, speed [km/h], K
    it.kind = Item::Vtg;
    if (f.size() < 8) throw Malformed{"VTG with " + std::to_string(f.size()) + " fields (at least 8)"};
    it.valid = !f[6].empty();  // no speed (no fix): nothing to add
    if (it.valid) {
      field_is(f, 1, "course reference", "T");
      field_is(f, 7, "speed unit", "K");
      const double kmh = field_number(f, 6, "speed [km/h]");
      it.speed_mps = kmh / 3.6;
      it.course_deg = field_empty(f, 0) && kmh == 0.0 ? 0.0 : field_number(f, 0, "course [deg true]");
    }
  } else if (s.type == "HDT") {
    it.kind = Item::Heading;  // heading [deg true], T
    it.true_heading = true;
    field_is(f, 1, "heading reference", "T");
    it.valid = !f[0].empty();
    if (it.valid) it.heading_deg = field_number(f, 0, "heading [deg true]");
  } else if (s.type == "THS") {
    it.kind = Item::Heading;  // heading [deg true], mode (A autonomous, E estimated, M manual, S simulator, V invalid)
    it.true_heading = true;
    if (f.size() < 2 || f[1].size() != 1 || std::string_view("AEMSV").find(f[1][0]) == std::string_view::npos)
      bad_field(f, 1, "mode", "not one of A, E, M, S, V");
    it.valid = !f[0].empty() && f[1] != "V";
    if (it.valid) it.heading_deg = field_number(f, 0, "heading [deg true]");
  } else if (s.type == "HDG") {
    // magnetic sensor heading [deg], deviation [deg], E/W, variation [deg], E/W: true = h + dev + var (E +)
    it.kind = Item::Heading;
    if (f.size() < 5) throw Malformed{"HDG with " + std::to_string(f.size()) + " fields (5)"};
    const auto signed_field = [&](std::size_t i, const char* name) {
      const double v = field_number(f, i, name);
      if (f[i + 1] == "E") return v;
      if (f[i + 1] == "W") return -v;
      bad_field(f, i + 1, name, "direction not E or W");
    };
    // Without a variation the true heading is unknown: not available (counted as an empty heading).
    it.valid = !f[0].empty() && !f[3].empty();
    if (it.valid)
      it.heading_deg = field_number(f, 0, "magnetic heading [deg]") +
                       (f[1].empty() ? 0.0 : signed_field(1, "deviation [deg]")) + signed_field(3, "variation [deg]");
  } else {
    return std::nullopt;
  }
  return it;
}

// An epoch: the sentences assigned to one UTC time.
struct Epoch {
  double sod = 0.0;
  std::optional<long> date_days;
  long line = 0;  // its first timed sentence
  std::vector<std::size_t> members;  // items, in file order
  bool has_pos = false, pos_from_gga = false;
  Geodetic pos;  // alt NaN without GGA
  bool has_vel = false, vel_from_vtg = false;
  double speed_mps = 0.0, course_deg = 0.0;
  std::optional<double> true_heading_deg, mag_heading_deg;
  bool had_heading_sentence = false;
};

const char* join_name(UntimedJoin j) {
  return j == UntimedJoin::Next ? "next" : j == UntimedJoin::Previous ? "previous" : "auto";
}

// The horizontal difference [m/s] of two (speed, course) velocities.
double velocity_mismatch(double s1, double c1_deg, double s2, double c2_deg) {
  const Vec2 a(s1 * std::cos(c1_deg * kDeg), s1 * std::sin(c1_deg * kDeg));
  const Vec2 b(s2 * std::cos(c2_deg * kDeg), s2 * std::sin(c2_deg * kDeg));
  return (a - b).norm();
}

double median_of(std::vector<double> v) {
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m), v.end());
  const double hi = v[m];
  if (v.size() % 2 == 1) return hi;
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m)));
}

// check_nmea with the reason of a Partial or BadChecksum result.
NmeaCheck check_nmea_why(std::string_view line, NmeaSentence& out, std::string* why) {
  const auto fail = [&](NmeaCheck c, std::string w) {
    if (why) *why = std::move(w);
    return c;
  };
  while (!line.empty() && (line.back() == '\r' || line.back() == '\n' || line.back() == ' ')) line.remove_suffix(1);
  if (line.empty() || (line.front() != '$' && line.front() != '!'))
    return fail(NmeaCheck::Partial, "partial: does not start with '$' or '!'");
  if (line.size() < 10) return fail(NmeaCheck::Partial, "partial: too short for a sentence");
  const std::size_t star = line.rfind('*');
  if (star == std::string_view::npos) return fail(NmeaCheck::Partial, "partial: no '*hh' checksum (truncated?)");
  if (star + 3 != line.size())
    return fail(NmeaCheck::Partial, "partial: checksum not two hex digits after '*' (truncated?)");
  const int h1 = hex_digit(line[star + 1]), h2 = hex_digit(line[star + 2]);
  if (h1 < 0 || h2 < 0) return fail(NmeaCheck::Partial, "partial: checksum not two hex digits after '*'");
  unsigned x = 0;
  for (std::size_t i = 1; i < star; ++i) x ^= static_cast<unsigned char>(line[i]);
  if (x != static_cast<unsigned>(h1 * 16 + h2)) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "bad checksum: *%c%c given, *%02X computed", line[star + 1], line[star + 2], x);
    return fail(NmeaCheck::BadChecksum, buf);
  }
  std::string_view body = line.substr(1, star - 1);
  const std::size_t c = body.find(',');
  const std::string_view address = body.substr(0, c);
  if (address.size() != 5) return fail(NmeaCheck::Partial, "partial: address '" + std::string(address) + "' not 5 characters");
  out.type = std::string(address.substr(address.front() == 'P' ? 1 : 2));
  out.fields.clear();
  if (c != std::string_view::npos) {
    body.remove_prefix(c + 1);
    for (;;) {
      const std::size_t k = body.find(',');
      out.fields.emplace_back(body.substr(0, k));
      if (k == std::string_view::npos) break;
      body.remove_prefix(k + 1);
    }
  }
  return NmeaCheck::Ok;
}

}  // namespace

NmeaCheck check_nmea(std::string_view line, NmeaSentence& out) { return check_nmea_why(line, out, nullptr); }

std::vector<stack::Received<stack::ShipNavSample>> import_nmea(std::istream& in, ImportFrame& frame,
                                                               const NmeaOptions& options, ImportStats& st) {
  plausible::latency("rx_latency_s", options.rx_latency_s);
  check::closed("", "heading_offset_deg", options.heading_offset_deg, -360.0, 360.0);
  check::open("", "max_distance_km", options.fit.max_distance_km, 0.0, std::numeric_limits<double>::infinity());
  check::open("", "max_gap_s", options.fit.max_gap_s, 0.0, std::numeric_limits<double>::infinity());
  const std::string& src = options.source;
  const auto bad = [&](long line, const std::string& why) {
    if (st.bad_lines.size() < kMaxBadLines) st.bad_lines.push_back(src + ":" + std::to_string(line) + ": " + why);
  };

  // 1. Sentences, in file order.
  std::vector<Item> items;
  std::string line, why;
  NmeaSentence s;
  while (std::getline(in, line)) {
    ++st.lines;
    if (line.empty() || line == "\r") continue;
    const NmeaCheck c = check_nmea_why(line, s, &why);
    if (c != NmeaCheck::Ok) {
      ++(c == NmeaCheck::Partial ? st.partial : st.bad_checksum);
      bad(st.lines, why);
      continue;
    }
    ++st.sentences;
    try {
      auto it = parse_item(s);
      if (!it) {
        ++st.unsupported;
        continue;
      }
      it->line = st.lines;
      if (it->kind == Item::Heading && !it->valid) ++st.empty_heading;
      if (it->kind == Item::Vtg && !it->valid) continue;  // no speed (no fix): nothing to add
      items.push_back(std::move(*it));
    } catch (const Malformed& m) {
      ++st.malformed;
      bad(st.lines, s.type + ": " + m.why);
    }
  }
  if (st.sentences == 0)
    throw InputError(src + ": no NMEA sentences found (" + std::to_string(st.lines) + " lines, none of the form " +
                     "$ttSSS,...*hh" + (st.bad_lines.empty() ? std::string() : "; first: " + st.bad_lines.front()) + ")");

  // 2. Epochs: runs of timed sentences with one UTC time. block[i]: a timed sentence's epoch;
  // an untimed one's previous epoch (-1: none). inside[i]: an untimed sentence between two
  // sentences of one epoch (it joins that epoch whatever the rule).
  std::vector<Epoch> epochs;
  std::vector<long> block(items.size(), -1);
  std::vector<bool> inside(items.size(), false);
  {
    for (std::size_t i = 0; i < items.size(); ++i) {
      if (items[i].timed() && (epochs.empty() || epochs.back().sod != items[i].sod)) {
        epochs.push_back(Epoch{});
        epochs.back().sod = items[i].sod;
        epochs.back().line = items[i].line;
      }
      block[i] = static_cast<long>(epochs.size()) - 1;
    }
    long next = static_cast<long>(epochs.size());  // the epoch of the next timed sentence
    for (std::size_t i = items.size(); i-- > 0;) {
      if (items[i].timed()) next = block[i];
      else inside[i] = block[i] >= 0 && block[i] == next;
    }
  }

  // 3. The join of untimed sentences between epochs: given, or voted by VTG against the RMCs.
  UntimedJoin join = options.untimed_joins;
  if (join == UntimedJoin::Auto) {
    std::vector<std::optional<std::pair<double, double>>> rmc_vel(epochs.size());
    for (std::size_t i = 0; i < items.size(); ++i)
      if (items[i].kind == Item::Rmc && items[i].valid)
        rmc_vel[static_cast<std::size_t>(block[i])] = std::pair(items[i].speed_mps, items[i].course_deg);
    long votes_prev = 0, votes_next = 0;
    for (std::size_t i = 0; i < items.size(); ++i) {
      const Item& it = items[i];
      if (it.kind != Item::Vtg || inside[i] || block[i] < 0) continue;
      const auto p = static_cast<std::size_t>(block[i]);
      if (p + 1 >= epochs.size() || !rmc_vel[p] || !rmc_vel[p + 1]) continue;
      const double ep = velocity_mismatch(it.speed_mps, it.course_deg, rmc_vel[p]->first, rmc_vel[p]->second);
      const double en = velocity_mismatch(it.speed_mps, it.course_deg, rmc_vel[p + 1]->first, rmc_vel[p + 1]->second);
      if (ep + kJoinVoteMargin_mps < en) ++votes_prev;
      else if (en + kJoinVoteMargin_mps < ep) ++votes_next;
    }
    const long votes = votes_prev + votes_next;
    const long win = std::max(votes_prev, votes_next);
    if (votes >= kJoinMinVotes && static_cast<double>(win) >= kJoinMinShare * static_cast<double>(votes)) {
      join = votes_next > votes_prev ? UntimedJoin::Next : UntimedJoin::Previous;
      st.notes.push_back(std::string("untimed sentences between epochs join the ") + join_name(join) +
                         " epoch: inferred (" + std::to_string(win) + " of " + std::to_string(votes) +
                         " VTG speeds/courses match that neighbour's RMC; --untimed-joins overrides)");
    } else {
      join = UntimedJoin::Previous;
      st.notes.push_back("untimed sentences between epochs join the previous epoch: assumed, the file does not tell (" +
                         std::to_string(votes_prev) + " VTG votes for previous, " + std::to_string(votes_next) +
                         " for next; give --untimed-joins previous|next)");
    }
  } else {
    st.notes.push_back(std::string("untimed sentences between epochs join the ") + join_name(join) +
                       " epoch (--untimed-joins)");
  }

  // 4. Assembly.
  {
    for (std::size_t i = 0; i < items.size(); ++i) {
      const Item& it = items[i];
      const long target = it.timed() || inside[i] || join == UntimedJoin::Previous ? block[i] : block[i] + 1;
      if (target < 0 || target >= static_cast<long>(epochs.size())) {
        ++st.unjoined;
        continue;
      }
      Epoch& e = epochs[static_cast<std::size_t>(target)];
      e.members.push_back(i);
      switch (it.kind) {
        case Item::Gga:
          if (it.valid) e.pos = it.pos, e.has_pos = e.pos_from_gga = true;
          break;
        case Item::Rmc:
          e.date_days = it.date_days;
          if (it.valid) {
            if (!e.pos_from_gga) e.pos = it.pos, e.has_pos = true;
            if (!e.vel_from_vtg) e.speed_mps = it.speed_mps, e.course_deg = it.course_deg, e.has_vel = true;
          }
          break;
        case Item::Vtg:
          e.speed_mps = it.speed_mps, e.course_deg = it.course_deg, e.has_vel = e.vel_from_vtg = true;
          break;
        case Item::Heading:
          e.had_heading_sentence = true;
          if (it.valid) (it.true_heading ? e.true_heading_deg : e.mag_heading_deg) = it.heading_deg;
          break;
      }
    }
  }
  // The receiver's cycle as the file shows it: the sentence types of the fullest epoch.
  if (!epochs.empty()) {
    const Epoch* full = &epochs.front();
    for (const Epoch& e : epochs)
      if (e.members.size() > full->members.size()) full = &e;
    std::string cyc;
    for (std::size_t i : full->members) cyc += (cyc.empty() ? "" : ",") + items[i].type;
    st.notes.push_back("receiver cycle: " + cyc);
  }

  // Day numbers: from RMC dates, else by wrap past midnight; before the first date, back-filled.
  std::vector<long> day(epochs.size(), 0);
  std::size_t first_dated = epochs.size();
  for (std::size_t i = 0; i < epochs.size(); ++i)
    if (epochs[i].date_days) {
      first_dated = i;
      break;
    }
  const bool dated = first_dated < epochs.size();
  if (dated) {
    day[first_dated] = *epochs[first_dated].date_days;
    for (std::size_t i = first_dated; i-- > 0;)
      day[i] = day[i + 1] - (epochs[i].sod > epochs[i + 1].sod + 43200.0 ? 1 : 0);
  }
  for (std::size_t i = (dated ? first_dated + 1 : 1); i < epochs.size(); ++i) {
    if (epochs[i].date_days) day[i] = *epochs[i].date_days;
    else day[i] = day[i - 1] + (epochs[i].sod < epochs[i - 1].sod - 43200.0 ? 1 : 0);
  }

  const bool on_clock = dated && frame.utc_minus_clock_us && frame.t0_us;
  if (!on_clock && frame.utc_minus_clock_us)
    throw InputError(src + ": no RMC date: the epochs cannot be placed on the dataset clock (import.json has a UTC "
                     "link); log RMC sentences");
  if (!on_clock && options.fit.existing)
    throw InputError(src + ": the dataset (" + options.fit.existing->files + ") has no UTC link in import.json: the "
                     "NMEA epochs cannot be placed on its clock; import px4 first (with a GPS topic)");
  if (!on_clock) st.notes.push_back("times relative to the first epoch (no UTC link in import.json)");

  // 5. Samples. The origin: the first usable epoch with an altitude (GGA).
  std::optional<LocalTangentPlane> ltp;
  const bool origin_given = frame.origin.has_value();
  std::optional<Geodetic> origin = frame.origin;
  if (!origin)
    for (const Epoch& e : epochs)
      if (e.has_pos && e.has_vel && std::isfinite(e.pos.alt_m)) {
        origin = e.pos;
        break;
      }
  std::vector<stack::Received<stack::ShipNavSample>> out;
  std::vector<double> heading_minus_course_deg;
  double last_alt = origin ? origin->alt_m : 0.0;  // horizontal position of an epoch without altitude
  double t_first = 0.0;
  bool have_first = false;
  double min_dist_m = std::numeric_limits<double>::infinity();
  std::optional<std::pair<double, double>> placed;  // [first, last] t of every usable epoch
  for (std::size_t i = 0; i < epochs.size(); ++i) {
    const Epoch& e = epochs[i];
    if (!e.has_pos || !e.has_vel) {
      ++st.no_fix;
      continue;
    }
    if (!origin)
      throw InputError(src + ": no epoch with an altitude (GGA with a fix) to set the dataset origin; import px4 "
                       "first (it sets the origin) or log GGA");
    if (!ltp) ltp.emplace(*origin);
    const double abs_s = static_cast<double>(day[i]) * 86400.0 + e.sod;  // UTC (since 1970 when dated)
    double t;
    if (on_clock) {
      t = (abs_s * 1e6 - static_cast<double>(*frame.utc_minus_clock_us) - static_cast<double>(*frame.t0_us)) * 1e-6;
    } else {
      if (!have_first) t_first = abs_s, have_first = true;
      t = abs_s - t_first;
    }
    placed = placed ? std::pair(std::min(placed->first, t), std::max(placed->second, t)) : std::pair(t, t);
    if (!out.empty() && !(t > out.back().m.t_s)) {
      ++st.malformed;  // never guessed
      bad(e.line, "epoch time " + check::fmt(t) + " s not after the previous epoch's " + check::fmt(out.back().m.t_s) +
                      " s (epoch skipped)");
      continue;
    }
    if (const std::string w = time_problem(t); !w.empty()) {
      ++st.malformed;
      bad(e.line, "epoch " + w + " (epoch skipped)");
      continue;
    }
    stack::Received<stack::ShipNavSample> x;
    x.m.t_s = t;
    x.t_rx_s = t + options.rx_latency_s;
    const bool has_alt = std::isfinite(e.pos.alt_m);
    if (has_alt) last_alt = e.pos.alt_m;
    x.m.p_W_m = ltp->ned_m({e.pos.lat_deg, e.pos.lon_deg, has_alt ? e.pos.alt_m : last_alt});
    if (!has_alt) {
      x.m.p_W_m.z() = std::nan("");
      ++st.no_altitude;
    }
    min_dist_m = std::min(min_dist_m, x.m.p_W_m.head<2>().norm());
    const double cog = e.course_deg * kDeg;
    x.m.v_W_mps = Vec3(e.speed_mps * std::cos(cog), e.speed_mps * std::sin(cog), 0.0);
    const std::optional<double> measured = e.true_heading_deg ? e.true_heading_deg : e.mag_heading_deg;
    if (measured) {
      x.m.heading_rad = wrap_pi((*measured + options.heading_offset_deg) * kDeg);
      if (e.speed_mps >= kUnderWay_mps)
        heading_minus_course_deg.push_back(wrap_pi(x.m.heading_rad - cog) / kDeg);
    } else if (options.heading_from_course && e.speed_mps >= kUnderWay_mps) {
      x.m.heading_rad = wrap_pi(cog);
      ++st.heading_from_course;
    } else {
      x.m.heading_rad = std::nan("");
      ++st.no_heading;
    }
    out.push_back(x);
    ++st.used;
  }
  // 6. Does the stream belong to this dataset? (Time first: epochs far from it are also
  // implausible on its clock, and that is the clearer message.)
  if (options.fit.existing && placed) {
    const TimeSpan& x = *options.fit.existing;
    const double a = placed->first, b = placed->second;
    const double gap = std::max({0.0, a - x.last_s, x.first_s - b});
    if (gap > options.fit.max_gap_s)
      throw InputError(src + ": epochs at t = [" + check::fmt(a) + ", " + check::fmt(b) + "] s lie " +
                       check::fmt(gap) + " s from the dataset's streams (" + x.files + ", t = [" +
                       check::fmt(x.first_s) + ", " + check::fmt(x.last_s) +
                       "] s): a log from another time? (--max-gap-s)");
  }
  if (out.empty())
    throw InputError(src + ": no usable epoch (a fix and a velocity): " + std::to_string(st.sentences) +
                     " sentences, " + std::to_string(st.no_fix) + " epochs without fix or velocity");

  if (origin_given && min_dist_m > options.fit.max_distance_km * 1e3)
    throw InputError(src + ": no position within " + check::fmt(options.fit.max_distance_km) +
                     " km of the dataset origin (nearest " + check::fmt(min_dist_m * 1e-3) +
                     " km): a log from elsewhere? (--max-distance-km)");
  if (!origin_given) {
    frame.origin = origin;
    frame.origin_from = "nmea";
  }

  // 7. Heading against course under way.
  if (static_cast<long>(heading_minus_course_deg.size()) >= kHeadingCheckMinEpochs) {
    std::vector<double> abs_d;
    for (double d : heading_minus_course_deg) abs_d.push_back(std::abs(d));
    const double med_abs = median_of(abs_d), med = median_of(heading_minus_course_deg);
    const std::string fig = "heading - course over " + std::to_string(heading_minus_course_deg.size()) +
                            " epochs under way (>= " + check::fmt(kUnderWay_mps) + " m/s): median " +
                            check::fmt(std::round(med * 10) / 10) + " deg, median |.| " +
                            check::fmt(std::round(med_abs * 10) / 10) + " deg";
    if (med_abs > kHeadingCourseWarn_deg)
      st.notes.push_back("WARNING: " + fig + " (> " + check::fmt(kHeadingCourseWarn_deg) +
                         "): a heading offset (--heading-offset-deg), a magnetic heading or a wrong sensor?");
    else
      st.notes.push_back(fig);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Clock link

namespace {
long long quantile_us(std::vector<long long> v, double q) {  // nearest rank on a copy
  const auto k = static_cast<std::size_t>(std::llround(q * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

std::optional<ClockLink> fit_clock_link(const std::vector<std::pair<long long, long long>>& t_utc_us) {
  std::vector<long long> t, d;
  for (const auto& [ts, utc] : t_utc_us)
    if (utc > 0) {
      long long x = 0;
      if (__builtin_sub_overflow(utc, ts, &x)) continue;  // not a clock reading: ignored
      t.push_back(ts);
      d.push_back(x);
    }
  if (d.empty()) return std::nullopt;
  ClockLink c;
  c.rows = static_cast<long>(d.size());
  c.median_us = quantile_us(d, 0.5);
  c.p5_us = quantile_us(d, 0.05);
  c.p95_us = quantile_us(d, 0.95);
  std::vector<long long> dev;
  dev.reserve(d.size());
  for (long long x : d) dev.push_back(x > c.median_us ? x - c.median_us : c.median_us - x);
  c.mad_us = quantile_us(dev, 0.5);
  // Drift: the median of the slopes between row i and row i + n/2 (robust, O(n)).
  std::vector<double> slopes;
  const std::size_t h = d.size() / 2;
  for (std::size_t i = 0; i + h < d.size() && h > 0; ++i)
    if (t[i + h] != t[i])
      slopes.push_back(static_cast<double>(d[i + h] - d[i]) / static_cast<double>(t[i + h] - t[i]));
  if (!slopes.empty()) c.drift_ppm = median_of(slopes) * 1e6;
  return c;
}

std::string describe(const ClockLink& c) {
  const auto ms = [](long long us) { return check::fmt(static_cast<double>(us) * 1e-3); };
  char med[48];
  std::snprintf(med, sizeof med, "%lld.%06lld", c.median_us / 1'000'000, std::llabs(c.median_us % 1'000'000));
  return "UTC - clock: median " + std::string(c.median_us < 0 && c.median_us > -1'000'000 ? "-" : "") + med + " s over " +
         std::to_string(c.rows) + " rows; spread p5-p95 " + ms(c.p5_us - c.median_us) + " .. " +
         ms(c.p95_us - c.median_us) + " ms, MAD " + ms(c.mad_us) + " ms; drift " +
         check::fmt(std::round(c.drift_ppm * 100) / 100) + " ppm";
}

// ---------------------------------------------------------------------------------------------
// PX4

namespace {

std::optional<fs::path> topic_file(const std::string& prefix, const char* topic, int instance) {
  const fs::path p = prefix + "_" + topic + "_" + std::to_string(instance) + ".csv";
  if (fs::exists(p)) return p;
  return std::nullopt;
}

fs::path require_topic(const std::string& prefix, const char* topic, int instance) {
  const auto p = topic_file(prefix, topic, instance);
  if (!p)
    throw CsvError(prefix + "_" + topic + "_" + std::to_string(instance) + ".csv", 0, "",
                   "missing stream (topic file not found)");
  return *p;
}

template <std::size_t N>
void require_columns(const CsvReader<N>& r, const std::array<std::string_view, N>& cols,
                     std::initializer_list<std::size_t> idx) {
  for (std::size_t i : idx)
    if (!r.has_column(i)) throw CsvError(r.file(), 1, std::string(cols[i]), "missing column in header");
}

struct Attitude {
  long long t_us;
  Euler e;
};

Euler euler_from_q(double w, double x, double y, double z) {
  const double n = std::sqrt(w * w + x * x + y * y + z * z);
  w /= n, x /= n, y /= n, z /= n;
  return Euler{std::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y)),
               std::asin(std::clamp(2.0 * (w * y - z * x), -1.0, 1.0)),
               std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))};
}

std::vector<Attitude> read_attitude(const fs::path& file) {
  static constexpr std::array<std::string_view, 5> cols{"timestamp", "q[0]", "q[1]", "q[2]", "q[3]"};
  CsvReader<5> r(file, cols, true);
  std::vector<Attitude> v;
  while (r.next_row()) {
    const long long t = r.integer(0);
    if (!v.empty() && t < v.back().t_us) r.fail(0, "timestamp goes backwards");
    const double w = r.number(1), x = r.number(2), y = r.number(3), z = r.number(4);
    const double n = std::sqrt(w * w + x * x + y * y + z * z);
    if (!(std::abs(n - 1.0) <= 0.01))
      r.fail(1, "quaternion (" + check::fmt(w) + ", " + check::fmt(x) + ", " + check::fmt(y) + ", " + check::fmt(z) +
                    ") of norm " + check::fmt(n) + ": not a rotation (norm 1)");
    v.push_back({t, euler_from_q(w, x, y, z)});
  }
  if (v.empty()) throw CsvError(file.string(), 0, "", "no attitude rows");
  return v;
}

// Latest attitude at or before t (the first one before the first sample).
const Euler& attitude_at(const std::vector<Attitude>& a, long long t_us, std::size_t& i) {
  while (i + 1 < a.size() && a[i + 1].t_us <= t_us) ++i;
  return a[i].e;
}

struct GpsRow {
  long long t_us;
  Geodetic g;
  Vec3 v_ned;
  long long utc_us;
};

std::vector<GpsRow> read_gps(const fs::path& file, ImportStats* st) {
  static constexpr std::array<std::string_view, 12> cols{
      "timestamp", "lat", "lon", "alt", "latitude_deg", "longitude_deg", "altitude_msl_m",
      "vel_n_m_s", "vel_e_m_s", "vel_d_m_s", "fix_type", "time_utc_usec"};
  CsvReader<12> r(file, cols, true, true);
  require_columns(r, cols, {0, 7, 8, 9, 10});
  const bool new_fields = r.has_column(4) && r.has_column(5) && r.has_column(6);
  if (!new_fields) require_columns(r, cols, {1, 2, 3});
  std::vector<GpsRow> v;
  while (r.next_row()) {
    if (st) ++st->lines;
    if (r.integer(10) < 3) {  // no 3D fix
      if (st) ++st->invalid_rows;
      continue;
    }
    GpsRow g;
    g.t_us = r.integer(0);
    if (!v.empty() && g.t_us <= v.back().t_us) r.fail(0, "timestamp not increasing");
    if (new_fields) g.g = Geodetic{r.number(4), r.number(5), r.number(6)};
    else g.g = Geodetic{static_cast<double>(r.integer(1)) * 1e-7, static_cast<double>(r.integer(2)) * 1e-7,
                        static_cast<double>(r.integer(3)) * 1e-3};
    if (const std::string w = geodetic_problem(g.g); !w.empty()) r.fail(new_fields ? 4 : 1, w);
    g.v_ned = Vec3(r.number(7), r.number(8), r.number(9));
    g.utc_us = r.has_column(11) && !r.empty(11) ? r.integer(11) : 0;
    v.push_back(g);
  }
  return v;
}

std::optional<fs::path> gps_topic(const std::string& prefix, int instance) {
  if (auto p = topic_file(prefix, "sensor_gps", instance)) return p;
  return topic_file(prefix, "vehicle_gps_position", instance);
}

std::vector<std::pair<long long, long long>> utc_rows(const std::vector<GpsRow>& g) {
  std::vector<std::pair<long long, long long>> v;
  v.reserve(g.size());
  for (const GpsRow& r : g) v.emplace_back(r.t_us, r.utc_us);
  return v;
}

}  // namespace

namespace {

// import_px4 on ulog2csv files (the prefixes of `o`).
Px4Import import_px4_csv(const Px4Options& o, ImportFrame& frame) {
  plausible::latency("link_latency_s", o.link_latency_s);
  if (o.ship_clock_offset_s)
    check::closed("", "ship_clock_offset_s", *o.ship_clock_offset_s, -plausible::kClockOffset_s,
                  plausible::kClockOffset_s);
  Px4Import res;
  const std::vector<Attitude> att = read_attitude(require_topic(o.uav_prefix, "vehicle_attitude", o.instance));
  {
    static constexpr std::array<std::string_view, 13> cols{
        "timestamp", "timestamp_sample", "x", "y", "z", "vx", "vy", "vz", "xy_valid", "v_xy_valid",
        "ref_lat", "ref_lon", "ref_alt"};
    CsvReader<13> r(require_topic(o.uav_prefix, "vehicle_local_position", o.instance), cols, true, true);
    require_columns(r, cols, {0, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12});
    std::size_t ia = 0;
    long long last_sample = 0;
    while (r.next_row()) {
      ++res.uav_stats.lines;
      const long long t_rx_us = r.integer(0);
      const long long t_us = r.has_column(1) && !r.empty(1) ? r.integer(1) : t_rx_us;
      if (r.integer(8) == 0 || r.integer(9) == 0) {
        ++res.uav_stats.invalid_rows;
        continue;
      }
      if (res.uav_nav.empty()) {  // the local-position reference of the first valid row
        const Geodetic ref{r.number(10), r.number(11), r.number(12)};
        if (const std::string w = geodetic_problem(ref); !w.empty()) r.fail(10, "reference (ref_lat, ref_lon, ref_alt): " + w);
        if (!frame.origin) {
          frame.origin = ref;
          frame.origin_from = "px4";
        } else {
          // x, y, z are relative to ref: with another origin the dataset would mix two frames.
          const Vec3 d = LocalTangentPlane(*frame.origin).ned_m(ref);
          if (d.norm() > 0.01)
            r.fail(10, "the local-position reference lies " + check::fmt(d.norm()) + " m from the dataset origin " +
                           "(import.json, set by " + (frame.origin_from.empty() ? "an earlier import" : "import " + frame.origin_from) +
                           "): positions would mix two frames; import px4 first (into a new directory)");
        }
      }
      if (!frame.t0_us) frame.t0_us = t_us, frame.t0_from = "px4";
      if (!res.uav_nav.empty()) {
        if (t_us < last_sample) r.fail(1, "sample time goes backwards");
        if (t_us == last_sample) {
          ++res.uav_stats.invalid_rows;  // repeated sample
          continue;
        }
      }
      last_sample = t_us;
      stack::Received<stack::UavNavSample> x;
      x.m.t_s = static_cast<double>(sub_us(t_us, *frame.t0_us, r.file(), r.line())) * 1e-6;
      x.t_rx_s = std::max(x.m.t_s, static_cast<double>(sub_us(t_rx_us, *frame.t0_us, r.file(), r.line())) * 1e-6);
      if (const std::string w = time_problem(x.m.t_s); !w.empty()) r.fail(1, w);
      if (const std::string w = time_problem(x.t_rx_s); !w.empty()) r.fail(0, w);
      x.m.p_W_m = Vec3(r.number(2), r.number(3), r.number(4));
      x.m.v_W_mps = Vec3(r.number(5), r.number(6), r.number(7));
      x.m.attitude_rad = attitude_at(att, t_us, ia);
      if (!res.uav_nav.empty() && x.t_rx_s < res.uav_nav.back().t_rx_s) x.t_rx_s = res.uav_nav.back().t_rx_s;
      res.uav_nav.push_back(x);
      ++res.uav_stats.used;
    }
    if (res.uav_nav.empty()) throw CsvError(r.file(), 0, "", "no valid local-position rows");
  }
  std::optional<long long> uav_utc;
  if (const auto g = gps_topic(o.uav_prefix, o.instance)) {
    res.uav_clock = fit_clock_link(utc_rows(read_gps(*g, nullptr)));
    if (res.uav_clock) {
      uav_utc = res.uav_clock->median_us;
      res.uav_stats.notes.push_back(describe(*res.uav_clock) + " (" + g->filename().string() + ")");
      if (!frame.utc_minus_clock_us) frame.utc_minus_clock_us = *uav_utc, frame.utc_from = "px4";
    }
  }

  std::vector<Attitude> ship_att;
  long long ship_to_uav_us = 0;  // t_uav = t_ship + ship_to_uav_us
  if (o.ship_prefix) {
    const auto gfile = gps_topic(*o.ship_prefix, o.instance);
    if (!gfile) throw CsvError(*o.ship_prefix + "_sensor_gps_" + std::to_string(o.instance) + ".csv", 0, "",
                               "missing stream (neither sensor_gps nor vehicle_gps_position)");
    const std::vector<GpsRow> g = read_gps(*gfile, &res.ship_stats);
    ship_att = read_attitude(require_topic(*o.ship_prefix, "vehicle_attitude", o.instance));
    if (o.ship_clock_offset_s) {  // checked above
      ship_to_uav_us = -static_cast<long long>(std::llround(*o.ship_clock_offset_s * 1e6));
    } else {
      res.ship_clock = fit_clock_link(utc_rows(g));
      if (res.ship_clock) res.ship_stats.notes.push_back(describe(*res.ship_clock) + " (" + gfile->filename().string() + ")");
      const std::optional<long long> ship_utc = res.ship_clock ? std::optional(res.ship_clock->median_us) : std::nullopt;
      if (!ship_utc || !uav_utc)
        throw InputError("import px4: cannot align the ship and UAV clocks: time_utc_usec missing in the " +
                         std::string(!ship_utc ? "ship" : "UAV") + " GPS topic (give --ship-clock-offset-s)");
      ship_to_uav_us = sub_us(*ship_utc, *uav_utc, gfile->string());  // t_uav = t_ship + (utc-ship) - (utc-uav)
    }
    const LocalTangentPlane ltp(*frame.origin);
    std::size_t ia = 0;
    double min_dist_m = std::numeric_limits<double>::infinity();
    for (const GpsRow& r : g) {
      stack::Received<stack::ShipNavSample> x;
      x.m.t_s = static_cast<double>(sub_us(add_us(r.t_us, ship_to_uav_us, gfile->string()), *frame.t0_us,
                                           gfile->string())) * 1e-6;
      x.t_rx_s = x.m.t_s + o.link_latency_s;
      if (const std::string w = time_problem(x.m.t_s); !w.empty())
        throw InputError(gfile->string() + ": timestamp " + std::to_string(r.t_us) + " us: " + w);
      x.m.p_W_m = ltp.ned_m(r.g);
      min_dist_m = std::min(min_dist_m, x.m.p_W_m.head<2>().norm());
      x.m.v_W_mps = r.v_ned;
      // The ship log's vehicle_attitude is the deck's attitude (D in W, ZYX; docs/import.md):
      // heading, and the deck INS's roll_rad / pitch_rad columns of ship_nav.csv.
      const Euler& e = attitude_at(ship_att, r.t_us, ia);
      if (!(std::abs(e.roll) <= plausible::kTilt_rad && std::abs(e.pitch) <= plausible::kTilt_rad))
        throw InputError(gfile->string() + ": timestamp " + std::to_string(r.t_us) + " us: the ship's attitude (roll " +
                         check::fmt(e.roll) + " rad, pitch " + check::fmt(e.pitch) +
                         " rad, vehicle_attitude) is beyond the plausible deck tilt of " +
                         check::fmt(plausible::kTilt_rad) + " rad");
      x.m.heading_rad = e.yaw;
      x.m.roll_rad = e.roll;
      x.m.pitch_rad = e.pitch;
      res.ship_nav.push_back(x);
      ++res.ship_stats.used;
    }
    check::open("", "max_distance_km", o.fit.max_distance_km, 0.0, std::numeric_limits<double>::infinity());
    check::open("", "max_gap_s", o.fit.max_gap_s, 0.0, std::numeric_limits<double>::infinity());
    if (!res.ship_nav.empty()) {
      if (min_dist_m > o.fit.max_distance_km * 1e3)
        throw InputError(gfile->string() + ": no ship position within " + check::fmt(o.fit.max_distance_km) +
                         " km of the dataset origin (nearest " + check::fmt(min_dist_m * 1e-3) +
                         " km): a log from elsewhere? (--max-distance-km)");
      const double a = res.ship_nav.front().m.t_s, b = res.ship_nav.back().m.t_s;
      const double ua = res.uav_nav.front().m.t_s, ub = res.uav_nav.back().m.t_s;
      const double gap = std::max({0.0, a - ub, ua - b});
      if (gap > o.fit.max_gap_s)
        throw InputError(gfile->string() + ": ship samples at t = [" + check::fmt(a) + ", " + check::fmt(b) +
                         "] s lie " + check::fmt(gap) + " s from the UAV's (t = [" + check::fmt(ua) + ", " +
                         check::fmt(ub) + "] s): a log from another time? (--max-gap-s)");
    }
  }

  // Touchdown: the first landed = 1 after a landed = 0, with the last valid target position.
  const auto lt = topic_file(o.uav_prefix, "landing_target_pose", o.instance);
  const auto ld = topic_file(o.uav_prefix, "vehicle_land_detected", o.instance);
  if (lt && ld) {
    static constexpr std::array<std::string_view, 2> lcols{"timestamp", "landed"};
    CsvReader<2> r(*ld, lcols, true);
    std::optional<long long> t_land;
    bool airborne = false;
    while (r.next_row()) {
      const bool landed = r.integer(1) != 0;
      if (!landed) airborne = true;
      if (landed && airborne) {
        t_land = r.integer(0);
        break;
      }
    }
    if (t_land) {
      static constexpr std::array<std::string_view, 4> tcols{"timestamp", "x_rel", "y_rel", "rel_pos_valid"};
      CsvReader<4> q(*lt, tcols, true);
      std::optional<Vec2> rel;
      while (q.next_row()) {
        if (q.integer(0) > *t_land) break;
        if (q.integer(3) != 0) rel = Vec2(q.number(1), q.number(2));
      }
      TouchdownLog td;
      td.touchdown = true;
      td.t_s = static_cast<double>(sub_us(*t_land, *frame.t0_us, ld->string())) * 1e-6;
      if (rel) {
        const Vec2 uav_from_pad_NE = -*rel;  // x_rel, y_rel: target relative to the vehicle (NED)
        td.error_m = uav_from_pad_NE.norm();
        if (!ship_att.empty()) {
          std::size_t ia = 0;
          const double psi = attitude_at(ship_att, sub_us(*t_land, ship_to_uav_us, ld->string()), ia).yaw;
          td.p_D_m = Eigen::Rotation2Dd(-psi) * uav_from_pad_NE;
        }
      }
      res.touchdown = td;
    }
  }
  return res;
}

/// The topics import_px4_csv reads: `ulog2csv -m` of these gives every file it opens.
const std::vector<std::string> kPx4Topics{"vehicle_local_position", "vehicle_attitude", "vehicle_gps_position",
                                          "sensor_gps", "landing_target_pose", "vehicle_land_detected"};

/// A fresh directory under the system's temporary directory, removed with its files at the end.
class TempDir {
 public:
  TempDir() {
    std::string t = (fs::temp_directory_path() / "ffibvs_ulog_XXXXXX").string();
    if (!mkdtemp(t.data())) throw InputError(t + ": cannot create a temporary directory");
    path_ = t;
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

/// One .ulg given to import px4, as the ulog2csv files of its tables in `dir`.
struct UlogAsCsv {
  std::string ulg;     ///< the .ulg as given
  std::string prefix;  ///< `dir`/<name>: the ulog2csv prefix of its files
};

// Writes, for each table of `ulg` among kPx4Topics, the file ulog2csv writes
// (<prefix>_<topic>_<instance>.csv, ulog::Table::csv()); notes what the reader read past.
// The files are named as ulog2csv names them (<stem of the .ulg>_<topic>_<instance>.csv), in
// dir/`sub` (the UAV's and the ship's logs may have the same name).
UlogAsCsv ulog_to_csv(const std::string& ulg, const fs::path& dir, const std::string& sub, ImportStats& st) {
  ulog::ReadOptions ro;
  ro.topics = kPx4Topics;
  const ulog::Log log = ulog::read_file(ulg, ro);
  fs::create_directory(dir / sub);
  UlogAsCsv u{ulg, (dir / sub / fs::path(ulg).stem()).string()};
  for (const auto& [key, table] : log.tables) {
    const fs::path f = u.prefix + "_" + key + ".csv";
    std::ofstream out(f, std::ios::binary);
    out << table.csv();
    if (!out.flush()) throw InputError(f.string() + ": cannot write (temporary ulog2csv file of " + ulg + ")");
  }
  if (!log.issues.empty())
    st.notes.push_back(ulg + ": " + std::to_string(log.issues.size()) + " ULog messages read past (first: " +
                       ulog::describe(log, log.issues.front()) + "; docs/ulog.md)");
  if (log.truncation)
    st.notes.push_back("WARNING " + ulog::describe(log, *log.truncation) +
                       " (the log is cut off: read up to its last complete message)");
  if (!log.dropouts.empty()) {
    long ms = 0;
    for (const auto& d : log.dropouts) ms += d.duration_ms;
    st.notes.push_back(ulg + ": " + std::to_string(log.dropouts.size()) + " logging dropouts, " +
                       std::to_string(ms) + " ms in all (rows lost by the logger, not repaired)");
  }
  return u;
}

// A message about the temporary files, about the .ulg instead: "<prefix>_" -> "<ulg>: table ".
std::string about_ulog(std::string text, const std::vector<UlogAsCsv>& logs) {
  for (const UlogAsCsv& u : logs) {
    const std::string from = u.prefix + "_", to = u.ulg + ": table ";
    for (std::size_t at; (at = text.find(from)) != std::string::npos;) text.replace(at, from.size(), to);
  }
  return text;
}

}  // namespace

bool is_ulog_file(const std::string& path) {
  const fs::path p(path);
  return p.extension() == ".ulg" && fs::is_regular_file(p);
}

Px4Import import_px4(const Px4Options& options, ImportFrame& frame) {
  const bool uav_ulg = is_ulog_file(options.uav_prefix);
  const bool ship_ulg = options.ship_prefix && is_ulog_file(*options.ship_prefix);
  if (!uav_ulg && !ship_ulg) return import_px4_csv(options, frame);
  // Native ULog: the files ulog2csv would write, in a temporary directory, read as those are; so
  // both paths give the same dataset byte for byte (docs/import.md, "Native ULog").
  const TempDir tmp;
  Px4Options o = options;
  std::vector<UlogAsCsv> logs;
  ImportStats uav_notes, ship_notes;
  if (uav_ulg) {
    logs.push_back(ulog_to_csv(options.uav_prefix, tmp.path(), "uav", uav_notes));
    o.uav_prefix = logs.back().prefix;
  }
  if (ship_ulg) {
    logs.push_back(ulog_to_csv(*options.ship_prefix, tmp.path(), "ship", ship_notes));
    o.ship_prefix = logs.back().prefix;
  }
  Px4Import r;
  try {
    r = import_px4_csv(o, frame);
  } catch (const CsvError& e) {
    const std::string head = CsvError(e.file(), e.line(), e.column(), "").what();
    const std::string what = e.what();
    throw CsvError(about_ulog(e.file(), logs), e.line(), e.column(),
                   about_ulog(what.substr(std::min(head.size(), what.size())), logs));
  } catch (const InputError& e) {
    throw InputError(about_ulog(e.what(), logs));
  }
  for (ImportStats* st : {&r.uav_stats, &r.ship_stats}) {
    for (std::string& b : st->bad_lines) b = about_ulog(b, logs);
    for (std::string& n : st->notes) n = about_ulog(n, logs);
  }
  r.uav_stats.notes.insert(r.uav_stats.notes.begin(), uav_notes.notes.begin(), uav_notes.notes.end());
  r.ship_stats.notes.insert(r.ship_stats.notes.begin(), ship_notes.notes.begin(), ship_notes.notes.end());
  return r;
}

// ---------------------------------------------------------------------------------------------
// Detections

std::vector<stack::Received<stack::CameraFrame>> import_detections(const fs::path& file, ImportFrame& frame,
                                                                   double rx_latency_s, ImportStats& st) {
  plausible::latency("rx_latency_s", rx_latency_s);
  const auto& cols = kMissionDetectionsColumns;
  CsvReader<11> r(file, cols, false, true);
  for (std::size_t i = 0; i < 10; ++i)
    if (!r.has_column(i)) throw CsvError(r.file(), 1, std::string(cols[i]), "missing column in header");
  const bool has_rx = r.has_column(10);
  std::vector<stack::Received<stack::CameraFrame>> out;
  long long t_prev = 0;
  bool empty_frame = false;
  while (r.next_row()) {
    ++st.lines;
    const long long t_us = r.integer(0);
    if (!frame.t0_us) frame.t0_us = t_us, frame.t0_from = "detections";
    const long long id = r.integer(1);
    const double t = static_cast<double>(sub_us(t_us, *frame.t0_us, r.file(), r.line())) * 1e-6;
    const double rx =
        has_rx ? static_cast<double>(sub_us(r.integer(10), *frame.t0_us, r.file(), r.line())) * 1e-6 : t + rx_latency_s;
    if (out.empty() || t_us != t_prev) {
      if (const std::string w = time_problem(t); !w.empty()) r.fail(0, w);
      if (const std::string w = time_problem(rx); !w.empty()) r.fail(10, w);
      if (!out.empty() && t_us < t_prev) r.fail(0, "time goes backwards");
      if (rx < t) r.fail(10, "reception before exposure");
      if (!out.empty() && rx < out.back().t_rx_s) r.fail(10, "reception time goes backwards");
      stack::Received<stack::CameraFrame> f;
      f.t_rx_s = rx;
      f.m.t_s = t;
      out.push_back(f);
      t_prev = t_us;
      empty_frame = false;
      ++st.used;
    } else if (empty_frame || id < 0) {
      r.fail(1, "a frame with tag_id -1 (no tag) cannot have other rows");
    } else if (has_rx && rx != out.back().t_rx_s) {
      r.fail(10, "rows of one frame differ in reception time");
    }
    auto& fr = out.back().m;
    if (id == -1) {
      for (std::size_t c = 2; c < 10; ++c)
        if (!r.empty(c)) r.fail(c, "a row with tag_id -1 (no tag) must have empty corners");
      empty_frame = true;
      continue;
    }
    if (id < 0 || id >= 1000) r.fail(1, "tag id outside [0, 1000) (or -1: no tag)");
    for (int k = 0; k < fr.count; ++k)
      if (fr.detections[static_cast<std::size_t>(k)].id == id) r.fail(1, "tag id twice in one frame");
    if (fr.count >= pad::kMaxTags) r.fail(1, "too many tags in one frame");
    pad::Detection d;
    d.id = static_cast<int>(id);
    for (std::size_t k = 0; k < 4; ++k) d.corners_px[k] = Vec2(r.number(2 + 2 * k), r.number(3 + 2 * k));
    fr.add(d);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Dataset files

namespace {
void put(std::string& s, double v) {
  char buf[40];
  const int n = std::snprintf(buf, sizeof buf, "%.17g", v);
  s.append(buf, static_cast<std::size_t>(n));
}
void putc(std::string& s, double v) {
  s += ',';
  if (std::isfinite(v)) put(s, v);  // NaN: not available, an empty cell
}
}  // namespace

std::string ship_nav_csv(const std::vector<stack::Received<stack::ShipNavSample>>& v, std::string_view source) {
  std::string s = logfmt::csv_header(logfmt::kShipNavColumns);
  for (const auto& x : v) {
    put(s, x.m.t_s);
    putc(s, x.t_rx_s);
    for (int i = 0; i < 3; ++i) putc(s, x.m.p_W_m[i]);
    for (int i = 0; i < 3; ++i) putc(s, x.m.v_W_mps[i]);
    putc(s, x.m.heading_rad);
    s += ',';
    s += source;
    putc(s, x.m.roll_rad);  // the deck INS/MRU (NaN without one: empty)
    putc(s, x.m.pitch_rad);
    s += '\n';
  }
  return s;
}

std::string uav_nav_csv(const std::vector<stack::Received<stack::UavNavSample>>& v) {
  std::string s = logfmt::csv_header(logfmt::kUavNavColumns);
  for (const auto& x : v) {
    put(s, x.m.t_s);
    putc(s, x.t_rx_s);
    for (int i = 0; i < 3; ++i) putc(s, x.m.p_W_m[i]);
    for (int i = 0; i < 3; ++i) putc(s, x.m.v_W_mps[i]);
    putc(s, x.m.attitude_rad.roll);
    putc(s, x.m.attitude_rad.pitch);
    putc(s, x.m.attitude_rad.yaw);
    s += '\n';
  }
  return s;
}

std::string detections_csv(const std::vector<stack::Received<stack::CameraFrame>>& v) {
  std::string s = logfmt::csv_header(logfmt::kDetectionsColumns);
  for (const auto& x : v) {
    std::string t;
    put(t, x.m.t_s);
    putc(t, x.t_rx_s);
    t += ',';
    if (x.m.count == 0) s += t + "-1,,,,,,,,\n";
    for (int k = 0; k < x.m.count; ++k) {
      const auto& d = x.m.detections[static_cast<std::size_t>(k)];
      s += t + std::to_string(d.id);
      for (const auto& c : d.corners_px) {
        putc(s, c.x());
        putc(s, c.y());
      }
      s += '\n';
    }
  }
  return s;
}

}  // namespace ffibvs::io
