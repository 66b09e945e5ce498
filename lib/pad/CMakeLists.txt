add_library(ffibvs_pad STATIC pad.cpp pad_pose.cpp)
target_link_libraries(ffibvs_pad PUBLIC ffibvs_camera ffibvs_core)
