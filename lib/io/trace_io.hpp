#pragma once
/// \file trace_io.hpp
/// A kinematic closed-loop trace as CSV (columns in docs/log-format.md).

#include <string>
#include <vector>

#include "sim/kinematic_loop.hpp"

namespace ffibvs::io {

/// The trace as CSV text, one row per control tick (written by io::OutputFiles, atomically).
std::string kinematic_trace_csv(const std::vector<sim::KinematicSample>& trace);

}  // namespace ffibvs::io
