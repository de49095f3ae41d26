#!/usr/bin/env bash
# Bootstraps, builds (Release) and runs the default test suite through ctest.
# The long validation runs (the paper's tables) carry the ctest label `validation` and are
# excluded here; run them with: ctest --test-dir build -L validation. The envelope corners
# (label `extremes`, a few minutes on 2 cores) and the rest of their grid (label
# `extremes-long`, about 10 minutes: the slow pistons and the 2000-cell slab) both run here.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/bootstrap.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)"
ctest --test-dir build --output-on-failure -j "$(nproc)" -LE validation
