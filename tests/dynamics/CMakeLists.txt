quell_add_test(test_dynamics SOURCES test_simulate.cpp LIBS quell::dynamics quell::shaping)
quell_add_test(test_two_mass SOURCES test_two_mass.cpp LIBS quell::dynamics)
quell_add_test(test_dynamics_digital SOURCES test_digital_simulation.cpp LIBS quell::dynamics quell::shaping)
