quell_add_module(planner
  SOURCES src/timing.cpp src/toolpath.cpp
  DEPENDS quell::core quell::geometry quell::profiles)
# Links between cutting paths: fixtures (assimp), collision (FCL), planning (OMPL). Each design
# library stays in its own translation unit (see shared BUILD-NOTES on compile times).
target_sources(quell_planner PRIVATE src/fixtures.cpp src/mesh_assimp.cpp src/collision_fcl.cpp
                                     src/links_ompl.cpp src/link_rapids.cpp)
target_link_libraries(quell_planner PRIVATE quell::ompl fcl assimp::assimp)
