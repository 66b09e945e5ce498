#pragma once
/// \file synth.hpp
/// Ship motion and ship sensor logs without a UAV (`ffibvs synth`), e.g. for estimator studies:
/// the world's ship (model A, B or C, WorldParams), its GPS/INS at the pad (ShipNavParams), the
/// ship -> UAV link (LinkParams) and the ground truth, over a given duration.
///
/// The ship GPS/INS errors, the link losses and the delivery times follow exactly the world's
/// rules and random streams (world.hpp, docs/simulator.md): for models A and C, synth with seed s
/// produces the same ship_nav samples as run_world with seed s, up to the end of the shorter run.
/// (Model B's ship is integrated on its own here, so its truth differs from the world's
/// embedded integration by the integration tolerance.)

#include <cstdint>
#include <string_view>
#include <vector>

#include "sim/world.hpp"

namespace ffibvs::sim {

/// What `ffibvs synth` simulates.
struct SynthParams {
  double duration_s = 300.0;      ///< Simulated duration [s] (samples with t <= duration_s).
  double truth_rate_hz = 10.0;    ///< Rate of the truth rows and of the ship track [Hz].
  void validate(std::string_view prefix) const;
};

/// One truth sample: the ship's motion centre and the deck (pad) at t.
struct SynthTruth {
  double t_s = 0.0;
  ShipState ship;
  DeckState deck;
};

/// The synthetic logs: ship GPS/INS samples as delivered (t_rx_s = t_s + GPS + link latency,
/// t_delivered_s the first control tick at or after it; lost and dropped-out samples absent) and
/// the truth.
struct SynthRecord {
  std::vector<Delivered<stack::ShipNavSample>> ship_nav;
  std::vector<SynthTruth> truth;
};

/// Runs the ship and its sensors for s.duration_s with seed `seed` (streams as run_world's).
/// Throws InvalidParameter for bad parameters (prefixes "world" and "synth"); model C's track
/// must cover the duration.
SynthRecord run_synth(const WorldParams& world, const SynthParams& s, std::uint64_t seed);

}  // namespace ffibvs::sim
