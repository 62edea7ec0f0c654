quell_add_module(dynamics
  SOURCES src/axis_model.cpp src/simulate.cpp
  DEPENDS quell::core
  PRIVATE_DEPENDS Eigen3::Eigen)
