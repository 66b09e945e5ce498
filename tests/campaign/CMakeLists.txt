# The fault matrix (lib/campaign, docs/faults.md): schema, arming, expectation engine, reports.
find_package(nlohmann_json REQUIRED)
ffibvs_add_test(test_campaign SOURCES fault_matrix_test.cpp LIBS ffibvs_campaign nlohmann_json::nlohmann_json)
target_compile_definitions(test_campaign PRIVATE FFIBVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
