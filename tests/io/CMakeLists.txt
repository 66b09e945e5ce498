ffibvs_add_test(test_io SOURCES config_test.cpp params_io_test.cpp scenario_io_test.cpp LIBS ffibvs_io)
target_compile_definitions(test_io PRIVATE FFIBVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The simulator's files: configs, ship tracks (model C), datasets, synth (docs/log-format.md).
find_package(nlohmann_json REQUIRED)
ffibvs_add_test(test_io_world SOURCES world_io_test.cpp LIBS ffibvs_io nlohmann_json::nlohmann_json)
target_compile_definitions(test_io_world PRIVATE FFIBVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
