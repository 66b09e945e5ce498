// ffibvs: the command-line front door. Each verb lives in tools/verbs/; this file only dispatches
// and turns errors into messages and exit codes (docs/verbs.md, "Exit codes"): bad usage, input
// or output path 2; any other failure 1.

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include "core/error.hpp"
#include "verbs/verb.hpp"

int main(int argc, char** argv) {
  using namespace ffibvs::tools;
  // Video files are read by OpenCV's FFmpeg backend, quietly: a file that is not a video gives
  // our one-line error, not FFmpeg's log and GStreamer's exceptions (docs/verbs.md, "Messages").
  // A value the user set is kept.
  setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);  // AV_LOG_QUIET
  setenv("OPENCV_VIDEOIO_PRIORITY_GSTREAMER", "0", 0);
  CLI::App app{"ffibvs " FFIBVS_VERSION
               ": vision-based autonomous landing of multirotors on a moving ship deck "
               "(FF-IBVS, constant-crackle Kalman filters, landing state machine)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(FFIBVS_VERSION));
  std::function<int()> action;
  for (const Verb& v : all_verbs()) {
    auto run = v.add(app);
    app.get_subcommand(v.name)->callback([&action, run] { action = run; });
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitBadInput;
  }
  try {
    return action ? action() : kExitBadInput;
  } catch (const ffibvs::InputError& e) {
    std::cerr << "ffibvs: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {  // InvalidParameter: an option or a value out of range
    std::cerr << "ffibvs: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::filesystem::filesystem_error& e) {  // a path that cannot be read or written
    std::cerr << "ffibvs: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "ffibvs: error: " << e.what() << "\n";
    return kExitFailure;
  }
}
