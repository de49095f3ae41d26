#!/usr/bin/env bash
# Two threads against one on the 960² ideal gas, measured as pairs: each pair runs
# `mesoshock_bench --run gas N STEPS 1` and then `... 2` back to back, and the ratio of their
# step times is one sample. On a shared machine whose speed moves by tens of per cent from
# minute to minute, a ratio of two runs seconds apart is far less noisy than one of two
# Google Benchmark rounds minutes apart. Prints every ratio, the median and the quartiles.
#
#   scripts/bench_thread_ratio.sh [--pairs P] [--n N] [--steps S] [--bench PATH]
#
# Defaults: 20 pairs of 20 steps on 960 x 960 cells, the bench program of build-bench (built
# from this tree if missing). About 5 s per pair.
set -euo pipefail
cd "$(dirname "$0")/.."
pairs=20
n=960
steps=20
bench=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --pairs) pairs="$2"; shift 2 ;;
    --n) n="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --bench) bench="$2"; shift 2 ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) echo "unknown argument: $1" >&2; exit 2 ;;
  esac
done
for value in "$pairs" "$n" "$steps"; do
  if ! [[ "$value" =~ ^[1-9][0-9]*$ ]]; then
    echo "--pairs, --n and --steps take positive integers (got '$value')" >&2
    exit 2
  fi
done
if [[ -z "$bench" ]]; then
  bench=build-bench/bench/mesoshock_bench
  if [[ ! -x "$bench" ]]; then
    cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release >/dev/null
    cmake --build build-bench -j "$(nproc)" --target mesoshock_bench >/dev/null
  fi
fi
step_time() {
  "$bench" --run gas "$n" "$steps" "$1" | grep -o 'step_wall_s=[0-9.e+-]*' | cut -d= -f2
}
ratios=()
for ((k = 1; k <= pairs; ++k)); do
  one=$(step_time 1)
  two=$(step_time 2)
  ratios+=("$one/$two")
done
python3 - "$n" "$steps" "${ratios[@]}" <<'EOF'
import statistics
import sys

n, steps = sys.argv[1], sys.argv[2]
pairs = [tuple(float(x) for x in r.split("/")) for r in sys.argv[3:]]
ratios = sorted(one / two for one, two in pairs)
print(f"gas {n}x{n}, {steps} steps, {len(ratios)} pairs (one thread, then two)")
print("ratios (sorted):", " ".join(f"{r:.2f}" for r in ratios))
if len(ratios) >= 4:
    q1, _, q3 = statistics.quantiles(ratios, n=4)
    print(f"two threads / one: median {statistics.median(ratios):.3f}, quartiles {q1:.3f}-{q3:.3f}")
else:
    print(f"two threads / one: median {statistics.median(ratios):.3f}")
EOF
