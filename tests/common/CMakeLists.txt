snnpilot_add_gtest(NAME common_tests SOURCES enum_names_test.cpp file_test.cpp params_test.cpp param_binding_test.cpp LIBS snnpilot::common)

snnpilot_add_fuzz(NAME common.xml_fuzz
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/xml_fuzz.cpp ${CMAKE_SOURCE_DIR}/common/src/xml.cpp
          ${CMAKE_SOURCE_DIR}/common/src/error.cpp ${CMAKE_SOURCE_DIR}/common/src/file.cpp
          ${CMAKE_SOURCE_DIR}/common/src/params.cpp
  INCLUDES ${CMAKE_SOURCE_DIR}/common/include
  LINK -ltinyxml2
  SEED_COMMAND cp ${CMAKE_SOURCE_DIR}/config/airframes/heavy.xml ${CMAKE_SOURCE_DIR}/config/randomize.xml
               ${CMAKE_SOURCE_DIR}/trainer/recipes/controller.xml
  ARGS -runs=20000 -max_len=4096 -seed=1)
