find_package(nlohmann_json REQUIRED)
add_library(ffibvs_replay STATIC replay.cpp replay_io.cpp settings.cpp)
target_link_libraries(ffibvs_replay PUBLIC ffibvs_io ffibvs_stack PRIVATE nlohmann_json::nlohmann_json)
