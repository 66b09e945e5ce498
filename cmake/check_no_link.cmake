# Fails when a module links, even transitively, a forbidden library (docs/architecture.md,
# "Layers": lib/formats must not drag in the simulator and SUNDIALS).
#   cmake -DLINKS=<build>/lib/links/ffibvs_<m>.txt -DFORBID=ffibvs_sim,SUNDIALS -P check_no_link.cmake
# LINKS is the closure lib/CMakeLists.txt writes (ffibvs_link_closure, cmake/check_layers.cmake),
# one name a line; a FORBID entry matches a name exactly or as a namespace ("SUNDIALS" matches
# SUNDIALS::cvode).
cmake_policy(VERSION 3.20)
if(NOT EXISTS "${LINKS}")
  message(FATAL_ERROR "${LINKS}: missing (written when lib/ is configured)")
endif()
string(REPLACE "," ";" FORBID "${FORBID}")
file(STRINGS "${LINKS}" names)
set(found "")
foreach(n IN LISTS names)
  foreach(f IN LISTS FORBID)
    if(n STREQUAL f OR n MATCHES "^${f}::")
      list(APPEND found ${n})
    endif()
  endforeach()
endforeach()
get_filename_component(target "${LINKS}" NAME_WE)
if(found)
  string(REPLACE ";" ", " found "${found}")
  message(FATAL_ERROR "${target} links ${found} (transitively; all it links: ${LINKS})")
endif()
list(LENGTH names n)
message(STATUS "${target}: none of ${FORBID} among the ${n} libraries it links")
