quell_add_test(test_evaluation
  SOURCES test_contour.cpp test_circle_metrics.cpp test_residual.cpp test_study.cpp test_study_trajectory.cpp test_sweep.cpp test_error_split.cpp
  LIBS quell::evaluation quell_test_support)
