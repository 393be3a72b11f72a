# The `snnpilot` command. Each cmd_*.cpp registers its own subcommands (see cli.hpp), so adding a
# command is adding a file.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/snnpilot/*.cpp)
add_executable(snnpilot ${cli_sources})
target_include_directories(snnpilot PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/snnpilot)
target_link_libraries(snnpilot PRIVATE CLI11::CLI11 Threads::Threads)
target_compile_definitions(snnpilot PRIVATE SNNPILOT_SOURCE_DIR="${SNNPILOT_SOURCE_DIR}")
get_property(libs GLOBAL PROPERTY SNNPILOT_LIBS)
get_property(component_libs GLOBAL PROPERTY SNNPILOT_COMPONENT_LIBS)
target_link_libraries(snnpilot PRIVATE ${component_libs} ${libs})
set_target_properties(snnpilot PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
