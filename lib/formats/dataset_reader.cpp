#include "formats/dataset_reader.hpp"

#include <algorithm>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/plausible.hpp"
#include "formats/csv_reader.hpp"
#include "formats/log_format.hpp"

namespace ffibvs::io {

namespace fs = std::filesystem;

double Dataset::last_rx_s() const {
  double t = 0.0;
  if (!ship_nav.empty()) t = std::max(t, ship_nav.back().t_rx_s);
  if (!uav_nav.empty()) t = std::max(t, uav_nav.back().t_rx_s);
  if (!camera.empty()) t = std::max(t, camera.back().t_rx_s);
  return t;
}

namespace {

/// Time checks shared by the streams: t_s strictly increasing, t_rx_s non-decreasing, >= t_s.
struct TimeCheck {
  bool first = true;
  double t_prev = 0.0, rx_prev = 0.0;
  template <class R>
  void operator()(const R& r, std::size_t col_t, std::size_t col_rx, double t, double rx) {
    if (!first && !(t > t_prev))
      r.fail(col_t, "time " + check::fmt(t) + (t == t_prev ? " repeated" : " goes backwards") +
                        " (previous " + check::fmt(t_prev) + ")");
    if (!first && rx < rx_prev)
      r.fail(col_rx, "reception time " + check::fmt(rx) + " goes backwards (previous " +
                         check::fmt(rx_prev) + ")");
    if (rx < t) r.fail(col_rx, "reception time " + check::fmt(rx) + " before the sample time " + check::fmt(t));
    first = false;
    t_prev = t;
    rx_prev = rx;
  }
};

/// Cell col as a finite number within the plausibility bound (core/plausible.hpp), else CsvError.
/// With CellRule::FiniteOrEmpty an empty cell is NaN (no value), as CsvReader::number gives it.
template <class R>
double bounded(const R& r, std::size_t col, double limit, const char* unit, CellRule rule = CellRule::Finite) {
  const double v = r.number(col, rule);
  if (rule == CellRule::FiniteOrEmpty && r.empty(col)) return v;
  if (const std::string why = plausible::why_not(v, limit, unit); !why.empty()) r.fail(col, why);
  return v;
}
template <class R> double time_cell(const R& r, std::size_t c) { return bounded(r, c, plausible::kTime_s, "s"); }
template <class R> Vec3 position(const R& r, std::size_t c) {
  return Vec3(bounded(r, c, plausible::kPosition_m, "m"), bounded(r, c + 1, plausible::kPosition_m, "m"),
              bounded(r, c + 2, plausible::kDown_m, "m"));
}
template <class R> Vec3 velocity(const R& r, std::size_t c) {
  return Vec3(bounded(r, c, plausible::kSpeed_mps, "m/s"), bounded(r, c + 1, plausible::kSpeed_mps, "m/s"),
              bounded(r, c + 2, plausible::kSpeed_mps, "m/s"));
}
template <class R> double angle(const R& r, std::size_t c) { return bounded(r, c, plausible::kAngle_rad, "rad"); }
template <class R> double speed(const R& r, std::size_t c, CellRule rule = CellRule::Finite) {
  return bounded(r, c, plausible::kSpeed_mps, "m/s", rule);
}

void read_ship_nav(const fs::path& file, Dataset& d) {
  // The trailing INS columns (roll_rad, pitch_rad) may be absent; the others are required.
  CsvReader<logfmt::kShipNavColumns.size()> r(file, logfmt::kShipNavColumns, false, true);
  for (std::size_t c = 0; c < logfmt::kShipNavRequiredColumns; ++c)
    if (!r.has_column(c)) throw CsvError(file.string(), 1, std::string(logfmt::kShipNavColumns[c]), "missing column in header");
  constexpr std::size_t kRoll = logfmt::kShipNavRequiredColumns, kPitch = kRoll + 1;
  if (r.has_column(kRoll) != r.has_column(kPitch)) {
    const std::size_t absent = r.has_column(kRoll) ? kPitch : kRoll;
    throw CsvError(file.string(), 1, std::string(logfmt::kShipNavColumns[absent]),
                   "missing column in header (roll_rad and pitch_rad come together, or neither)");
  }
  TimeCheck tc;
  while (r.next_row()) {
    stack::Received<stack::ShipNavSample> x;
    x.m.t_s = time_cell(r, 0);
    x.t_rx_s = time_cell(r, 1);
    tc(r, 0, 1, x.m.t_s, x.t_rx_s);
    // d_m and heading_rad may be empty (NaN: not available, e.g. NMEA without altitude/heading).
    x.m.p_W_m = Vec3(bounded(r, 2, plausible::kPosition_m, "m"), bounded(r, 3, plausible::kPosition_m, "m"),
                     bounded(r, 4, plausible::kDown_m, "m", CellRule::FiniteOrEmpty));
    x.m.v_W_mps = velocity(r, 5);
    x.m.heading_rad = bounded(r, 8, plausible::kAngle_rad, "rad", CellRule::FiniteOrEmpty);
    // The deck INS/MRU's attitude: empty cells (or no columns) = none, NaN.
    x.m.roll_rad = bounded(r, kRoll, plausible::kTilt_rad, "rad", CellRule::FiniteOrEmpty);
    x.m.pitch_rad = bounded(r, kPitch, plausible::kTilt_rad, "rad", CellRule::FiniteOrEmpty);
    d.ship_nav.push_back(x);
  }
}

void read_uav_nav(const fs::path& file, Dataset& d) {
  CsvReader<logfmt::kUavNavColumns.size()> r(file, logfmt::kUavNavColumns);
  TimeCheck tc;
  while (r.next_row()) {
    stack::Received<stack::UavNavSample> x;
    x.m.t_s = time_cell(r, 0);
    x.t_rx_s = time_cell(r, 1);
    tc(r, 0, 1, x.m.t_s, x.t_rx_s);
    x.m.p_W_m = position(r, 2);
    x.m.v_W_mps = velocity(r, 5);
    x.m.attitude_rad = Euler{angle(r, 8), angle(r, 9), angle(r, 10)};
    d.uav_nav.push_back(x);
  }
}

void read_detections(const fs::path& file, Dataset& d) {
  CsvReader<logfmt::kDetectionsColumns.size()> r(file, logfmt::kDetectionsColumns);
  TimeCheck tc;
  bool open = false;  // a frame is being filled
  bool empty_frame = false;
  while (r.next_row()) {
    const double t = time_cell(r, 0), rx = time_cell(r, 1);
    const long long id = r.integer(2);
    if (open && t == d.camera.back().m.t_s) {  // another row of the same frame
      if (rx != d.camera.back().t_rx_s) r.fail(1, "rows of one frame differ in reception time");
      if (empty_frame || id < 0) r.fail(2, "a frame with tag_id -1 (no tag) cannot have other rows");
    } else {
      tc(r, 0, 1, t, rx);
      stack::Received<stack::CameraFrame> f;
      f.t_rx_s = rx;
      f.m.t_s = t;
      d.camera.push_back(f);
      open = true;
      empty_frame = false;
    }
    auto& frame = d.camera.back().m;
    if (id == -1) {
      for (std::size_t c = 3; c < 11; ++c)
        if (!r.empty(c)) r.fail(c, "a row with tag_id -1 (no tag) must have empty corners");
      empty_frame = true;
      continue;
    }
    if (id < 0 || id >= 1000) r.fail(2, "tag id " + std::to_string(id) + " outside [0, 1000) (or -1: no tag)");
    for (int k = 0; k < frame.count; ++k)
      if (frame.detections[static_cast<std::size_t>(k)].id == id)
        r.fail(2, "tag id " + std::to_string(id) + " twice in one frame");
    if (frame.count >= pad::kMaxTags)
      r.fail(2, "more than " + std::to_string(pad::kMaxTags) + " tags in one frame");
    pad::Detection det;
    det.id = static_cast<int>(id);
    for (std::size_t k = 0; k < 4; ++k)
      det.corners_px[k] = Vec2(bounded(r, 3 + 2 * k, plausible::kPixel_px, "px"),
                               bounded(r, 4 + 2 * k, plausible::kPixel_px, "px"));
    frame.add(det);
  }
}

void read_truth(const fs::path& file, Dataset& d) {
  CsvReader<logfmt::kTruthColumns.size()> r(file, logfmt::kTruthColumns);
  double t_prev = 0.0;
  while (r.next_row()) {
    TruthRow x;
    x.t_s = time_cell(r, 0);
    if (!d.truth.empty() && !(x.t_s > t_prev)) r.fail(0, "time " + check::fmt(x.t_s) + " not increasing");
    t_prev = x.t_s;
    x.p_W_pad_m = position(r, 1);
    x.v_W_pad_mps = velocity(r, 4);
    x.deck_attitude_rad = Euler{angle(r, 7), angle(r, 8), angle(r, 9)};
    x.p_W_uav_m = position(r, 10);
    x.v_W_uav_mps = velocity(r, 13);
    x.uav_attitude_rad = Euler{angle(r, 16), angle(r, 17), angle(r, 18)};
    d.truth.push_back(x);
  }
}

void read_commands(const fs::path& file, Dataset& d) {
  CsvReader<logfmt::kCommandsColumns.size()> r(file, logfmt::kCommandsColumns);
  double t_prev = 0.0;
  while (r.next_row()) {
    LoggedCommand x;
    x.t_s = time_cell(r, 0);
    if (!d.commands.empty() && !(x.t_s > t_prev))
      r.fail(0, "time " + check::fmt(x.t_s) + (x.t_s == t_prev ? " repeated" : " goes backwards"));
    t_prev = x.t_s;
    const auto st = mission::parse_state(r.text(1));
    if (!st) r.fail(1, "unknown state '" + std::string(r.text(1)) + "'");
    x.state = *st;
    x.ibvs_level = static_cast<int>(r.integer(3));
    x.command_W = Vec4(speed(r, 4), speed(r, 5), speed(r, 6), bounded(r, 7, plausible::kRate_radps, "rad/s"));
    const auto est_m = [&](std::size_t c) { return bounded(r, c, plausible::kPosition_m, "m", CellRule::FiniteOrEmpty); };
    x.est_p_NE_m = Vec2(est_m(8), est_m(9));
    x.est_v_NE_mps = Vec2(speed(r, 10, CellRule::FiniteOrEmpty), speed(r, 11, CellRule::FiniteOrEmpty));
    d.commands.push_back(x);
  }
}

void read_events(const fs::path& file, Dataset& d) {
  CsvReader<logfmt::kEventsColumns.size()> r(file, logfmt::kEventsColumns);
  while (r.next_row()) {
    mission::TransitionRecord e{};
    e.t_s = time_cell(r, 0);
    if (!d.events.empty() && e.t_s < d.events.back().t_s) r.fail(0, "time goes backwards");
    const auto st = mission::parse_state(r.text(1));
    if (!st) r.fail(1, "unknown state '" + std::string(r.text(1)) + "'");
    const auto why = mission::parse_reason(r.text(2));
    if (!why) r.fail(2, "unknown reason '" + std::string(r.text(2)) + "'");
    e.state = *st;
    e.reason = *why;
    if (d.events.empty() && e.reason == mission::Reason::Start) d.start_state = e.state;
    d.events.push_back(e);
  }
}

void read_touchdown(const fs::path& file, Dataset& d) {
  std::ifstream f(file);
  nlohmann::json j;
  try {
    f >> j;
  } catch (const std::exception& e) {
    throw InputError(file.string() + ": not valid JSON: " + e.what());
  }
  if (!j.is_object()) throw InputError(file.string() + ": not a JSON object");
  // A number within its plausible range; `min` the smallest it may be (a distance is >= 0).
  const auto num = [&](const char* key, double limit, const char* unit, double min) {
    if (!j.contains(key)) return std::nan("");
    if (!j[key].is_number()) throw InputError(file.string() + ": '" + key + "' is not a number");
    const double v = j[key].get<double>();
    if (const std::string why = plausible::why_not(v, limit, unit); !why.empty())
      throw InputError(file.string() + ": '" + key + "' = " + why);
    if (v < min) throw InputError(file.string() + ": '" + key + "' = " + check::fmt(v) + ": allowed >= " + check::fmt(min));
    return v;
  };
  const double any = -std::numeric_limits<double>::infinity();
  TouchdownLog td;
  if (!j.contains("touchdown") || !j["touchdown"].is_boolean())
    throw InputError(file.string() + ": 'touchdown' (true/false) missing");
  td.touchdown = j["touchdown"].get<bool>();
  if (td.touchdown) {
    td.t_s = num("t_touchdown_s", plausible::kTime_s, "s", any);
    td.p_D_m = Vec2(num("touchdown_x_D_m", plausible::kPosition_m, "m", any),
                    num("touchdown_y_D_m", plausible::kPosition_m, "m", any));
    td.error_m = num("touchdown_error_m", plausible::kPosition_m, "m", 0.0);
    td.vz_rel_mps = num("vz_rel_mps", plausible::kSpeed_mps, "m/s", any);
  }
  d.touchdown = td;
}

}  // namespace

std::string stream_producer(std::string_view file) {
  if (file == logfmt::kShipNavFile)
    return "`ffibvs import nmea FILE --out DIR` or `ffibvs import px4 --uav LOG --ship SHIP_LOG --out DIR`";
  if (file == logfmt::kUavNavFile) return "`ffibvs import px4 --uav LOG.ulg --out DIR`";
  if (file == logfmt::kDetectionsFile)
    return "`ffibvs import detections FILE --out DIR`, or `ffibvs detect --images VIDEO --times times.csv --out "
           "DIR/detections.csv` (or replay --images)";
  return "";
}

std::vector<stack::Received<stack::CameraFrame>> read_detections_csv(const fs::path& file) {
  Dataset d;
  read_detections(file, d);
  return std::move(d.camera);
}

Dataset read_dataset(const fs::path& dir, bool require_detections) {
  return read_dataset(dir, DatasetNeeds{true, require_detections});
}

Dataset read_dataset(const fs::path& dir, const DatasetNeeds& needs) {
  if (!fs::is_directory(dir)) throw InputError(dir.string() + ": not a dataset directory");
  Dataset d;
  d.name = fs::path(dir).lexically_normal().filename().string();
  if (d.name.empty()) d.name = fs::path(dir).lexically_normal().parent_path().filename().string();
  const auto required = [&](std::string_view name) {
    const fs::path p = dir / name;
    if (!fs::exists(p)) {
      const std::string by = stream_producer(name);
      throw CsvError(p.string(), 0, "", "missing stream (required file" + (by.empty() ? "" : "; " + by + " writes it") + ")");
    }
    return p;
  };
  if (!fs::exists(dir / logfmt::kUavNavFile) && !fs::exists(dir / logfmt::kShipNavFile))
    throw InputError(dir.string() + ": no navigation stream to replay: neither " + std::string(logfmt::kShipNavFile) +
                     " (" + stream_producer(logfmt::kShipNavFile) + ") nor " + std::string(logfmt::kUavNavFile) + " (" +
                     stream_producer(logfmt::kUavNavFile) + ")");
  if (needs.uav_nav || fs::exists(dir / logfmt::kUavNavFile)) {
    read_uav_nav(required(logfmt::kUavNavFile), d);
    d.has_uav_nav = true;
  }
  if (needs.detections || fs::exists(dir / logfmt::kDetectionsFile)) {
    read_detections(required(logfmt::kDetectionsFile), d);
    d.has_detections = true;
  }
  if (fs::exists(dir / logfmt::kShipNavFile)) {
    d.has_ship_nav = true;
    read_ship_nav(dir / logfmt::kShipNavFile, d);
  }
  if (fs::exists(dir / logfmt::kTruthFile)) read_truth(dir / logfmt::kTruthFile, d);
  if (fs::exists(dir / logfmt::kCommandsFile)) read_commands(dir / logfmt::kCommandsFile, d);
  if (fs::exists(dir / logfmt::kEventsFile)) read_events(dir / logfmt::kEventsFile, d);
  if (fs::exists(dir / logfmt::kTouchdownFile)) read_touchdown(dir / logfmt::kTouchdownFile, d);
  return d;
}

}  // namespace ffibvs::io
