quell_add_test(test_profiles
  SOURCES test_profile.cpp test_profile_properties.cpp test_profile_vibration.cpp
          test_vibration_predict.cpp
          test_tuning.cpp
          test_shaped_table.cpp
          test_pulse_move.cpp
          test_torque_speed.cpp
  LIBS quell::profiles quell::dynamics quell_test_support)
