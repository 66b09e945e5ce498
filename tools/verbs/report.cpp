// ffibvs report: a Markdown report with PNG figures of a run directory (sim output or one
// dataset), rendered by scripts/plots with a Python that has matplotlib (docs/report.md).

#include <cstdio>
#include <cstdlib>

#include "report/python.hpp"
#include "report/report.hpp"
#include "verbs/verb.hpp"

namespace ffibvs::tools {

Verb report_verb() {
  return {"report", [](CLI::App& app) -> std::function<int()> {
            auto* cmd = app.add_subcommand(
                "report", "Markdown report with PNG figures (the paper's Figs. 10-13, state timeline, "
                          "velocity with 2 sigma, NIS, Monte-Carlo histograms) of a run directory");
            struct Opts {
              std::string run_dir, out, python, plots, dataset;
              bool force = false;
            };
            auto o = std::make_shared<Opts>();
            cmd->add_option("run_dir", o->run_dir, "run directory: `ffibvs sim` output or one dataset")->required();
            cmd->add_option("--out,-o", o->out, "report directory (default RUN_DIR/report; docs/verbs.md, \"Outputs\")");
            cmd->add_option("--python", o->python,
                            "Python interpreter with matplotlib and numpy (default: $FFIBVS_PYTHON, else "
                            "python3 on PATH, else /usr/bin/python3, the first that imports both)");
            cmd->add_option("--dataset", o->dataset, "sim output: the recorded run to detail (default: the first)");
            cmd->add_flag("--force", o->force, "replace what an earlier ffibvs report wrote in the report directory");
            cmd->add_option("--plots", o->plots, "directory of the plot scripts (default: the repository's scripts/plots)");
            return [o] {
              const auto env = [](const char* name) {
                const char* v = std::getenv(name);
                return std::string(v ? v : "");
              };
              const report::PythonFound py =
                  report::require_python({o->python, env("FFIBVS_PYTHON"), env("PATH")});
              report::ReportOptions ro;
              ro.run_dir = o->run_dir;
              ro.out_dir = o->out;
              ro.plots_dir = o->plots;
              ro.dataset = o->dataset;
              ro.force = o->force;
              const report::ReportResult r = report::write_report(ro, py);
              std::fprintf(stderr, "ffibvs report: %s run, %zu figures, with %s (%s)\n", report::to_string(r.kind),
                           r.figures.size(), py.path.c_str(), py.origin.c_str());
              std::printf("report: %s\n", r.markdown.string().c_str());
              return kExitOk;
            };
          }};
}

}  // namespace ffibvs::tools
