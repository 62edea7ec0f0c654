quell_add_test(test_planner
  SOURCES test_timing.cpp test_sample.cpp test_per_axis_apply.cpp
  LIBS quell::planner quell::shaping quell_test_support)
