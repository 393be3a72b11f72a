snnpilot_add_gtest(NAME common_tests SOURCES enum_names_test.cpp file_test.cpp params_test.cpp param_binding_test.cpp table_test.cpp
                   paramgen_test.cpp LIBS snnpilot::common)
target_compile_definitions(common_tests PRIVATE SNNPILOT_PARAMGEN="$<TARGET_FILE:snnpilot_paramgen>")
add_dependencies(common_tests snnpilot_paramgen)
# A schema of every kind of declaration, generated and compiled into the tests (paramgen_test.cpp).
snnpilot_param_schema(TARGET common_tests SCHEMA paramgen_sample.xml HEADER snnpilot/test/sample_params.hpp)
target_compile_definitions(common_tests PRIVATE SNNPILOT_TEST_RETRIES=3)

snnpilot_add_fuzz(NAME common.xml_fuzz
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/xml_fuzz.cpp ${CMAKE_SOURCE_DIR}/common/src/xml.cpp
          ${CMAKE_SOURCE_DIR}/common/src/error.cpp ${CMAKE_SOURCE_DIR}/common/src/file.cpp
          ${CMAKE_SOURCE_DIR}/common/src/params.cpp
  INCLUDES ${CMAKE_SOURCE_DIR}/common/include
  LINK -ltinyxml2
  SEED_COMMAND cp ${CMAKE_SOURCE_DIR}/config/airframes/heavy.xml ${CMAKE_SOURCE_DIR}/config/randomize.xml
               ${CMAKE_SOURCE_DIR}/trainer/recipes/controller.xml
  ARGS -runs=20000 -max_len=4096 -seed=1)
