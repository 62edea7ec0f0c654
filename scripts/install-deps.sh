#!/usr/bin/env bash
# Installs Quell's build and test dependencies from Debian 12 packages, only when missing.
# Safe to run repeatedly; needs root (or sudo) only when something is missing.
set -euo pipefail

packages=(
  cmake g++ make pkg-config
  libeigen3-dev libompl-dev libfcl-dev libassimp-dev libcgal-dev libnlopt-cxx-dev
  libcli11-dev nlohmann-json3-dev libexpected-dev libgtest-dev libgmock-dev libbenchmark-dev
  libtbb-dev clang-format
  # Clipper 6.4: the polyline inner rings of pocket toolpaths (geometry/src/clipper_offset.cpp).
  libpolyclipping-dev
  # Browser test of the HTML study report (tests/cli/test_cli_study.cpp): headless Chromium.
  chromium
  # Instruction counts of single designs (bench/instructions.sh): valgrind and its headers.
  valgrind
  # OMPL's CMake config names these Boost libraries by path without depending on their -dev packages.
  libboost-filesystem-dev libboost-serialization-dev libboost-system-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present" >&2
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
