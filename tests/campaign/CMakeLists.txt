# The fault matrix (lib/campaign, docs/faults.md): schema, arming, expectation engine, reports.
find_package(nlohmann_json REQUIRED)
ffibvs_add_test(test_campaign SOURCES fault_matrix_test.cpp LIBS ffibvs_campaign nlohmann_json::nlohmann_json)
target_compile_definitions(test_campaign PRIVATE FFIBVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Deterministic shards of ffibvs sim and their merge (lib/campaign/shard.hpp): tests/tools runs the binary.
ffibvs_add_test(test_campaign_shard SOURCES shard_test.cpp LIBS ffibvs_campaign nlohmann_json::nlohmann_json)
target_compile_definitions(test_campaign_shard PRIVATE FFIBVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Sweeps (lib/campaign/sweep.hpp, docs/sweep.md): expansion, refusals, the Slurm task mapping (the
# emitted bash run with a stub ffibvs), and a local `ffibvs sweep` against a direct Monte Carlo.
ffibvs_add_test(test_sweep SOURCES sweep_test.cpp LIBS ffibvs_campaign nlohmann_json::nlohmann_json)
target_compile_definitions(test_sweep PRIVATE FFIBVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FFIBVS_BINARY="$<TARGET_FILE:ffibvs>")
add_dependencies(test_sweep ffibvs)
# The held-out validation of ffibvs tune in shards (lib/campaign/heldout_shard.hpp): merge of
# N = 1, 2, 3 real-landing shards against one tuning's heldout section; the refusals.
ffibvs_add_test(test_campaign_heldout_shard SOURCES heldout_shard_test.cpp LIBS ffibvs_campaign nlohmann_json::nlohmann_json)
target_compile_definitions(test_campaign_heldout_shard PRIVATE FFIBVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
