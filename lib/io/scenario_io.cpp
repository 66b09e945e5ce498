#include "io/scenario_io.hpp"

#include <string>

#include "io/internal/config_read.hpp"
#include "io/params_io.hpp"
#include "io/world_io.hpp"
#include "vision/aruco.hpp"

namespace ffibvs::io {

namespace {

using internal::read;

VisionParams read_vision(const Config& c, const pad::PadLayout& pad) {
  VisionParams v;
  c.validated([&] { vision::validate_pad_for_aruco(pad, "pad"); });
  const std::string d = "vision.detector.";
  auto& dp = v.detector;
  read(c, d + "refine_window_cells", dp.refine_window_cells);
  read(c, d + "refine_window_min_px", dp.refine_window_min_px);
  read(c, d + "refine_window_max_px", dp.refine_window_max_px);
  read(c, d + "refine_max_iterations", dp.refine_max_iterations);
  read(c, d + "refine_epsilon_px", dp.refine_epsilon_px);
  read(c, d + "roi_margin_sides", dp.roi_margin_sides);
  read(c, d + "roi_margin_px", dp.roi_margin_px);
  read(c, d + "decimation_target_px", dp.decimation_target_px);
  read(c, d + "max_decimation", dp.max_decimation);
  read(c, d + "tune_thresholds", dp.tune_thresholds);
  read(c, d + "threshold_window_cells", dp.threshold_window_cells);
  read(c, d + "expect_min_side_px", dp.expect_min_side_px);
  read(c, d + "fallback_full", dp.fallback_full);
  c.validated([&] { dp.validate("vision.detector"); });
  const std::string r = "vision.render.";
  auto& rp = v.render;
  read(c, r + "exposure", rp.exposure);
  read(c, r + "white_level", rp.white_level);
  read(c, r + "ink_reflectance", rp.ink_reflectance);
  read(c, r + "deck_reflectance", rp.deck_reflectance);
  read(c, r + "deck_contrast", rp.deck_contrast);
  read(c, r + "sea_reflectance", rp.sea_reflectance);
  read(c, r + "sky_reflectance", rp.sky_reflectance);
  read(c, r + "deck_half_size_m", rp.deck_half_size_m);
  read(c, r + "deck_texel_m", rp.deck_texel_m);
  read(c, r + "board_margin_m", rp.board_margin_m);
  read(c, r + "blur_sigma_px", rp.blur_sigma_px);
  read(c, r + "noise_sigma", rp.noise_sigma);
  read(c, r + "supersample", rp.supersample);
  int seed = static_cast<int>(rp.texture_seed);
  read(c, r + "texture_seed", seed);
  if (seed < 0) c.fail(r + "texture_seed", std::to_string(seed) + ": allowed [0, 2^31)");
  rp.texture_seed = static_cast<std::uint64_t>(seed);
  c.validated([&] { rp.validate("vision.render"); });
  const std::string b = "vision.bands.";
  read(c, b + "min_tag_px", v.bands.min_tag_px);
  read(c, b + "border_px", v.bands.border_px);
  read(c, b + "quiet_cells", v.bands.quiet_cells);
  v.bands.cells = vision::marker_cells(*vision::dictionary_from_name(pad.dictionary));
  c.validated([&] { v.bands.validate("vision.bands"); });
  read(c, "vision.print.margin_m", v.print.margin_m);
  read(c, "vision.print.dpi", v.print.dpi);
  c.validated([&] { v.print.validate("vision.print"); });
  return v;
}

DemoParams read_demo(const Config& c) {
  DemoParams d;
  read(c, "demo.runs", d.runs);
  int seed = static_cast<int>(d.seed);
  read(c, "demo.seed", seed);
  d.seed = seed;
  c.validated([&] { d.validate("demo"); });
  return d;
}

std::vector<mission::State> read_states(const Config& c, const std::string& key) {
  std::vector<mission::State> out;
  if (!c.has(key)) return out;
  for (std::size_t i = 0, n = c.array_size(key); i < n; ++i) {
    const std::string s = c.string(key + "[" + std::to_string(i) + "]", "");
    const auto st = mission::parse_state(s);
    if (!st) c.fail(key, "\"" + s + "\": allowed Rendezvous, Ibvs1, Ibvs2, Ibvs3, Hold, Rising, Landing");
    out.push_back(*st);
  }
  return out;
}

FaultTable read_fault(const Config& c) {
  FaultTable f;
  f.name = c.string("fault.name", "");
  f.description = c.string("fault.description", "");
  f.behaviour = c.string("fault.behaviour", "");
  f.limitation = c.string("fault.limitation", "");
  f.expect = read_fault_expectations(c);
  return f;
}

}  // namespace

void DemoParams::validate(std::string_view prefix) const {
  if (runs < 1 || runs > 100000)
    throw InvalidParameter(check::join_key(prefix, "runs"), std::to_string(runs), "[1, 100000]");
  if (seed < 0 || seed > 2147483647)
    throw InvalidParameter(check::join_key(prefix, "seed"), std::to_string(seed), "[0, 2^31)");
}

void FaultExpectations::validate(std::string_view prefix) const {
  check::closed(prefix, "min_success_rate", min_success_rate, 0.0, 1.0);
  check::closed(prefix, "min_touchdown_rate", min_touchdown_rate, 0.0, 1.0);
  check::closed(prefix, "max_timeout_rate", max_timeout_rate, 0.0, 1.0);
  if (!(max_error_mean_m > 0.0))
    throw InvalidParameter(check::join_key(prefix, "max_error_mean_m"), check::fmt(max_error_mean_m), "> 0");
  check::closed(prefix, "min_armed_fraction", min_armed_fraction, 0.0, 1.0);
  check::closed(prefix, "must_visit_fraction", must_visit_fraction, 0.0, 1.0);
  check::closed(prefix, "min_reset_fraction", min_reset_fraction, 0.0, 1.0);
  check::closed(prefix, "max_reset_fraction", max_reset_fraction, 0.0, 1.0);
}

FaultExpectations read_fault_expectations(const Config& c) {
  FaultExpectations e;
  const std::string x = "fault.expect.";
  e.min_success_rate = c.number(x + "min_success_rate", e.min_success_rate);
  e.min_touchdown_rate = c.number(x + "min_touchdown_rate", e.min_touchdown_rate);
  e.max_timeout_rate = c.number(x + "max_timeout_rate", e.max_timeout_rate);
  e.max_error_mean_m = c.number(x + "max_error_mean_m", e.max_error_mean_m);
  e.min_armed_fraction = c.number(x + "min_armed_fraction", e.min_armed_fraction);
  e.must_visit = read_states(c, x + "must_visit");
  e.must_not_visit = read_states(c, x + "must_not_visit");
  e.must_visit_fraction = c.number(x + "must_visit_fraction", e.must_visit_fraction);
  e.min_reset_fraction = c.number(x + "min_reset_fraction", e.min_reset_fraction);
  e.max_reset_fraction = c.number(x + "max_reset_fraction", e.max_reset_fraction);
  e.no_nan_commands = c.boolean(x + "no_nan_commands", e.no_nan_commands);
  c.validated([&] { e.validate("fault.expect"); });
  return e;
}

ScenarioConfig read_scenario_config(const Config& c, const ScenarioReadOptions& options) {
  if (c.has("tune"))
    throw ConfigError(c.where("tune") + ": [tune]: this is a tune config (docs/tune.md), read by ffibvs tune "
                      "(and ffibvs check); other verbs take the scenario config its tune.config names");
  ScenarioConfig s;
  s.stack = read_stack_params(c);
  s.world = read_world_params(c, options.load_ship_track);
  s.kinematic = read_kinematic_scenario(c);
  s.vision = read_vision(c, s.stack.pad);
  s.demo = read_demo(c);
  if (c.has("fault")) s.fault = read_fault(c);
  c.reject_unknown();
  return s;
}

}  // namespace ffibvs::io
