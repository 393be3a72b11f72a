# The simulated Crazyflie: a plain library, no DDS (the DDS bridge component wraps it later).
add_library(snnpilot_sim STATIC src/lpf2p.cpp src/mixer.cpp src/params.cpp src/simulator.cpp)
add_library(snnpilot::sim ALIAS snnpilot_sim)
target_include_directories(snnpilot_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(snnpilot_sim PUBLIC snnpilot::types snnpilot::common Eigen3::Eigen)
snnpilot_expose(snnpilot_sim)
