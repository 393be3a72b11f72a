# Tests, one folder per module (unit), plus component/ (over real Fast DDS) and system/ (real processes).
include(GoogleTest)
file(GLOB test_dirs LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS *)
list(SORT test_dirs)
foreach(dir IN LISTS test_dirs)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
