# Replay of Crazyflie CSV logs: a library, no DDS (log -> messages, open-loop run, delay analysis). The
# bridge_replay component is components/bridge_replay.
add_library(snnpilot_replay STATIC src/replay.cpp)
add_library(snnpilot::replay ALIAS snnpilot_replay)
target_include_directories(snnpilot_replay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(snnpilot_replay PUBLIC snnpilot::recorder snnpilot::snn_runtime snnpilot::types snnpilot::common)
snnpilot_expose(snnpilot_replay)
