# Components: each folder builds a library usable without DDS (and, later, its DDS component). The
# lead's component framework lives in framework/ and slots in when present.
foreach(sub framework expert commander recorder flight)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
