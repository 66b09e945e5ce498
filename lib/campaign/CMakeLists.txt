# Campaigns of closed-loop Monte Carlos (the house sketch's campaign/): the fault matrix
# (docs/faults.md): [fault] schema, expectation engine, runner, faults.json / faults.md text;
# deterministic shards of ffibvs sim and their merge (shard.*, docs/log-format.md), and sweeps
# (sweep.*, docs/sweep.md): the sweep file, its cells, the Slurm scripts, sweep.json / sweep.csv;
# the held-out validation of ffibvs tune alone and in shards (heldout_shard.*, docs/tune.md).
find_package(nlohmann_json REQUIRED)
find_package(tomlplusplus REQUIRED)
add_library(ffibvs_campaign STATIC fault_matrix.cpp shard.cpp sweep.cpp heldout_shard.cpp)
target_link_libraries(ffibvs_campaign PUBLIC ffibvs_core ffibvs_stack ffibvs_sim ffibvs_io ffibvs_tune nlohmann_json::nlohmann_json
                      PRIVATE tomlplusplus::tomlplusplus ffibvs_warnings)
