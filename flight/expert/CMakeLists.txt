# The expert (Crazyflie complementary filter + cascaded PID) as a plain library, no DDS (the component is
# components/expert).
add_library(snnpilot_expert STATIC src/pid.cpp src/sensfusion6.cpp src/expert.cpp src/fallback.cpp)
add_library(snnpilot::expert ALIAS snnpilot_expert)
target_include_directories(snnpilot_expert PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
snnpilot_param_schema(TARGET snnpilot_expert SCHEMA fallback.xml HEADER snnpilot/expert/fallback_rule.hpp)
target_link_libraries(snnpilot_expert PUBLIC snnpilot::types snnpilot::common)
snnpilot_expose(snnpilot_expert)
