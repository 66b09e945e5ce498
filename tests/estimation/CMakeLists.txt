# Estimation tests (ffibvs_estimation).  test_estimation_no_alloc replaces the global
# operator new to count allocations, so it is its own executable.
ffibvs_add_test(test_estimation
  SOURCES test_derivative_chain_kf.cpp test_fusion.cpp test_source_filter.cpp
          test_ship_estimator.cpp test_estimation_params.cpp test_ar_forecaster.cpp
          test_deck_estimator.cpp
  LIBS ffibvs_estimation)
ffibvs_add_test(test_estimation_no_alloc
  SOURCES test_estimation_no_alloc.cpp
  LIBS ffibvs_estimation)
