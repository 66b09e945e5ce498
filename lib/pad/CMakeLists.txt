add_library(ffibvs_pad STATIC pad.cpp)
target_link_libraries(ffibvs_pad PUBLIC ffibvs_core)
