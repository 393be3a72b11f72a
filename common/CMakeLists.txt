# Shared plumbing with no middleware: errors with locations, bounded input files, declared parameters, XML loading.
add_library(snnpilot_common STATIC src/error.cpp src/file.cpp src/params.cpp src/table.cpp src/xml.cpp)
add_library(snnpilot::common ALIAS snnpilot_common)
target_include_directories(snnpilot_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(snnpilot_common PUBLIC tinyxml2::tinyxml2 fmt::fmt)
snnpilot_expose(snnpilot_common)

# paramgen: a parameter schema (XML) → its struct and ParamBinding (snnpilot_param_schema, cmake/).
add_executable(snnpilot_paramgen gen/paramgen.cpp)
target_link_libraries(snnpilot_paramgen PRIVATE tinyxml2::tinyxml2)
