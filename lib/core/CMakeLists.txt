add_library(ffibvs_core INTERFACE)
target_include_directories(ffibvs_core INTERFACE ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(ffibvs_core INTERFACE Eigen3::Eigen ffibvs_warnings)
target_compile_features(ffibvs_core INTERFACE cxx_std_20)
