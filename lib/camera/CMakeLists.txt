# ffibvs_camera: pinhole camera with OpenCV distortion and the virtual (level) image plane.
add_library(ffibvs_camera INTERFACE)
target_link_libraries(ffibvs_camera INTERFACE ffibvs_core)
