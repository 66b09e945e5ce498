find_package(nlohmann_json REQUIRED)
add_library(ffibvs_report STATIC subprocess.cpp python.cpp report.cpp)
target_link_libraries(ffibvs_report PUBLIC ffibvs_core ffibvs_stats ffibvs_io ffibvs_sim
                      PRIVATE nlohmann_json::nlohmann_json ffibvs_warnings)
target_compile_definitions(ffibvs_report PRIVATE FFIBVS_PLOTS_DIR="${PROJECT_SOURCE_DIR}/scripts/plots")
