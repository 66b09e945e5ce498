# The fault matrix (lib/campaign, docs/faults.md): schema, arming, expectation engine, reports.
find_package(nlohmann_json REQUIRED)
ffibvs_add_test(test_campaign SOURCES fault_matrix_test.cpp LIBS ffibvs_campaign nlohmann_json::nlohmann_json)
target_compile_definitions(test_campaign PRIVATE FFIBVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Deterministic shards of ffibvs sim and their merge (lib/campaign/shard.hpp): tests/tools runs the binary.
ffibvs_add_test(test_campaign_shard SOURCES shard_test.cpp LIBS ffibvs_campaign nlohmann_json::nlohmann_json)
target_compile_definitions(test_campaign_shard PRIVATE FFIBVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
