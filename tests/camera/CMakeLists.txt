ffibvs_add_test(test_camera
  SOURCES test_pinhole.cpp test_virtual_image.cpp
  LIBS ffibvs_camera)
