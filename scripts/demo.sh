#!/usr/bin/env bash
# The main job, end to end: bootstrap, build, start mesoshock-server on a loopback port with a
# scratch data directory, submit the paper's demo scene (ni-alloy-1, porosity 0.4,
# 0.74-0.88 um, 0.75 km/s: Table 10's dynamic row), stream it, print its regime, then draw the
# job's particle map and energy profiles (Fig. 5) with `mesoshock plot` and print their paths.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/bootstrap.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)" --target mesoshock mesoshock-server

out=${MESOSHOCK_DEMO_DIR:-$PWD/out/demo}
mkdir -p "$out"
log="$out/server.log"
./build/server/mesoshock-server --listen 127.0.0.1:0 --data-dir "$out/server-data" --workers 1 \
  >"$out/server.out" 2>"$log" &
server_pid=$!
trap 'kill -TERM $server_pid 2>/dev/null; wait $server_pid 2>/dev/null || true' EXIT
for _ in $(seq 1 100); do
  grep -q "listening on" "$out/server.out" 2>/dev/null && break
  sleep 0.1
done
addr=$(sed -n 's/^listening on //p' "$out/server.out" | head -n 1)
[ -n "$addr" ] || { echo "demo: the server did not start; see $log" >&2; exit 3; }
echo "demo: mesoshock-server listening on $addr (log: $log)"

scene=(--material ni-alloy-1 --porosity 0.4 --d-min 0.74 --d-max 0.88 --velocity 0.75)
./build/client/mesoshock submit --server "$addr" "${scene[@]}" --label campaign=demo --watch
id=$(./build/client/mesoshock list --server "$addr" --label campaign=demo --output json |
     python3 -c 'import json,sys; print(json.load(sys.stdin)["jobs"][0]["id"])')
# (--watch has printed the result table; keep its JSON for the regime line below.)
./build/client/mesoshock result "$id" --server "$addr" --output json > "$out/result.json"
regime=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["regime"])' "$out/result.json")

# The figures of the same job, drawn by the client from what the server stored: the particle
# map at the end beside the energy profiles of the last frame (Fig. 5), Figs. 4 and 15.
./build/client/mesoshock plot "$id" --server "$addr" --out "$out/demo" --output json > "$out/plot.json"
echo "demo: job $id regime $regime"
python3 - "$out/plot.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))
for path in p["figures"]:
    print("demo: figure  %s" % path)
if "particles_not_drawn" in p:
    print("demo: particle map not drawn: %s" % p["particles_not_drawn"])
PY
