# Smoke tests: each design library links and does one real job.
# One executable per library so each heavy header set compiles in its own translation unit
# (one TU with all four takes about 15 s; see shared/reference/BUILD-NOTES.md).
quell_add_test(test_smoke_cgal SOURCES test_smoke_cgal.cpp LIBS CGAL::CGAL)
quell_add_test(test_smoke_fcl SOURCES test_smoke_fcl.cpp LIBS fcl)
quell_add_test(test_smoke_ompl SOURCES test_smoke_ompl.cpp LIBS quell::ompl)
quell_add_test(test_smoke_assimp SOURCES test_smoke_assimp.cpp LIBS assimp::assimp)
