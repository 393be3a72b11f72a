# The serial link: a termios port, no DDS (the bridge_serial component is components/bridge_serial).
add_library(snnpilot_serial STATIC src/serial_port.cpp)
add_library(snnpilot::serial ALIAS snnpilot_serial)
target_include_directories(snnpilot_serial PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(snnpilot_serial PUBLIC snnpilot::common snnpilot::protocol)
snnpilot_expose(snnpilot_serial)
