snnpilot_add_gtest(NAME trainer_tests
  SOURCES gradcheck_test.cpp equivalence_test.cpp loss_optim_test.cpp data_recipe_test.cpp training_test.cpp
  LIBS snnpilot::trainer TIMEOUT 60)
# The component over real Fast DDS (its own binary: it links the framework and the component library).
snnpilot_add_gtest(NAME trainer_component_tests SOURCES component_test.cpp
  LIBS snnpilot_trainer_component snnpilot::trainer snnpilot::framework TIMEOUT 120)
# Its own binary: it interposes malloc to count allocations — which AddressSanitizer does too, so the
# sanitizer build leaves it out (the release build runs it).
if(NOT SNNPILOT_SANITIZE)
  snnpilot_add_gtest(NAME trainer_alloc_tests SOURCES alloc_test.cpp LIBS snnpilot::trainer TIMEOUT 60)
endif()
