#pragma once
/// \file world_io.hpp
/// Reads the simulated world of `ffibvs sim` from a Config ([world] and below; docs/config.md).

#include "io/config.hpp"
#include "sim/world.hpp"

namespace ffibvs::io {

/// [world], [world.ship_a], [world.ship_b], [world.uav], [world.wind], [world.ship_nav],
/// [world.link], [world.uav_nav], [world.camera], [world.cvode], [world.success].
sim::WorldParams read_world_params(const Config& c);

}  // namespace ffibvs::io
