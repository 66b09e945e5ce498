# The simulation library: ship motion, sensors, quadrotor, world. Every .cpp here is compiled.
find_package(SUNDIALS REQUIRED)
file(GLOB FFIBVS_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(ffibvs_sim STATIC ${FFIBVS_SIM_SOURCES})
target_link_libraries(ffibvs_sim PUBLIC ffibvs_stack ffibvs_pad ffibvs_camera ffibvs_core
                      SUNDIALS::cvode SUNDIALS::nvecserial)
