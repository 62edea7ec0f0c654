# End-to-end tests of the `quell` command line: they run the built binary.
quell_add_test(test_cli SOURCES test_cli.cpp LIBS nlohmann_json::nlohmann_json quell_test_support)
target_compile_definitions(test_cli PRIVATE QUELL_BINARY="$<TARGET_FILE:quell>")
add_dependencies(test_cli quell)
quell_add_test(test_cli_cap SOURCES test_cli_cap.cpp LIBS nlohmann_json::nlohmann_json quell_test_support)
target_compile_definitions(test_cli_cap PRIVATE QUELL_BINARY="$<TARGET_FILE:quell>")
add_dependencies(test_cli_cap quell)
quell_add_test(test_cli_digital SOURCES test_cli_digital.cpp LIBS nlohmann_json::nlohmann_json quell_test_support)
target_compile_definitions(test_cli_digital PRIVATE QUELL_BINARY="$<TARGET_FILE:quell>")
add_dependencies(test_cli_digital quell)
quell_add_test(test_cli_profiles SOURCES test_cli_profiles.cpp
  LIBS nlohmann_json::nlohmann_json quell_test_support)
target_compile_definitions(test_cli_profiles PRIVATE QUELL_BINARY="$<TARGET_FILE:quell>")
add_dependencies(test_cli_profiles quell)
quell_add_test(test_cli_simulate SOURCES test_cli_simulate.cpp LIBS nlohmann_json::nlohmann_json quell_test_support)
target_compile_definitions(test_cli_simulate PRIVATE QUELL_BINARY="$<TARGET_FILE:quell>")
add_dependencies(test_cli_simulate quell)
quell_add_test(test_cli_identify SOURCES test_cli_identify.cpp
  LIBS nlohmann_json::nlohmann_json quell::identify quell::io quell_test_support)
target_compile_definitions(test_cli_identify PRIVATE QUELL_BINARY="$<TARGET_FILE:quell>")
add_dependencies(test_cli_identify quell)
quell_add_test(test_cli_plan SOURCES test_cli_plan.cpp
  LIBS nlohmann_json::nlohmann_json quell_test_support quell::io quell::planner)
target_compile_definitions(test_cli_plan PRIVATE QUELL_BINARY="$<TARGET_FILE:quell>"
                                                 QUELL_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples/plan")
add_dependencies(test_cli_plan quell)
quell_add_test(test_cli_study SOURCES test_cli_study.cpp LIBS nlohmann_json::nlohmann_json quell_test_support)
target_compile_definitions(test_cli_study PRIVATE QUELL_BINARY="$<TARGET_FILE:quell>")
add_dependencies(test_cli_study quell)
quell_add_test(test_cli_link SOURCES test_cli_link.cpp
  LIBS nlohmann_json::nlohmann_json quell::planner quell_test_support GTest::gmock)
target_compile_definitions(test_cli_link PRIVATE QUELL_BINARY="$<TARGET_FILE:quell>"
                                                 QUELL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_cli_link quell)
