# The front door: build/bin/ffibvs with one subcommand per verb (tools/verbs/*.cpp).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
# Verbs built into ffibvs (pad, bands, detect join when lib/vision is enabled in lib/CMakeLists.txt).
set(FFIBVS_VERB_SOURCES verbs/verbs.cpp verbs/demo.cpp verbs/check.cpp verbs/sim.cpp)
add_executable(ffibvs ffibvs.cpp ${FFIBVS_VERB_SOURCES})
target_include_directories(ffibvs PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ffibvs PRIVATE ffibvs_io ffibvs_sim CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads ffibvs_warnings)
target_compile_definitions(ffibvs PRIVATE FFIBVS_VERSION="${PROJECT_VERSION}")
