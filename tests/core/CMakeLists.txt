quell_add_test(test_core SOURCES test_validate.cpp test_signal.cpp LIBS quell::core quell_test_support)
