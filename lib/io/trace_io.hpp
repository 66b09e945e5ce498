#pragma once
/// \file trace_io.hpp
/// Writes a kinematic closed-loop trace as CSV (columns in docs/log-format.md).

#include <filesystem>
#include <vector>

#include "sim/kinematic_loop.hpp"

namespace ffibvs::io {

/// Writes `trace` to `file` through a temporary name renamed on success, so an interrupted
/// write never leaves a file that looks complete. Throws InputError when the file cannot be written.
void write_kinematic_trace(const std::filesystem::path& file,
                           const std::vector<sim::KinematicSample>& trace);

}  // namespace ffibvs::io
