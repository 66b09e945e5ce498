# ffibvs_vision: the image front end. The printable 3-level ArUco pad and its altitude bands, a
# renderer of camera images of the pad on a textured deck, the aruco detector (full frame and the
# fast region-of-interest path), and the image sequences it reads (vision_io; the detections it
# produces are written and read by the dataset format's one writer and reader, lib/io).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs aruco calib3d videoio)
add_library(ffibvs_vision STATIC
  aruco.cpp
  scene.cpp
  pad_print.cpp
  bands.cpp
  detection_curve.cpp
  renderer.cpp
  scenes.cpp
  detector.cpp
  vision_io.cpp
  image_camera.cpp)
target_link_libraries(ffibvs_vision PUBLIC ffibvs_stack ffibvs_pad ffibvs_camera ffibvs_core
                      opencv_core opencv_imgproc opencv_imgcodecs opencv_aruco opencv_calib3d opencv_videoio)
