quell_add_module(evaluation
  SOURCES src/contour.cpp src/study.cpp
  DEPENDS quell::core quell::geometry quell::planner quell::shaping quell::dynamics
  PRIVATE_DEPENDS Eigen3::Eigen)
