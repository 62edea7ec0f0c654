quell_add_test(test_dynamics SOURCES test_simulate.cpp LIBS quell::dynamics quell::shaping)
