# The simulated Crazyflie: a plain library, no DDS (the bridge_sim component is components/bridge_sim).
add_library(snnpilot_sim STATIC src/lpf2p.cpp src/mixer.cpp src/params.cpp src/randomize.cpp
            src/simulator.cpp)
add_library(snnpilot::sim ALIAS snnpilot_sim)
target_include_directories(snnpilot_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
snnpilot_param_schema(TARGET snnpilot_sim SCHEMA params.xml HEADER snnpilot/sim/sim_params.hpp)
target_link_libraries(snnpilot_sim PUBLIC snnpilot::types snnpilot::common Eigen3::Eigen)
# config_files() finds config/crazyflie_teensy.xml in the source tree.
target_compile_definitions(snnpilot_sim PRIVATE SNNPILOT_SOURCE_DIR="${SNNPILOT_SOURCE_DIR}")
snnpilot_expose(snnpilot_sim)
