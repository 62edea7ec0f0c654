# Every dependency comes from a Debian 12 package (scripts/install-deps.sh installs them).
# Nothing is downloaded at configure time.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(tl-expected REQUIRED)
find_package(CLI11 REQUIRED)
find_package(NLopt REQUIRED)
find_package(TBB REQUIRED)
# The design libraries: found here so every later module builds on a working set-up.
# Each stays behind an adapter inside its module; public headers expose Eigen and std only.
find_package(ompl REQUIRED)
find_package(fcl REQUIRED)
find_package(assimp REQUIRED)
find_package(CGAL REQUIRED)
# Clipper 6.4 (libpolyclipping-dev) has no CMake config, only a pkg-config file.
find_package(PkgConfig REQUIRED)
pkg_check_modules(polyclipping REQUIRED IMPORTED_TARGET GLOBAL polyclipping)
if(QUELL_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(QUELL_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

# OMPL 1.5 has no imported target.
add_library(quell_ompl INTERFACE)
target_include_directories(quell_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
target_link_libraries(quell_ompl INTERFACE ${OMPL_LIBRARIES})
add_library(quell::ompl ALIAS quell_ompl)
