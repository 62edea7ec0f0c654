quell_add_test(test_profiles
  SOURCES test_profile.cpp test_profile_properties.cpp test_profile_vibration.cpp
  LIBS quell::profiles quell_test_support)
