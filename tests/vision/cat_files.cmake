# Concatenates files: cmake -DIN="a|b|..." -DOUT=c -P cat_files.cmake
string(REPLACE "|" ";" files "${IN}")
set(text "")
foreach(f IN LISTS files)
  file(READ "${f}" part)
  string(APPEND text "${part}")
endforeach()
file(WRITE "${OUT}" "${text}")
