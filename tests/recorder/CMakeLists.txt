snnpilot_add_gtest(NAME recorder_tests SOURCES recorder_test.cpp LIBS snnpilot::recorder TIMEOUT 60)

snnpilot_add_fuzz(NAME recorder.csv_fuzz
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/csv_fuzz.cpp ${CMAKE_SOURCE_DIR}/flight/recorder/src/csv.cpp
          ${CMAKE_SOURCE_DIR}/flight/recorder/src/dataset.cpp ${CMAKE_SOURCE_DIR}/common/src/error.cpp
          ${CMAKE_SOURCE_DIR}/common/src/file.cpp
  INCLUDES ${CMAKE_SOURCE_DIR}/flight/recorder/include ${CMAKE_SOURCE_DIR}/common/include
           ${CMAKE_SOURCE_DIR}/types/include ${CMAKE_BINARY_DIR}/idl/plain
  TARGETS snnpilot_plain_msgs_gen
  SEED_COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/csv_fuzz_seed.sh $<TARGET_FILE:snnpilot>
  ARGS -runs=20000 -max_len=4096 -seed=1)
