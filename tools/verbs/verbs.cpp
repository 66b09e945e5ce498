#include "verbs/verb.hpp"

namespace ffibvs::tools {

Verb demo_verb();
Verb sim_verb();
Verb check_verb();

// pad, bands and detect (tools/verbs/{pad,bands,detect}.cpp) are registered here once the vision
// library (lib/vision) is enabled in the build.
std::vector<Verb> all_verbs() { return {demo_verb(), sim_verb(), check_verb()}; }

}  // namespace ffibvs::tools
