# The sensor bridge and its backends. Each backend is a library usable without DDS; the DDS bridge
# component wraps them later. protocol/, serial/ and replay/ slot in beside sim/.
foreach(sub types sim protocol serial replay)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
