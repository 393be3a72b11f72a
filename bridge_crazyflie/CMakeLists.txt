# The sensor bridge and its backends: protocol (UART frames), sim
# (simulated Crazyflie), serial, replay. Each backend is a library usable without DDS.
foreach(dir IN ITEMS protocol sim serial replay)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
