ffibvs_add_test(test_io SOURCES config_test.cpp LIBS ffibvs_io)
