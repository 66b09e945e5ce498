# ffibvs_ibvs: interaction matrices, square fit, adaptive gain and the feed-forward IBVS law.
add_library(ffibvs_ibvs INTERFACE)
target_link_libraries(ffibvs_ibvs INTERFACE ffibvs_camera ffibvs_core)
