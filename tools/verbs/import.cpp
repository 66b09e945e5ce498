// ffibvs import: placeholder registered so the verb list is fixed; its owner replaces this file.
#include <iostream>

#include "verbs/verb.hpp"

namespace ffibvs::tools {

Verb import_verb() {
  return {"import", [](CLI::App& app) -> std::function<int()> {
            app.add_subcommand("import", "(not built yet)");
            return [] {
              std::cerr << "ffibvs import: not implemented in this build\n";
              return kExitFailure;
            };
          }};
}

}  // namespace ffibvs::tools
