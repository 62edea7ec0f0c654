# quell::io: whole-or-nothing file output, CSV tables and SVG line plots (std only).
quell_add_module(io
  SOURCES src/file.cpp src/csv.cpp src/svg_plot.cpp
  DEPENDS quell::core)
