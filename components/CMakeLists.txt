# The component framework first, then the libraries and the components that wrap them for DDS.
foreach(dir IN ITEMS framework expert commander recorder flight snn_control estimator_snn controller_snn merged_snn
                 assurance ground_link)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
