ffibvs_add_test(test_io SOURCES config_test.cpp params_io_test.cpp LIBS ffibvs_io)
target_compile_definitions(test_io PRIVATE FFIBVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
