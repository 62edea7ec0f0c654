quell_add_test(test_planner
  SOURCES test_timing.cpp test_sample.cpp test_per_axis_apply.cpp test_feed_timing.cpp
  LIBS quell::planner quell::shaping quell_test_support)
# Fixtures, collision and links (assimp, FCL, OMPL behind the planner's adapters).
quell_add_test(test_links SOURCES test_fixtures.cpp test_links.cpp test_link_rapids.cpp
  LIBS quell::planner quell_test_support GTest::gmock)
