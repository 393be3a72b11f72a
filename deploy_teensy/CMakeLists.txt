# Code generator: a merged network -> a self-contained Teensy 4.0 firmware (plain C), its dense comparison
# step and a qemu Cortex-M7 benchmark; the cross-build report.
set(deck_header ${CMAKE_SOURCE_DIR}/bridge_crazyflie/protocol/include/snnpilot/protocol/deck_uart.h)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${deck_header})
file(READ ${deck_header} SNNPILOT_DECK_UART_H)
# The generated project gets a verbatim copy of the protocol header (it must build without snnpilot).
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/protocol_header.hpp
     CONTENT "// Generated at configure time from bridge_crazyflie/protocol/include/snnpilot/protocol/deck_uart.h.
#pragma once
namespace snnpilot::deploy {
inline constexpr const char* kDeckUartHeader = R\"SNNPILOT_DECK(@SNNPILOT_DECK_UART_H@)SNNPILOT_DECK\";
}
" @ONLY)

add_library(snnpilot_deploy_teensy STATIC src/generate.cpp src/report.cpp)
add_library(snnpilot::deploy_teensy ALIAS snnpilot_deploy_teensy)
target_include_directories(snnpilot_deploy_teensy PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(snnpilot_deploy_teensy PUBLIC snnpilot::snn_runtime snnpilot::common)
snnpilot_expose(snnpilot_deploy_teensy)
