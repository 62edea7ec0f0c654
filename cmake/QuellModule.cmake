# quell_add_module(NAME SOURCES ... DEPENDS ... PRIVATE_DEPENDS ...)
# Defines target quell_<NAME> with alias quell::<NAME>, public headers in
# <NAME>/include/quell/<NAME>/ and sources in <NAME>/src/.
function(quell_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPENDS;PRIVATE_DEPENDS" ${ARGN})
  add_library(quell_${name} ${ARG_SOURCES})
  add_library(quell::${name} ALIAS quell_${name})
  target_include_directories(quell_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(quell_${name} PUBLIC ${ARG_DEPENDS} PRIVATE ${ARG_PRIVATE_DEPENDS})
  target_compile_options(quell_${name} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
  set_target_properties(quell_${name} PROPERTIES OUTPUT_NAME quell_${name})
endfunction()
