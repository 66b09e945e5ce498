#include "verbs/verb.hpp"

namespace ffibvs::tools {

Verb demo_verb();
Verb check_verb();
Verb pad_verb();
Verb detect_verb();
Verb bands_verb();
Verb sim_verb();

std::vector<Verb> all_verbs() { return {demo_verb(), sim_verb(), check_verb(), pad_verb(), bands_verb(), detect_verb()}; }

}  // namespace ffibvs::tools
