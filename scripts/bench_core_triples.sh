#!/usr/bin/env bash
# Two threads against each core's own one-thread speed, on the 960² ideal gas. On this virtual
# machine the two cores do not run alike: from minute to minute one of them runs a fifth slower,
# so a one-thread run's speed depends on the core it lands on, and so does the ratio
# "two threads / one". Each triple here times one thread pinned to cpu 0, one thread pinned to
# cpu 1 and two threads (unpinned), in an order that rotates from triple to triple, and reports:
#   - two threads' rate over the sum of the two pinned one-thread rates (1 would be perfect
#     scaling on these two cores as they ran);
#   - two threads over the mean, the faster and the slower core's one-thread rate;
#   - how much slower the slower core was, and which one it was.
#
#   scripts/bench_core_triples.sh [--triples T] [--n N] [--steps S] [--bench PATH]
#
# Defaults: 18 triples of 20 steps on 960 x 960 cells, the bench program of build-bench (brought
# up to date with this tree first). About 10 s per triple. Needs taskset (util-linux).
set -euo pipefail
cd "$(dirname "$0")/.."
triples=18
n=960
steps=20
bench=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --triples) triples="$2"; shift 2 ;;
    --n) n="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --bench) bench="$2"; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) echo "unknown argument: $1" >&2; exit 2 ;;
  esac
done
source scripts/bench_binary.sh
require_positive_integers "--triples, --n and --steps" "$triples" "$n" "$steps"
[[ -n "$bench" ]] || build_bench_binary
# step_time THREADS [COMMAND PREFIX...], e.g. step_time 1 taskset -c 0.
step_time() {
  local threads="$1"
  shift
  gas_step_time "$n" "$steps" "$threads" "$@"
}
samples=()
for ((k = 0; k < triples; ++k)); do
  # The order rotates, so that no run always follows the same other run.
  case $((k % 3)) in
    0) a=$(step_time 1 taskset -c 0); b=$(step_time 1 taskset -c 1); c=$(step_time 2) ;;
    1) c=$(step_time 2); a=$(step_time 1 taskset -c 0); b=$(step_time 1 taskset -c 1) ;;
    2) b=$(step_time 1 taskset -c 1); c=$(step_time 2); a=$(step_time 1 taskset -c 0) ;;
  esac
  echo "triple $((k + 1)): stepping took ${a} s on cpu 0, ${b} s on cpu 1, ${c} s on two threads" >&2
  samples+=("$a/$b/$c")
done
python3 - "$n" "$steps" "${samples[@]}" <<'EOF'
import statistics
import sys

n, steps = sys.argv[1], sys.argv[2]
t = [tuple(float(x) for x in s.split("/")) for s in sys.argv[3:]]


def summary(values):
    line = f"median {statistics.median(values):.3f}"
    if len(values) >= 4:
        q1, _, q3 = statistics.quantiles(values, n=4)
        line += f" (quartiles {q1:.3f}-{q3:.3f})"
    return line


rates = [(1 / a, 1 / b, 1 / c) for a, b, c in t]
print(f"gas {n}x{n}, {steps} steps, {len(t)} triples")
print("two threads / (cpu 0 + cpu 1 one-thread rates):",
      summary([r2 / (r0 + r1) for r0, r1, r2 in rates]))
print("two threads / mean core:", summary([2 * r2 / (r0 + r1) for r0, r1, r2 in rates]))
print("two threads / faster core:", summary([r2 / max(r0, r1) for r0, r1, r2 in rates]))
print("two threads / slower core:", summary([r2 / min(r0, r1) for r0, r1, r2 in rates]))
print("slower core's step time over the faster's, minus 1:",
      summary([max(a, b) / min(a, b) - 1 for a, b, _ in t]))
print(f"cpu 0 was the slower in {sum(1 for a, b, _ in t if a > b)} of {len(t)} triples")
EOF
