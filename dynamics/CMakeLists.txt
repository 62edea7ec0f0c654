quell_add_module(dynamics
  SOURCES src/axis_model.cpp src/simulate.cpp
          src/two_mass.cpp
  DEPENDS quell::core
  PRIVATE_DEPENDS Eigen3::Eigen)
