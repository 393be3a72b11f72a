snnpilot_add_gtest(NAME pipeline_tests SOURCES demo_test.cpp randomize_record_test.cpp LIBS snnpilot::pipeline TIMEOUT 120)
