#!/usr/bin/env bash
# Prints every figure the README quotes, measured on this build (run by .ci/run after the tests,
# while the machine is otherwise idle):
#   1. the tables of the stress suite (max error per magnitude, octave and omega rules, Worley
#      limits, voxel sizes, far grids, determinism, 512³ load and peak memory) and of the gradient
#      and curl tests, re-run verbosely (ctest hides the output of passing tests);
#   2. the full benchmark (kernels against naive loops and targets, the CLI breakdown, the Pareto
#      front and octave-bias search, sparse savings) into build/bench-results, plotted there.
# The repository's bench/results are not touched. Usage: bash .ci/figures.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
echo "figures: test tables"
ctest --test-dir "$build" -L stress --no-tests=error -V 2>&1 |
  sed -n 's/^[0-9]*: //p' |
  grep -v -e '^\[' -e '^Running main' -e '^Note: Google' -e '^Test command' -e '^Working Directory' -e '^Test timeout'
ctest --test-dir "$build" -R '^(Gradient|GradientCurl|CurlField)\.' --no-tests=error -V 2>&1 |
  sed -n 's/^[0-9]*: //p' |
  grep -v -e '^\[' -e '^Running main' -e '^Note: Google' -e '^Test command' -e '^Working Directory' -e '^Test timeout'
echo "figures: benchmark"
"$build/bench/vdbnoise_bench" --out "$build/bench-results"
/usr/bin/python3 bench/plot_pareto.py --results "$build/bench-results"
echo "figures: OK"
