ffibvs_add_test(test_replay SOURCES replay_test.cpp scores_test.cpp LIBS ffibvs_replay)
