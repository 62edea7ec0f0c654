quell_add_module(shaping
  SOURCES src/impulse_sequence.cpp src/analysis.cpp src/closed_form.cpp src/square_solver.cpp src/hump_ei.cpp src/negative.cpp src/multi_mode.cpp src/lowpass.cpp
          src/design.cpp src/apply.cpp
          src/constrained.cpp src/dense_qp.cpp
          src/band.cpp
          src/si_table.cpp
          src/cap.cpp
          src/digital.cpp
          src/streaming.cpp
  DEPENDS quell::core
  PRIVATE_DEPENDS Eigen3::Eigen NLopt::nlopt)

# The SI warm-start table's generator (scripts/make-si-table.sh): built with the library so it
# cannot fall out of step with it.
add_executable(quell_make_si_table tools/make_si_table.cpp)
target_link_libraries(quell_make_si_table PRIVATE quell::shaping)

# The square solver's rows and Hessians are complex arithmetic on finite values (the inputs are
# validated, the results checked finite): its products without C99 Annex G's NaN recovery,
# whose check after every complex multiplication was 7 % of a limited negative EI design (the
# products of finite values are the same; the file has no complex division).
set_source_files_properties(src/square_solver.cpp PROPERTIES COMPILE_OPTIONS -fcx-fortran-rules)
