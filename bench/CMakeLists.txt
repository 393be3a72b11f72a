# One Google Benchmark binary for every module (`make bench` runs it). Each bench_*.cpp registers its own
# benchmarks. A very short ctest run proves it still runs; the numbers are for people, not for pass/fail.
if(NOT SNNPILOT_BUILD_BENCH)
  return()
endif()
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
if(NOT bench_sources)
  return()
endif()
add_executable(snnpilot_bench ${bench_sources})
target_link_libraries(snnpilot_bench PRIVATE benchmark::benchmark benchmark::benchmark_main)
# Link every module library (each bench_*.cpp uses its own).
get_property(libs GLOBAL PROPERTY SNNPILOT_LIBS)
target_link_libraries(snnpilot_bench PRIVATE ${libs})
add_test(NAME bench.smoke COMMAND snnpilot_bench --benchmark_min_time=0.001 --benchmark_filter=.)
set_tests_properties(bench.smoke PROPERTIES LABELS bench TIMEOUT 300)

# IMU -> torque latency driver (raw Fast DDS floor vs through a component). `make bench` runs a table.
add_executable(snnpilot_latency latency/main.cpp latency/echo.cpp latency/ping.cpp latency/table.cpp)
get_property(component_libs GLOBAL PROPERTY SNNPILOT_COMPONENT_LIBS)
target_link_libraries(snnpilot_latency PRIVATE snnpilot::framework CLI11::CLI11 nlohmann_json::nlohmann_json
                      ${component_libs} ${libs})
target_compile_definitions(snnpilot_latency PRIVATE SNNPILOT_SOURCE_DIR="${SNNPILOT_SOURCE_DIR}")
add_test(NAME bench.latency_smoke COMMAND snnpilot_latency --mode component --transport shm --steps 200 --rate 0)
set_tests_properties(bench.latency_smoke PROPERTIES LABELS bench TIMEOUT 120)
