# Clopper–Pearson, quantiles, McNemar, runs needed against tabulated values and closed forms.
ffibvs_add_test(test_stats SOURCES statistics_test.cpp LIBS ffibvs_stats)
