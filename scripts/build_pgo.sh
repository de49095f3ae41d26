#!/usr/bin/env bash
# Builds the tree with profile-guided optimisation of the engine (engine/CMakeLists.txt,
# MESOSHOCK_PGO): an instrumented build of the bench program, a training run on the scenes the
# benchmarks time, then the final build with that profile. Results are the same bits as a plain
# build; the paper scene runs about 5% faster (docs/performance.md).
#
#   scripts/build_pgo.sh [BUILD_DIR] [extra cmake arguments...]
#
# BUILD_DIR defaults to build-pgo. The profile stays in BUILD_DIR/pgo-profile; a later plain
# `cmake --build BUILD_DIR` keeps using it (a source changed since only loses its profile, with
# a warning). Takes a few minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${1:-build-pgo}"
[[ $# -gt 0 ]] && shift
jobs="$(nproc)"
profile="$dir/pgo-profile"

bash deploy/bootstrap.sh  # the build dependencies (apt; nothing to do when installed)
echo "build_pgo: 1/3 instrumented build in $dir" >&2
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release -DMESOSHOCK_BUILD_BENCH=ON -DMESOSHOCK_PGO=GENERATE "$@" >/dev/null
rm -rf "$profile"
cmake --build "$dir" --target mesoshock_bench -j "$jobs" >/dev/null

echo "build_pgo: 2/3 training runs" >&2
bench="$dir/bench/mesoshock_bench"
# The paper scene (4 slots with strength, mixed cells, PLIC), on one thread and on two; the
# ideal gas, moving and at rest (the one-slot row paths); a steel bed at 1.29 km/s (5 slots,
# a faster and hotter front) and the fluid bed (no strength).
"$bench" --run paper 1 >/dev/null 2>&1
"$bench" --run paper 2 >/dev/null 2>&1
"$bench" --run gas 240 20 1 >/dev/null
"$bench" --run gas 240 20 2 rest >/dev/null
"$bench" --powder-json stainless-steel 0.4 310 440 1.29 >/dev/null
"$bench" --powder-json ni-alloy-1-fluid 0.4 2.22 2.64 0.22 >/dev/null
if ! compgen -G "$profile/*.gcda" >/dev/null; then
  echo "build_pgo: the training runs wrote no profile to $profile" >&2
  exit 1
fi

echo "build_pgo: 3/3 optimised build" >&2
cmake -S . -B "$dir" -DMESOSHOCK_PGO=USE >/dev/null
cmake --build "$dir" -j "$jobs" >/dev/null
echo "build_pgo: done: $dir (profile $profile)" >&2
