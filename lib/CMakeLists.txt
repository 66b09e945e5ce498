# One library per concern, in dependency order: a folder may use only those listed before it.
set(FFIBVS_MODULES core stats camera ibvs estimation pad mission stack sim vision io replay tune campaign report)
foreach(m IN LISTS FFIBVS_MODULES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${m}/CMakeLists.txt)
    add_subdirectory(${m})
  endif()
endforeach()
