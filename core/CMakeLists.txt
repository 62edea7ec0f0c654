quell_add_module(core
  SOURCES src/validate.cpp src/signal.cpp
  DEPENDS tl::expected)
