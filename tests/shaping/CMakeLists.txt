quell_add_test(test_shaping
  SOURCES test_impulse_sequence.cpp test_analysis.cpp test_closed_form.cpp test_hump_ei.cpp
          test_apply.cpp test_negative.cpp test_multi_mode.cpp test_lowpass.cpp
          test_square_jacobian.cpp
          test_band.cpp test_si_fast.cpp test_si_table.cpp test_fs_fast.cpp test_dense_qp.cpp test_sqp.cpp
          test_digital.cpp
          test_streaming.cpp
  LIBS quell::shaping Eigen3::Eigen quell_test_support)
quell_add_test(test_cap SOURCES test_cap.cpp LIBS quell::shaping quell::dynamics)
