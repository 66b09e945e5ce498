# Automated tuning with Ceres (docs/tune.md): closed-loop fit of the landing stack, estimator
# noise fit, tuned-config writer, tune-config reader, and the whole tuning of `ffibvs tune`.
find_package(Ceres REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
add_library(ffibvs_tune STATIC tunable.cpp closed_loop.cpp estimator_fit.cpp stack_noise_fit.cpp tune_io.cpp tuning.cpp)
target_link_libraries(ffibvs_tune PUBLIC ffibvs_core ffibvs_stack ffibvs_sim ffibvs_io ffibvs_replay Ceres::ceres
                      nlohmann_json::nlohmann_json PRIVATE tomlplusplus::tomlplusplus ffibvs_warnings)
