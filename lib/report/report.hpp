#pragma once
/// \file report.hpp
/// `ffibvs report`: turns a run directory into REPORT_DIR/report.md with PNG figures. The C++
/// side detects what the directory holds, writes the small inputs the plot scripts need (pad
/// layout CSV, context JSON), runs scripts/plots/report_plots.py with the Python found by
/// find_python(), and assembles the Markdown from the run's summary and the scripts' figure
/// manifest (figures.json). docs/report.md describes the figures.

#include <filesystem>
#include <string>
#include <vector>

#include "report/python.hpp"

namespace ffibvs::report {

/// What a run directory holds.
enum class RunKind {
  Sim,      ///< `ffibvs sim` output: summary.json + runs.csv (+ run_XXXX/ datasets)
  Dataset,  ///< one dataset directory: meta.json + commands.csv (docs/log-format.md)
  Replay,   ///< one log's `ffibvs replay` output: replay.csv (+ scores.json)
  Tune,     ///< `ffibvs tune` output: report.json + trace.csv
  Sweep,    ///< `ffibvs sweep` output: sweep.json (+ cell_NNNN/ Monte Carlos); heat maps, docs/sweep.md
  Unknown,
};

/// "sim", "dataset", "replay", "tune", "sweep", "unknown".
const char* to_string(RunKind k);

/// Looks at the marker files of `dir` (see RunKind); Unknown when none match or dir is missing.
RunKind detect_run_kind(const std::filesystem::path& dir);

/// The paper's simulation results (10 runs, sea state 4, ship at 10 kn), shown beside ours.
struct PaperNumbers {
  static constexpr double kTouchdownMean_m = 0.52;
  static constexpr double kTouchdownStd_m = 0.15;
  static constexpr double kTouchdownMax_m = 0.77;
  static constexpr double kShipSpeed_mps = 5.14;
  static constexpr int kRuns = 10;
  static constexpr int kSeaState = 4;
};

/// What to report on and where.
struct ReportOptions {
  std::filesystem::path run_dir;    ///< the run directory
  std::filesystem::path out_dir;    ///< where report.md goes; empty = run_dir/report
  std::filesystem::path plots_dir;  ///< the plot scripts; empty = default_plots_dir()
  std::string dataset;              ///< sim: recorded run to detail (e.g. "run_0002"); empty = first
  bool force = false;               ///< replace what an earlier report wrote in out_dir (io::OutputDir)
};

/// One figure of the report, as listed by the plot script's manifest.
struct ReportFigure {
  std::string file;     ///< PNG file name, relative to the report directory
  std::string section;  ///< report section it belongs to
  std::string title;
  std::string caption;
  int width_px = 0;
  int height_px = 0;
};

/// What write_report produced.
struct ReportResult {
  RunKind kind = RunKind::Unknown;
  std::filesystem::path markdown;      ///< REPORT_DIR/report.md
  std::vector<ReportFigure> figures;   ///< every PNG written, in report order
  bool paper_scenario = false;         ///< the paper's numbers were shown beside ours
};

/// The claimed success rates the report of a campaign gives the runs needed for.
inline constexpr double kReportedClaims[] = {0.90, 0.95, 0.99, 0.995, 0.999};

/// The "What these runs support" section of a campaign's report (Markdown): the one-sided 97.5 %
/// lower bound of the success rate (the 95 % Clopper–Pearson interval's low end) and, for each of
/// kReportedClaims, the runs needed to show it with 0, 1 and 5 failures (stats::runs_needed).
/// Empty when runs <= 0 or successes is not in [0, runs].
std::string rate_claims_markdown(int successes, int runs);

/// The repository's scripts/plots directory (compiled in from the source tree).
std::filesystem::path default_plots_dir();

/// Writes the report of `o.run_dir` with the interpreter `python` into out_dir under the output
/// policy of every verb (io::OutputDir "report", marker report.md; docs/verbs.md): a non-empty
/// out_dir is refused unless o.force. Throws InputError for a
/// directory that is not a run (or a replay batch: report one log's directory), std::runtime_error (with the
/// script's name, exit status and stderr) when a plot script fails.
ReportResult write_report(const ReportOptions& o, const PythonFound& python);

}  // namespace ffibvs::report
