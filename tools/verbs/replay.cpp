// ffibvs replay: placeholder registered so the verb list is fixed; its owner replaces this file.
#include <iostream>

#include "verbs/verb.hpp"

namespace ffibvs::tools {

Verb replay_verb() {
  return {"replay", [](CLI::App& app) -> std::function<int()> {
            app.add_subcommand("replay", "(not built yet)");
            return [] {
              std::cerr << "ffibvs replay: not implemented in this build\n";
              return kExitFailure;
            };
          }};
}

}  // namespace ffibvs::tools
