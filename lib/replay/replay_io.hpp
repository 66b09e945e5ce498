#pragma once
/// \file replay_io.hpp
/// Text forms of a replay: the per-step CSV (columns: io::logfmt::kReplayColumns, docs/replay.md),
/// scores.json, the batch CSV (one row per log) and the console table. Strings only: the caller
/// writes them (atomically, io::write_file_atomic).

#include <string>
#include <vector>

#include "replay/replay.hpp"

namespace ffibvs::replay {

/// replay.csv: header + one row per step; numbers printed with 17 significant digits, empty
/// cells where a value is not available.
std::string replay_csv(const ReplayResult& r);

/// scores.json of one log (an object), or of several (an array of objects, in order).
std::string scores_json(const std::vector<Scores>& s);

/// batch.csv: header (kBatchColumns) + one row per log.
std::string batch_csv(const std::vector<Scores>& s);

/// A fixed-width console table, one line per log.
std::string scores_table(const std::vector<Scores>& s);

/// The sub-directory names of a batch replay's outputs, one per log, all distinct: the first log
/// of a name keeps it; a later one gets the first NAME_k (k = 2, 3, ...) that no log's own name
/// and no earlier choice uses (so A/run, B/run, C/run_2 give run, run_3, run_2). An empty name
/// counts as "log".
std::vector<std::string> batch_dir_names(const std::vector<std::string>& names);

/// Column names of batch.csv, in order.
const std::vector<std::string>& batch_columns();

}  // namespace ffibvs::replay
