# Small helpers shared by the module CMakeLists.

# snnpilot_expose(target): the `snnpilot` command and the benchmark binary link this library.
function(snnpilot_expose target)
  set_property(GLOBAL APPEND PROPERTY SNNPILOT_LIBS ${target})
endfunction()

# snnpilot_add_gtest(NAME name SOURCES a.cpp b.cpp LIBS lib1 lib2 [LABELS l] [TIMEOUT s])
# One GoogleTest executable; each TEST becomes its own ctest (gtest_discover_tests).
function(snnpilot_add_gtest)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  target_include_directories(${T_NAME} PRIVATE ${CMAKE_SOURCE_DIR}/tests/common)
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main GTest::gmock Threads::Threads)
  target_compile_definitions(${T_NAME} PRIVATE SNNPILOT_SOURCE_DIR="${SNNPILOT_SOURCE_DIR}"
                                               SNNPILOT_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "${T_LABELS}")
endfunction()

# snnpilot_add_component(NAME lib SOURCES a.cpp [LIBS l1 l2])
# A component library: an OBJECT library (so SNNPILOT_REGISTER_COMPONENT's static registration is never
# dropped by the linker) linked into the `snnpilot` command and available to tests.
function(snnpilot_add_component)
  cmake_parse_arguments(C "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_library(${C_NAME} OBJECT ${C_SOURCES})
  target_link_libraries(${C_NAME} PUBLIC snnpilot::framework ${C_LIBS})
  set_property(GLOBAL APPEND PROPERTY SNNPILOT_COMPONENT_LIBS ${C_NAME})
endfunction()
