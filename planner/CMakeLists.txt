quell_add_module(planner
  SOURCES src/timing.cpp
  DEPENDS quell::core quell::geometry quell::profiles)
