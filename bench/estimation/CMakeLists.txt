# One fused estimator step (both sources updated): per-axis ShipEstimator (each fusion rule)
# vs the paper's dense 12-state stacked form.
ffibvs_add_bench(bench_estimation SOURCES bench_estimation.cpp LIBS ffibvs_estimation)
