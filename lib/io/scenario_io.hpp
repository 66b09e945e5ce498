#pragma once
/// \file scenario_io.hpp
/// The one schema of a scenario config (docs/config.md; docs/verbs.md, "One config"): every table
/// any verb reads, read and validated with the using verb's own rules, and every other key
/// refused. Every verb that takes a scenario config (sim, synth, replay, tune's scenarios, pad,
/// bands, detect, demo, faults, check) reads it through read_scenario_config(), so each accepts
/// any valid config, whatever tables it uses itself, and each refuses the same keys with file,
/// line and key.
///
/// Tables: [camera], [ibvs*], [estimator*], [mission*], [stack*], [pad] (read_stack_params);
/// [world*] (read_world_params); [scenario*] (read_kinematic_scenario); [vision.*] (this file);
/// [demo]; [fault] and [fault.expect] (a fault config, docs/faults.md). A [tune] table makes the
/// file a tune config (docs/tune.md), which is refused here with a message saying so.

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "io/config.hpp"
#include "mission/landing_state_machine.hpp"
#include "sim/kinematic_loop.hpp"
#include "sim/world.hpp"
#include "stack/landing_stack.hpp"
#include "vision/bands.hpp"
#include "vision/detector.hpp"
#include "vision/pad_print.hpp"
#include "vision/renderer.hpp"

namespace ffibvs::io {

/// [vision.*]: the image front end (docs/vision.md).
struct VisionParams {
  vision::DetectorParams detector;  ///< [vision.detector]
  vision::RenderParams render;      ///< [vision.render]
  vision::BandParams bands;         ///< [vision.bands] (cells from the pad's dictionary)
  vision::PrintParams print;        ///< [vision.print]
};

/// [demo]: the kinematic demo's defaults (`ffibvs demo`).
struct DemoParams {
  int runs = 10;           ///< landings, in [1, 100000]
  std::int64_t seed = 1;   ///< seed of the first run, in [0, 2^31)
  /// Throws InvalidParameter naming prefix + ".runs" / ".seed".
  void validate(std::string_view prefix) const;
};

/// [fault.expect]: what must hold over a fault's Monte Carlo (docs/faults.md). Every field is
/// optional in the config; the defaults check nothing, except no_nan_commands. Rates are over
/// all runs, fractions of states and resets over the armed runs.
struct FaultExpectations {
  double min_success_rate = 0.0;    ///< successes / runs >= this, in [0, 1]
  double min_touchdown_rate = 0.0;  ///< touchdowns / runs >= this, in [0, 1]
  double max_timeout_rate = 1.0;    ///< timeouts / runs <= this, in [0, 1]
  /// Mean touchdown error over the touchdowns <= this [m], > 0 (+inf: no check).
  double max_error_mean_m = std::numeric_limits<double>::infinity();
  double min_armed_fraction = 0.0;  ///< armed runs / runs >= this, in [0, 1]
  std::vector<mission::State> must_visit;      ///< each entered in >= must_visit_fraction of the armed runs
  std::vector<mission::State> must_not_visit;  ///< entered by no armed run
  double must_visit_fraction = 1.0;            ///< in [0, 1]
  double min_reset_fraction = 0.0;  ///< armed runs with a reset to Rendezvous >= this, in [0, 1]
  double max_reset_fraction = 1.0;  ///< ... <= this, in [0, 1]
  bool no_nan_commands = true;      ///< no tick of any run commands a NaN/Inf

  /// Throws InvalidParameter naming prefix + "." + field for a value outside its range.
  void validate(std::string_view prefix) const;
};

/// [fault]: what a fault config's fault is and what must hold (docs/faults.md).
struct FaultTable {
  std::string name;         ///< "" when absent (the fault matrix then uses the file's stem)
  std::string description;  ///< what the fault is
  std::string behaviour;    ///< what the paper prescribes / what should happen
  std::string limitation;   ///< where the measured behaviour falls short ("" none)
  FaultExpectations expect;
};

/// Everything a scenario config holds, validated.
struct ScenarioConfig {
  stack::StackParams stack;
  sim::WorldParams world;
  sim::KinematicScenario kinematic;  ///< [scenario]
  VisionParams vision;
  DemoParams demo;
  std::optional<FaultTable> fault;   ///< present when the file has a [fault] table
};

/// How read_scenario_config treats the parts that reach outside the file.
struct ScenarioReadOptions {
  /// Load world.ship_c.file (model C's track) relative to the config's directory. false: only
  /// its type is checked (a config stored in a dataset's meta.json, away from its track).
  bool load_ship_track = true;
};

/// Reads every table (see the file comment) with the readers the verbs use, then refuses every
/// key none of them read (Config::reject_unknown). Throws ConfigError naming the file, the line
/// and the key.
ScenarioConfig read_scenario_config(const Config& c, const ScenarioReadOptions& options = {});

/// Reads [fault.expect] of c (every key optional). Throws ConfigError naming file, line, key.
FaultExpectations read_fault_expectations(const Config& c);

}  // namespace ffibvs::io
