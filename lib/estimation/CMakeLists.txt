# ffibvs_estimation: the ship (landing-pad) estimator of the paper, header-only.
#   derivative_chain_kf.hpp  one-axis constant-"Order"-derivative Kalman filter (Order 5 = crackle)
#   stacked_crackle_kf.hpp   the paper's 12-state stacked form (baseline for tests / benchmark)
#   fusion.hpp               track-to-track fusion rules (paper, Bar-Shalom-Campo, covariance
#                            intersection)
#   source_filter.hpp        one filter per measurement source (GPS/INS, camera) + SourceParams
#   ship_estimator.hpp       both source filters + fusion: the estimator the mission uses
add_library(ffibvs_estimation INTERFACE)
target_link_libraries(ffibvs_estimation INTERFACE ffibvs_core)
