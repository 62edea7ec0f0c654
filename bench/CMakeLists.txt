# Benchmarks: each measured as a ratio against a baseline run in the same process.
add_executable(quell_bench bench_main.cpp bench_shaping.cpp bench_design.cpp bench_dynamics.cpp bench_evaluation.cpp
  bench_digital.cpp
  bench_streaming.cpp bench_planner.cpp)
target_link_libraries(quell_bench PRIVATE quell::shaping quell::profiles quell::dynamics quell::evaluation quell::geometry quell::planner
                                          benchmark::benchmark Eigen3::Eigen)
target_compile_options(quell_bench PRIVATE -Wall -Wextra)
target_sources(quell_bench PRIVATE bench_cap.cpp)
target_sources(quell_bench PRIVATE bench_identify.cpp)
target_link_libraries(quell_bench PRIVATE quell::identify)
target_sources(quell_bench PRIVATE bench_links.cpp)
target_link_libraries(quell_bench PRIVATE quell::planner)

# Instruction counts of single designs under valgrind (bench/instructions.sh): built when
# valgrind's client-request header is present (Debian package valgrind, scripts/install-deps.sh).
include(CheckIncludeFileCXX)
check_include_file_cxx(valgrind/callgrind.h QUELL_HAVE_CALLGRIND)
if(QUELL_HAVE_CALLGRIND)
  add_executable(quell_instructions instructions.cpp)
  target_link_libraries(quell_instructions PRIVATE quell::shaping)
  target_compile_options(quell_instructions PRIVATE -Wall -Wextra)
endif()
