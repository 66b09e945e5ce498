ffibvs_add_test(test_tune_tunable SOURCES tunable_test.cpp LIBS ffibvs_tune)
ffibvs_add_test(test_tune_estimator_fit SOURCES estimator_fit_test.cpp LIBS ffibvs_tune)
ffibvs_add_test(test_tune_closed_loop SOURCES closed_loop_test.cpp LIBS ffibvs_tune ffibvs_io)
target_compile_definitions(test_tune_closed_loop PRIVATE FFIBVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# tune_io and the whole tuning (tuning.hpp, with a toy closed loop).
find_package(nlohmann_json REQUIRED)
ffibvs_add_test(test_tune_io SOURCES tune_io_test.cpp tuning_test.cpp LIBS ffibvs_tune ffibvs_io nlohmann_json::nlohmann_json)
target_compile_definitions(test_tune_io PRIVATE FFIBVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The verb: a bad tune config exits with 2 and names the key.
if(TARGET ffibvs)
  add_test(NAME tune_cli_bad_key
           COMMAND sh -c "$<TARGET_FILE:ffibvs> tune --config ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_key.toml --out ${CMAKE_CURRENT_BINARY_DIR}/bad_out 2>err.txt; rc=$?; cat err.txt; test $rc -eq 2 && grep -q 'tune.closed_loop.max_iteratons' err.txt"
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  add_test(NAME tune_cli_bad_bound
           COMMAND sh -c "$<TARGET_FILE:ffibvs> tune --config ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_bound.toml --out ${CMAKE_CURRENT_BINARY_DIR}/bad_out 2>err2.txt; rc=$?; cat err2.txt; test $rc -eq 2 && grep -q 'tune.closed_loop.params\\[0\\].lower = -0.01: allowed (0, inf)' err2.txt"
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endif()
ffibvs_add_test(test_tune_stack_noise_fit SOURCES stack_noise_fit_test.cpp LIBS ffibvs_tune ffibvs_io)
target_compile_definitions(test_tune_stack_noise_fit PRIVATE FFIBVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
