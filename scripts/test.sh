#!/usr/bin/env bash
# Bootstraps, builds (Release) and runs the default test suite through ctest.
# The long validation runs (the paper's tables) carry the ctest label `validation` and are
# excluded here; run them with: ctest --test-dir build -L validation. The envelope corners
# (label `extremes`, about 4 minutes on 2 cores) are in the default set; the rest of their grid
# (label `extremes-long`) runs with: ctest --test-dir build -L extremes-long.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/bootstrap.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)"
ctest --test-dir build --output-on-failure -j "$(nproc)" -LE "validation|extremes-long"
