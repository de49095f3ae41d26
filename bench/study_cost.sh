#!/usr/bin/env bash
# The cost of a study: runs used and wall time of a transition study (default: ni-alloy-1,
# porosity 0.4, 0.74-0.88 um, fast, 4 seeds per velocity, 2 runs at a time), as docs/studies.md
# records it. Usage: bench/study_cost.sh [BUILD_DIR] [extra transition flags...]
set -euo pipefail
build=${1:-build}
shift || true
client="$build/client/mesoshock"
start=$(date +%s.%N)
out=$("$client" transition --material ni-alloy-1 --porosity 0.4 --d-min 0.74 --d-max 0.88 \
  --fidelity fast --seeds 4 --parallel 2 "$@" -o json 2>/dev/null)
end=$(date +%s.%N)
python3 - "$out" "$start" "$end" <<'PY'
import json, sys
r = json.loads(sys.argv[1])
wall = float(sys.argv[3]) - float(sys.argv[2])
print(f"runs {r['runs']}  wall {wall:.1f} s")
for b in r["boundaries"]:
    width = (b["high_km_s"] - b["low_km_s"]) / b["velocity_km_s"] if b["velocity_km_s"] else float("nan")
    print(f"{b['fidelity']:9s} {b['from']} -> {b['to']}: u* {b['velocity_km_s']:.4f} "
          f"[{b['low_km_s']:.4f}, {b['high_km_s']:.4f}] km/s ({100 * width:.1f}%), "
          f"P_st {b['p_st_gpa']:.3g} GPa, {'converged' if b['converged'] else b['note']}")
PY
