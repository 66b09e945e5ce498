#include "verbs/verb.hpp"

namespace ffibvs::tools {

Verb demo_verb();
Verb sim_verb();
Verb synth_verb();
Verb replay_verb();
Verb import_verb();
Verb tune_verb();
Verb report_verb();
Verb pad_verb();
Verb bands_verb();
Verb detect_verb();
Verb check_verb();
Verb faults_verb();
Verb merge_verb();
Verb sweep_verb();

std::vector<Verb> all_verbs() {
  return {demo_verb(),  sim_verb(),    synth_verb(), replay_verb(),
          import_verb(), tune_verb(),  report_verb(), pad_verb(),
          bands_verb(),  detect_verb(), check_verb(), faults_verb(),
          merge_verb(),  sweep_verb()};
}

}  // namespace ffibvs::tools
