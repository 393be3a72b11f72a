snnpilot_add_gtest(NAME trainer_tests
  SOURCES gradcheck_test.cpp equivalence_test.cpp loss_optim_test.cpp data_recipe_test.cpp training_test.cpp
  LIBS snnpilot::trainer TIMEOUT 60)
