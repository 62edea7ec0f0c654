# quell::geometry: paths of lines and arcs, shape generators, distance queries (Eigen + std).
quell_add_module(geometry
  SOURCES src/segment.cpp src/path.cpp src/shapes.cpp src/polygon.cpp src/cgal_offset.cpp src/clipper_offset.cpp src/arc_offset.cpp src/path_index.cpp
  DEPENDS quell::core Eigen3::Eigen
  PRIVATE_DEPENDS CGAL::CGAL PkgConfig::polyclipping)
if(QUELL_SANITIZE)
  # CGAL's arrangement iterators (Arrangement_2_iterators.h) downcast faces to a layout-
  # compatible extended face type, which UBSan's vptr check reports inside CGAL's headers.
  # Only the CGAL adapter skips that one check; every other sanitizer stays on.
  set_source_files_properties(src/cgal_offset.cpp PROPERTIES COMPILE_OPTIONS -fno-sanitize=vptr)
endif()
