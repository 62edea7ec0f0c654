#!/usr/bin/env bash
# Instruction counts per design over the bench SI, FS and limited negative EI grids
# (bench/bench_design.cpp's BM_Design_Si, BM_Design_Fs and BM_Design_NegEi_Limited), one
# design per valgrind run, and their medians: the measure
# for comparing two trees on this VM, whose speed drifts. Usage:
#   bash bench/instructions.sh [BUILD_DIR]     (default build/release; needs valgrind)
# Output: one line per design (family, parameters, instructions, solver), then the medians.
set -euo pipefail
build=${1:-build/release}
tool="$build/bench/quell_instructions"
if [ ! -x "$tool" ]; then
  echo "instructions.sh: $tool not found (build the release preset; it needs valgrind's headers)" >&2
  exit 2
fi
command -v valgrind >/dev/null || { echo "instructions.sh: valgrind not installed" >&2; exit 2; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
count() {  # family args... -> "instructions solver"
  local ir solver
  ir=$(valgrind --tool=callgrind --instr-atstart=no --callgrind-out-file="$out/cg.out" \
    "$tool" "$@" 2>&1 >"$out/solver" | awk '/refs:/ {gsub(",", "", $4); print $4}')
  solver=$(cat "$out/solver")
  echo "$ir $solver"
}
median() { sort -n | awk '{a[NR] = $1} END {print a[int(NR / 2) + 1]}'; }  # sorted[size / 2], as the bench
: >"$out/si"
: >"$out/fs"
: >"$out/neg"
design() {  # grid label family args...: one design counted, printed, its count kept in the grid's file
  local grid=$1 label=$2 r
  shift 2
  r=$(count "$@")
  echo "$label $r"
  echo "$r" >>"$out/$grid"
}
for I in 0.05 0.2 0.3 0.5 0.8; do for z in 0 0.05 0.1; do for v in 0.03 0.05; do
  design si "si I=$I zeta=$z V=$v" si "$I" "$z" "$v"
done; done; done
for w in 0.1 0.3 0.6; do for z in 0 0.1; do
  design fs "fs width=$w zeta=$z samples=9" fs "$w" "$z" 9
done; done
for f in 5 7 9; do for z in 0 0.05; do
  design neg "neg limit=${f}Hz zeta=$z P=1" neg "$f" "$z" 1
done; done
echo "median instructions: si $(cut -d' ' -f1 "$out/si" | median) ($(grep -c active-set "$out/si") of 30 active-set)," \
  "fs $(cut -d' ' -f1 "$out/fs" | median) ($(grep -c active-set "$out/fs") of 6 active-set)," \
  "neg $(cut -d' ' -f1 "$out/neg" | median) ($(grep -c sqp "$out/neg") of 6 sqp)"
