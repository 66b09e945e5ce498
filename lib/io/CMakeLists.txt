find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
add_library(ffibvs_io STATIC config.cpp params_io.cpp trace_io.cpp dataset_writer.cpp world_io.cpp monte_carlo_io.cpp
            csv_reader.cpp dataset_reader.cpp importers.cpp
            output_dir.cpp scenario_io.cpp)
target_link_libraries(ffibvs_io PUBLIC ffibvs_core ffibvs_stack ffibvs_sim ffibvs_vision
                      PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
# The native ULog reader (docs/ulog.md): self-contained, core and the standard library only.
target_sources(ffibvs_io PRIVATE ulog.cpp)
