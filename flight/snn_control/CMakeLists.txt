# snn_control: snn_runtime networks behind snnpilot::Controller and weight-blob trust (Ed25519, libsodium).
# No DDS: the body the *_snn components share is components/snn_component.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)

add_library(snnpilot_snn_control STATIC src/columns.cpp src/snn_controllers.cpp src/weights_check.cpp)
add_library(snnpilot::snn_control ALIAS snnpilot_snn_control)
target_include_directories(snnpilot_snn_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(snnpilot_snn_control PUBLIC snnpilot::snn_runtime snnpilot::types snnpilot::common
                                           PRIVATE PkgConfig::SODIUM)
snnpilot_expose(snnpilot_snn_control)
