# Shared plumbing with no middleware: errors with locations, bounded input files, declared parameters, XML loading.
add_library(snnpilot_common STATIC src/error.cpp src/file.cpp src/params.cpp src/xml.cpp)
add_library(snnpilot::common ALIAS snnpilot_common)
target_include_directories(snnpilot_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(snnpilot_common PUBLIC tinyxml2::tinyxml2)
snnpilot_expose(snnpilot_common)
