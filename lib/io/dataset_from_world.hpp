#pragma once
/// \file dataset_from_world.hpp
/// An in-memory simulated run (sim::WorldRecord) as a dataset (io::Dataset,
/// formats/dataset_reader.hpp), so replay and tuning need no files. Here, not in lib/formats,
/// because it needs the simulator's types (lib/formats does not link ffibvs_sim).

#include <string>

#include "formats/dataset_reader.hpp"
#include "sim/world.hpp"

namespace ffibvs::io {

/// The same dataset from an in-memory run: measurements with t_rx_s = their reception time
/// (sim::Delivered::t_rx_s, as the dataset writer records them), truth from the ticks, commands from the ticks' steps, events
/// from the transitions, touchdown from `outcome` when given.
Dataset dataset_from_world(const sim::WorldRecord& rec, const sim::WorldOutcome* outcome = nullptr,
                           std::string name = "sim");

}  // namespace ffibvs::io
