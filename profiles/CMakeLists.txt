# quell::profiles: trapezoidal, S-curve and parabolic rest-to-rest moves and their vibration
# metrics (report CR-189439, "Tuning Trapezoidal, S-Curve, and Parabolic Profiles").
quell_add_module(profiles
  SOURCES src/profile.cpp
          src/vibration.cpp
          src/tuning.cpp
          src/shaped_table.cpp
          src/pulse_move.cpp
          src/torque_speed.cpp
  DEPENDS quell::core quell::shaping)
