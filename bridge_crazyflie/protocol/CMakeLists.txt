# The deck's UART frames: a header-only C99 library (host, Teensy, Crazyflie app).
add_library(snnpilot_protocol INTERFACE)
add_library(snnpilot::protocol ALIAS snnpilot_protocol)
target_include_directories(snnpilot_protocol INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
snnpilot_expose(snnpilot_protocol)
