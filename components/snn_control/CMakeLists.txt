# snn_control: snn_runtime networks behind snnpilot::Controller (no DDS), weight-blob trust (Ed25519,
# libsodium), and the DDS body the *_snn components share (dds/).
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)

add_library(snnpilot_snn_control STATIC src/columns.cpp src/snn_controllers.cpp src/weights_check.cpp)
add_library(snnpilot::snn_control ALIAS snnpilot_snn_control)
target_include_directories(snnpilot_snn_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(snnpilot_snn_control PUBLIC snnpilot::snn_runtime snnpilot::types snnpilot::common
                                           PRIVATE PkgConfig::SODIUM)
snnpilot_expose(snnpilot_snn_control)

add_library(snnpilot_snn_component STATIC dds/snn_component.cpp)
add_library(snnpilot::snn_component ALIAS snnpilot_snn_component)
target_include_directories(snnpilot_snn_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/dds/include)
target_link_libraries(snnpilot_snn_component PUBLIC snnpilot::framework snnpilot::snn_control)
