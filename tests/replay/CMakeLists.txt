ffibvs_add_test(test_replay SOURCES replay_test.cpp scores_test.cpp LIBS ffibvs_replay)
target_compile_definitions(test_replay PRIVATE FFIBVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
