# ffibvs_estimation: the ship (landing-pad) estimator of the paper, and the deck-motion estimator.
#   derivative_chain_kf.hpp  one-axis constant-"Order"-derivative Kalman filter (Order 5 = crackle)
#   stacked_crackle_kf.hpp   the paper's 12-state stacked form (baseline for tests / benchmark)
#   fusion.hpp               track-to-track fusion rules (paper, Bar-Shalom-Campo, covariance
#                            intersection)
#   source_filter.hpp        one filter per measurement source (GPS/INS, camera) + SourceParams
#   ship_estimator.hpp       both source filters + fusion: the estimator the paper's stack uses
#   deck/                    ours: the pad's 6-DOF motion relative to the UAV and its forecast
#                            (docs/deck-motion.md)
add_library(ffibvs_estimation STATIC
  deck/ar_forecaster.cpp
  deck/deck_estimator.cpp)
target_link_libraries(ffibvs_estimation PUBLIC ffibvs_core PRIVATE ffibvs_warnings)
