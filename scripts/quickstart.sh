#!/usr/bin/env bash
# Quell quick start. Installs what is missing (Debian 12 packages), builds, and runs:
#   scripts/quickstart.sh demo   - build the CLI and run `quell demo` (writes ./quell-demo/)
#   scripts/quickstart.sh test   - build everything and run the whole test suite (ctest)
#   scripts/quickstart.sh asan   - the test suite under AddressSanitizer + UBSan
#   scripts/quickstart.sh bench  - build and run the benchmarks
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

mode="${1:-}"
case "$mode" in
  demo|test|asan|bench) ;;
  *) echo "usage: $0 demo|test|asan|bench" >&2; exit 2 ;;
esac

bash scripts/install-deps.sh

case "$mode" in
  demo)
    cmake --preset release
    cmake --build --preset release --target quell
    ./build/release/apps/quell demo --out quell-demo
    ;;
  test)
    cmake --preset release
    cmake --build --preset release
    ctest --preset release
    ;;
  asan)
    cmake --preset asan
    cmake --build --preset asan
    ctest --preset asan
    ;;
  bench)
    cmake --preset release
    cmake --build --preset release --target quell_bench
    ./build/release/bench/quell_bench
    ;;
esac
