# Campaigns of closed-loop Monte Carlos (the house sketch's campaign/): the fault matrix
# (docs/faults.md): [fault] schema, expectation engine, runner, faults.json / faults.md text;
# deterministic shards of ffibvs sim and their merge (shard.*, docs/log-format.md).
find_package(nlohmann_json REQUIRED)
add_library(ffibvs_campaign STATIC fault_matrix.cpp shard.cpp)
target_link_libraries(ffibvs_campaign PUBLIC ffibvs_core ffibvs_stack ffibvs_sim ffibvs_io
                      PRIVATE nlohmann_json::nlohmann_json ffibvs_warnings)
