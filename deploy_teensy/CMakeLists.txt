# Code generator: a merged network -> a self-contained Teensy 4.0 firmware (plain C), its dense comparison
# step and a qemu Cortex-M7 benchmark; the cross-build report.
#
# The firmware's fixed text lives in templates/ (placeholders @NAME@, filled by src/generate.cpp) and the
# project gets a verbatim copy of the protocol header (it must build without snnpilot). Both are read here
# at configure time into one generated header of raw strings.
set(template_files
    README.md.in platformio.ini.in sketch.ino.in
    snn_net.h.in snn_net.c.in snn_helpers.c.in snn_event_columns.c.in step_input.c.in step_output.c.in
    snn_dense.h.in snn_dense.c.in snn_deck.h.in snn_deck.c.in
    bench_main.c.in startup.c.in mps2_an500.ld.in)
set(template_paths)
foreach(name ${template_files})
  list(APPEND template_paths "${name}=${CMAKE_CURRENT_SOURCE_DIR}/templates/${name}")
endforeach()
list(APPEND template_paths
     "deck_uart.h=${CMAKE_SOURCE_DIR}/bridge_crazyflie/protocol/include/snnpilot/protocol/deck_uart.h")

set(entries "")
foreach(entry ${template_paths})
  string(FIND "${entry}" "=" eq)
  string(SUBSTRING "${entry}" 0 ${eq} name)
  math(EXPR from "${eq} + 1")
  string(SUBSTRING "${entry}" ${from} -1 path)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${path})
  file(READ ${path} text)
  string(FIND "${text}" ")SNNPILOT_TPL" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "${path} contains the raw-string delimiter )SNNPILOT_TPL")
  endif()
  string(APPEND entries "    {\"${name}\", R\"SNNPILOT_TPL(${text})SNNPILOT_TPL\"},\n")
endforeach()
set(generated ${CMAKE_CURRENT_BINARY_DIR}/generated/firmware_templates.hpp)
file(WRITE ${generated}.tmp
     "// Generated at configure time from deploy_teensy/templates/ and the protocol header. Do not edit.
#pragma once
#include <string_view>
#include <utility>
namespace snnpilot::deploy {
inline constexpr std::pair<std::string_view, std::string_view> kFirmwareTemplates[] = {
${entries}};
}
")
file(COPY_FILE ${generated}.tmp ${generated} ONLY_IF_DIFFERENT)

add_library(snnpilot_deploy_teensy STATIC src/generate.cpp src/report.cpp)
add_library(snnpilot::deploy_teensy ALIAS snnpilot_deploy_teensy)
target_include_directories(snnpilot_deploy_teensy PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(snnpilot_deploy_teensy PUBLIC snnpilot::snn_runtime snnpilot::common)
snnpilot_expose(snnpilot_deploy_teensy)
