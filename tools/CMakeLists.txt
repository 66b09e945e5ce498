# The front door: build/bin/ffibvs with one subcommand per verb (tools/verbs/*.cpp).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
# Verbs built into ffibvs.
# Every verbs/*.cpp is a verb (or verbs.cpp, the registry); verbs.cpp lists them in --help order.
file(GLOB FFIBVS_VERB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/verbs/*.cpp)
add_executable(ffibvs ffibvs.cpp ${FFIBVS_VERB_SOURCES})
target_include_directories(ffibvs PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ffibvs PRIVATE ffibvs_io ffibvs_sim ffibvs_vision ffibvs_campaign $<TARGET_NAME_IF_EXISTS:ffibvs_replay> $<TARGET_NAME_IF_EXISTS:ffibvs_tune> $<TARGET_NAME_IF_EXISTS:ffibvs_report> CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads ffibvs_warnings)
target_compile_definitions(ffibvs PRIVATE FFIBVS_VERSION="${PROJECT_VERSION}")
