#pragma once
/// \file params_io.hpp
/// Reads the parameter structs of the library from a Config (docs/config.md lists every key).
/// Absent keys keep the struct's default; each reader validates what it read, so errors carry
/// the file, the line, the key, the value and the allowed range.

#include "io/config.hpp"
#include "sim/kinematic_loop.hpp"
#include "stack/landing_stack.hpp"

namespace ffibvs::io {

/// [camera], [ibvs], [ibvs.levelN], [estimator], [mission], [stack], [pad].
stack::StackParams read_stack_params(const Config& c);
/// [scenario] for the kinematic closed loop (ship, start, sensors, vehicle).
sim::KinematicScenario read_kinematic_scenario(const Config& c);

}  // namespace ffibvs::io
