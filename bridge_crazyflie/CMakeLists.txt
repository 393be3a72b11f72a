# The sensor bridge and its backends: protocol (UART frames), sim (simulated Crazyflie), serial, replay.
foreach(dir IN ITEMS protocol sim serial replay)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
