ffibvs_add_test(test_stack SOURCES landing_stack_test.cpp LIBS ffibvs_sim)
