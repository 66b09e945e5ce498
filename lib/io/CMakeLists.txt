find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
# The simulator's and the verbs' files: configs, scenario / world / params, traces, Monte Carlo
# results, the dataset writer and dataset_from_world (they need sim::WorldRecord). The formats
# that need no simulator are lib/formats (ffibvs_formats).
add_library(ffibvs_io STATIC config.cpp params_io.cpp trace_io.cpp dataset_writer.cpp world_io.cpp monte_carlo_io.cpp
            dataset_from_world.cpp scenario_io.cpp)
target_link_libraries(ffibvs_io PUBLIC ffibvs_core ffibvs_formats ffibvs_stack ffibvs_sim ffibvs_vision
                      PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
