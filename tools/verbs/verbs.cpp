#include "verbs/verb.hpp"

namespace ffibvs::tools {

Verb demo_verb();
Verb check_verb();

std::vector<Verb> all_verbs() { return {demo_verb(), check_verb()}; }

}  // namespace ffibvs::tools
