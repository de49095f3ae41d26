#!/usr/bin/env bash
# mesoshock against CloverLeaf on CloverLeaf's own benchmark problem, clover_bm_short (960 x 960
# cells, 87 CloverLeaf steps to t = 0.50297; tests/scenes/clover_bm_short.json is the same
# problem in mm, g/cm^3 and kJ/kg, to 15.905 us). Each configuration runs ROUNDS times (default
# 3), the rounds interleaved so that a change in the machine's load falls on both codes; the
# medians are printed, and the ratios docs/performance.md quotes.
#
# CloverLeaf is not part of this repository: build its reference version yourself, e.g.
#   git clone https://github.com/UK-MAC/CloverLeaf_ref && cd CloverLeaf_ref && make COMPILER=GNU
# (GNU flags of its Makefile: -O3 -march=native -funroll-loops; it needs an MPI Fortran
# compiler, mpif90, and the MPI Fortran module, Debian's libopenmpi-dev).
#
# Usage: bench/clover_side_by_side.sh CLOVER_DIR [BUILD_DIR] [ROUNDS]
set -euo pipefail
clover_dir=$(cd "$1" && pwd)
build=${2:-build}
rounds=${3:-3}
client=$(cd "$build" && pwd)/client/mesoshock
scene=$(cd "$(dirname "$0")/.." && pwd)/tests/scenes/clover_bm_short.json
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp "$clover_dir/InputDecks/clover_bm_short.in" "$work/clover.in"

# CloverLeaf: its own wall clock (the hydro loop, "Wall clock" in clover.out), the kinetic
# energy of its last field summary.
clover() {  # ranks
  (cd "$work" && rm -f clover.out &&
    OMP_NUM_THREADS=1 mpirun --allow-run-as-root --oversubscribe -np "$1" \
      "$clover_dir/clover_leaf" > /dev/null 2>&1)
  local wall ke
  wall=$(grep "Wall clock" "$work/clover.out" | tail -1 | awk '{print $3}')
  ke=$(grep "step:" "$work/clover.out" | tail -1 | awk '{print $8}')
  echo "clover ranks=$1 wall_s=$wall steps=87 cells_advanced=$((960 * 960 * 87)) ke=$ke"
}
# mesoshock: the run loop's wall time (stats.wall_s), steps, cell updates, kinetic energy.
meso() {  # threads, extra flags
  local threads=$1
  shift
  "$client" run --scene "$scene" --threads "$threads" "$@" -o json --no-record |
    python3 -c "import json, sys; j = json.load(sys.stdin); s = j['stats']
print(f\"meso threads=$threads ${*:-skip} wall_s={s['wall_s']} steps={s['steps']} \"
      f\"cells_advanced={s['cell_updates']:.0f} ke={j['field_summary']['kinetic_energy']}\")"
}

for ((r = 0; r < rounds; ++r)); do
  clover 1
  meso 1 --no-skip-quiet
  meso 1
  clover 2
  meso 2 --no-skip-quiet
  meso 2
done | tee "$work/runs.txt"

python3 - "$work/runs.txt" <<'PY'
import re, statistics, sys
runs = {}
for line in open(sys.argv[1]):
    kv = dict(re.findall(r"(\w+)=(\S+)", line))
    code = line.split()[0]
    key = (code, kv.get("ranks") or kv.get("threads"), "noskip" if "--no-skip-quiet" in line else "skip")
    runs.setdefault(key, []).append(kv)
med = {}
for key, rs in sorted(runs.items()):
    wall = statistics.median(float(r["wall_s"]) for r in rs)
    cells = float(rs[0]["cells_advanced"])
    med[key] = wall
    print(f"{key[0]:6s} n={key[1]} {key[2]:6s} median {wall:7.3f} s over {len(rs)}  "
          f"steps {rs[0]['steps']:>4s}  {1e9 * wall / cells:6.1f} ns per cell-step  "
          f"KE {float(rs[0]['ke']):.5g}")
for n in ("1", "2"):
    c = med[("clover", n, "skip")]
    print(f"n={n}: mesoshock/CloverLeaf time to the answer {med[('meso', n, 'skip')] / c:.2f} "
          f"(skipping quiet rows), {med[('meso', n, 'noskip')] / c:.2f} (every cell every step)")
PY
