quell_add_module(dynamics
  SOURCES src/axis_model.cpp src/simulate.cpp
          src/two_mass.cpp
          src/state_space.cpp
          src/closed_loop.cpp
          src/vibration.cpp
          src/rotary_table.cpp
  DEPENDS quell::core
  PRIVATE_DEPENDS Eigen3::Eigen)
# State-space models expose Eigen types; the closed loop takes shaping::ImpulseSequence and the
# rotary-table study designs shapers and trapezoidal moves.
target_link_libraries(quell_dynamics PUBLIC Eigen3::Eigen quell::shaping quell::profiles)
