# The simulation library: ship motion, sensors, quadrotor, world. Every .cpp here and in internal/
# is compiled.
find_package(SUNDIALS REQUIRED)
file(GLOB FFIBVS_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/internal/*.cpp)
# Same IEEE operations as SUNDIALS' own kernels, whatever the target flags (no fused multiply-add).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/internal/serial_vector_ops.cpp
                            PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
add_library(ffibvs_sim STATIC ${FFIBVS_SIM_SOURCES})
target_link_libraries(ffibvs_sim PUBLIC ffibvs_stack ffibvs_pad ffibvs_camera ffibvs_stats ffibvs_core
                      SUNDIALS::cvode SUNDIALS::nvecserial)
