# The commander as a plain library: setpoint profiles, the position/altitude outer loops, disturbance
# injection. No DDS (the component is components/commander).
add_library(snnpilot_commander STATIC src/commander.cpp)
add_library(snnpilot::commander ALIAS snnpilot_commander)
target_include_directories(snnpilot_commander PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
snnpilot_param_schema(TARGET snnpilot_commander SCHEMA params.xml HEADER snnpilot/commander/commander_params.hpp)
target_link_libraries(snnpilot_commander PUBLIC snnpilot::types snnpilot::common snnpilot::expert
                                         PRIVATE snnpilot::recorder)
snnpilot_expose(snnpilot_commander)
