#!/usr/bin/env bash
# Two threads against one on the 960² ideal gas, measured as pairs: each pair runs
# `mesoshock_bench --run gas N STEPS 1` and `... 2` back to back, and the ratio of their step
# times is one sample. On a shared machine whose speed moves by tens of per cent from minute
# to minute, a ratio of two runs seconds apart is less noisy than one of two Google Benchmark
# rounds minutes apart. The pairs alternate their order (one thread first, then two threads
# first): on this host a run's speed depends on what ran just before it (a two-thread run
# right after a one-thread run is faster than one after another two-thread run), so pairs of
# one order alone are biased (docs/performance.md, "Two threads against one, in pairs").
# Prints every ratio, the median of each order and of all pairs, and the quartiles.
#
#   scripts/bench_thread_ratio.sh [--pairs P] [--n N] [--steps S] [--bench PATH]
#
# Defaults: 20 pairs of 20 steps on 960 x 960 cells, the bench program of build-bench (brought
# up to date with this tree first). About 5 s per pair.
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
source scripts/bench_binary.sh
require_positive_integers "--pairs, --n and --steps" "$pairs" "$n" "$steps"
# Brought up to date with the tree (incremental when nothing changed).
[[ -n "$bench" ]] || build_bench_binary
step_time() { gas_step_time "$n" "$steps" "$1"; }
ratios=()
for ((k = 1; k <= pairs; ++k)); do
  if ((k % 2 == 1)); then
    one=$(step_time 1)
    two=$(step_time 2)
    ratios+=("1:$one/$two")
  else
    two=$(step_time 2)
    one=$(step_time 1)
    ratios+=("2:$one/$two")
  fi
done
python3 - "$n" "$steps" "${ratios[@]}" <<'EOF'
import math
import statistics
import sys

n, steps = sys.argv[1], sys.argv[2]
samples = []
for item in sys.argv[3:]:
    first, times = item.split(":")
    one, two = (float(x) for x in times.split("/"))
    samples.append((first, one / two))


def summary(ratios):
    ratios = sorted(ratios)
    line = f"median {statistics.median(ratios):.3f}"
    if len(ratios) >= 4:
        q1, _, q3 = statistics.quantiles(ratios, n=4)
        line += f", quartiles {q1:.3f}-{q3:.3f}"
    geometric = math.exp(statistics.fmean(math.log(r) for r in ratios))
    return line + f", geometric mean {geometric:.3f} ({len(ratios)} pairs)"


print(f"gas {n}x{n}, {steps} steps, {len(samples)} pairs, alternating which runs first")
print("ratios (sorted):", " ".join(f"{r:.2f}" for r in sorted(r for _, r in samples)))
for first, label in (("1", "one thread first"), ("2", "two threads first")):
    part = [r for f, r in samples if f == first]
    if part:
        print(f"  {label}: {summary(part)}")
print(f"two threads / one, all pairs: {summary([r for _, r in samples])}")
EOF
