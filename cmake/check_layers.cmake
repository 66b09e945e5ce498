# The layer rule of lib/ (docs/architecture.md, "Layers"): a module may include headers of, and
# link, only itself and the modules listed before it in FFIBVS_MODULES (lib/CMakeLists.txt).
#
# Include check, run in script mode at build time (target ffibvs_check_layers, which every module
# library depends on, so a violation fails the build):
#   cmake -DLIB_DIR=<lib> -DMODULES=core,stats,... -DSTAMP=<file> -P check_layers.cmake
# Each `#include "<module>/..."` of lib/<m>/ naming a module that is not m or before it is an
# error, reported as file:line.
#
# Link check, at configure time: include() this file and call ffibvs_check_layer_links(), after
# every module's target exists.

function(ffibvs_check_layer_links modules)
  set(before "")
  foreach(m IN LISTS modules)
    if(TARGET ffibvs_${m})
      foreach(prop LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
        get_target_property(libs ffibvs_${m} ${prop})
        if(NOT libs)
          continue()
        endif()
        foreach(l IN LISTS libs)
          string(REGEX MATCHALL "ffibvs_[a-z]+" names "${l}")
          foreach(n IN LISTS names)
            string(REGEX REPLACE "^ffibvs_" "" dep "${n}")
            if(dep IN_LIST modules AND NOT dep STREQUAL m AND NOT dep IN_LIST before)
              message(FATAL_ERROR "lib/${m}/CMakeLists.txt: ffibvs_${m} links ffibvs_${dep}, which comes "
                                  "after it in FFIBVS_MODULES (lib/CMakeLists.txt): a module uses only those before it")
            endif()
          endforeach()
        endforeach()
      endforeach()
    endif()
    list(APPEND before ${m})
  endforeach()
endfunction()

# Everything `target` links, transitively: the targets and libraries of its LINK_LIBRARIES and
# INTERFACE_LINK_LIBRARIES ($<LINK_ONLY:x> read as x; other generator expressions skipped), and
# theirs, in discovery order. Written by lib/CMakeLists.txt to <build>/lib/links/<target>.txt, one
# name a line, for the Layers.* tests (a module that must not link the simulator).
function(ffibvs_link_closure target out)
  set(seen "")
  set(todo ${target})
  while(todo)
    list(POP_FRONT todo t)
    if(NOT TARGET ${t})
      continue()
    endif()
    foreach(prop LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
      get_target_property(libs ${t} ${prop})
      if(NOT libs)
        continue()
      endif()
      foreach(l IN LISTS libs)
        string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" l "${l}")
        if(l MATCHES "^\\$<" OR l IN_LIST seen)
          continue()
        endif()
        list(APPEND seen ${l})
        list(APPEND todo ${l})
      endforeach()
    endforeach()
  endwhile()
  set(${out} "${seen}" PARENT_SCOPE)
endfunction()

if(CMAKE_SCRIPT_MODE_FILE)
  cmake_policy(VERSION 3.20)
  string(REPLACE "," ";" MODULES "${MODULES}")  # a comma list: a command line keeps it whole
  set(before "")
  set(errors "")
  foreach(m IN LISTS MODULES)
    file(GLOB_RECURSE sources "${LIB_DIR}/${m}/*.hpp" "${LIB_DIR}/${m}/*.cpp" "${LIB_DIR}/${m}/*.h")
    foreach(f IN LISTS sources)
      file(STRINGS "${f}" lines)
      set(n 0)
      foreach(line IN LISTS lines)
        math(EXPR n "${n} + 1")
        if(line MATCHES "^[ \t]*#[ \t]*include[ \t]*\"([a-z_]+)/")
          set(dep "${CMAKE_MATCH_1}")
          if(dep IN_LIST MODULES AND NOT dep STREQUAL m AND NOT dep IN_LIST before)
            file(RELATIVE_PATH rel "${LIB_DIR}/.." "${f}")
            string(APPEND errors "${rel}:${n}: lib/${m} includes \"${dep}/...\", a module after it in "
                                 "FFIBVS_MODULES (lib/CMakeLists.txt)\n")
          endif()
        endif()
      endforeach()
    endforeach()
    list(APPEND before ${m})
  endforeach()
  if(errors)
    message(FATAL_ERROR "layer violations (a module uses only those before it):\n${errors}")
  endif()
  file(WRITE "${STAMP}" "ok\n")
endif()
