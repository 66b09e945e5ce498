find_package(Ceres REQUIRED)

ffibvs_add_test(test_ibvs
  SOURCES test_interaction.cpp test_square_fit.cpp test_adaptive_gain.cpp test_ibvs_step.cpp
          test_kinematic_loop.cpp
  LIBS ffibvs_ibvs ffibvs_camera Ceres::ceres)

# Own executable: it compiles Eigen with EIGEN_RUNTIME_NO_MALLOC and replaces operator new.
ffibvs_add_test(test_ibvs_noalloc
  SOURCES test_no_alloc.cpp
  LIBS ffibvs_ibvs ffibvs_camera)
