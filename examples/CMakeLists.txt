add_executable(example_shape_a_move shape_a_move.cpp)
target_link_libraries(example_shape_a_move PRIVATE quell::shaping quell::profiles quell::dynamics)
if(QUELL_BUILD_TESTS)
  # Examples are built and run as tests: each checks its own result and exits non-zero if wrong.
  add_test(NAME example_shape_a_move COMMAND example_shape_a_move)
  set_tests_properties(example_shape_a_move PROPERTIES LABELS example)
endif()
