#!/usr/bin/env bash
# Regenerates shaping/src/si_table_data.inc, the SI fast path's warm-start table
# (shaping/include/quell/shaping/si_table.hpp), from the solver in this tree: builds
# quell_make_si_table in the release build and runs it (about 10 s on 2 cores). Run it after a
# change to the SI fast path; test SiTable.EveryNodeIsTheColdFastPathOrSettlesItself fails
# until then. (A change to the table's axes in si_table.cpp needs a placeholder .inc of the new
# size first, or the library does not build: any data with as many offsets as nodes.)
#   bash scripts/make-si-table.sh [BUILD_DIR]     (default build/release)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
build=${1:-build/release}
[ -f "$build/CMakeCache.txt" ] || cmake --preset release >/dev/null
cmake --build "$build" --target quell_make_si_table -j2
"$build/shaping/quell_make_si_table" shaping/src/si_table_data.inc
