# test_pad links ffibvs_vision for ground-truth views (project_pad), rendered images and the
# comparison with OpenCV's solvePnP; the pose estimator itself (lib/pad) does not use OpenCV.
ffibvs_add_test(test_pad SOURCES pad_layout_test.cpp pad_pose_test.cpp LIBS ffibvs_pad ffibvs_vision)
# Own executable: it replaces malloc and operator new to count allocations.
ffibvs_add_test(test_pad_noalloc SOURCES pad_pose_noalloc_test.cpp LIBS ffibvs_pad)
