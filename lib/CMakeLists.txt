# One library per concern, in dependency order: a folder may use only those listed before it.
# The rule is enforced (cmake/check_layers.cmake): linking a later module fails the configure,
# including one of its headers fails the build.
set(FFIBVS_MODULES core stats camera ibvs estimation pad mission stack formats sim vision io replay tune campaign report)
foreach(m IN LISTS FFIBVS_MODULES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${m}/CMakeLists.txt)
    add_subdirectory(${m})
  endif()
endforeach()

include(${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)
ffibvs_check_layer_links("${FFIBVS_MODULES}")
# What each module links, transitively (tests/tools: Layers.FormatsLinksNoSimulator).
foreach(m IN LISTS FFIBVS_MODULES)
  if(TARGET ffibvs_${m})
    ffibvs_link_closure(ffibvs_${m} _links)
    string(REPLACE ";" "\n" _links "${_links}")
    file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/links/ffibvs_${m}.txt "${_links}\n")
  endif()
endforeach()

file(GLOB_RECURSE _layer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
set(_layer_stamp ${CMAKE_CURRENT_BINARY_DIR}/layers.ok)
string(REPLACE ";" "," _layer_modules "${FFIBVS_MODULES}")
add_custom_command(
  OUTPUT ${_layer_stamp}
  COMMAND ${CMAKE_COMMAND} -DLIB_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DMODULES=${_layer_modules}
          -DSTAMP=${_layer_stamp} -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake
  DEPENDS ${_layer_sources} ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake
  COMMENT "Checking the layer order of lib/ (cmake/check_layers.cmake)"
  VERBATIM)
add_custom_target(ffibvs_check_layers DEPENDS ${_layer_stamp})
foreach(m IN LISTS FFIBVS_MODULES)
  if(TARGET ffibvs_${m})
    add_dependencies(ffibvs_${m} ffibvs_check_layers)
  endif()
endforeach()
