# Statistics of campaigns (docs/statistics.md): binomial intervals, quantiles, paired tests.
add_library(ffibvs_stats STATIC statistics.cpp)
target_link_libraries(ffibvs_stats PUBLIC ffibvs_core PRIVATE ffibvs_warnings)
