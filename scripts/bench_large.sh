#!/usr/bin/env bash
# The large powder scene: 1000 particles (40 across x 25 along), ni-alloy-1, porosity 0.4,
# d in [0.74, 0.88] um, piston 0.75 km/s, 20 cells per diameter (924 x 588 cells, 5 material slots).
# Runs it once under /usr/bin/time -v and prints the result JSON, the wall time and the peak
# resident memory. Takes many minutes.
#
#   scripts/bench_large.sh [--threads N] [--bench PATH | --cli PATH] [--out DIR] [--timeout S]
#
# By default the run goes through the bench program (built from this tree into build-bench,
# or the one given with --bench: `mesoshock_bench --run large N`, which calls run_powder as
# the CLI does). With --cli it goes through the CLI instead (e.g. build/client/mesoshock),
# with the same scene flags. --timeout stops the run after S seconds (the wall time and peak
# memory are still reported): at this resolution the time step collapses (docs/performance.md).
set -euo pipefail
cd "$(dirname "$0")/.."
threads=1
cli=""
bench=""
out=build-bench/large
timeout_s=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --threads) threads="$2"; shift 2 ;;
    --cli) cli="$2"; shift 2 ;;
    --bench) bench="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --timeout) timeout_s="$2"; shift 2 ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) echo "unknown argument: $1" >&2; exit 2 ;;
  esac
done
mkdir -p "$out"
if [[ ! -x /usr/bin/time ]]; then
  echo "/usr/bin/time is missing (apt-get install time)" >&2
  exit 1
fi
if [[ -n "$cli" ]]; then
  cmd=("$cli" run --material ni-alloy-1 --porosity 0.4 --d-min 0.74 --d-max 0.88 --velocity 0.75
       --particles-across 40 --particles-along 25 --cells-per-diameter 20 --threads "$threads"
       --no-record --output json)
else
  if [[ -z "$bench" ]]; then
    # Brought up to date with the tree (incremental when nothing changed).
    source scripts/bench_binary.sh
    build_bench_binary
  fi
  cmd=("$bench" --run large "$threads")
fi
echo "running: ${cmd[*]}" >&2
if [[ "$timeout_s" != 0 ]]; then cmd=(timeout --signal=TERM "$timeout_s" "${cmd[@]}"); fi
status=0
/usr/bin/time -v -o "$out/time.txt" "${cmd[@]}" >"$out/result.json" || status=$?
cat "$out/result.json"
wall=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$out/time.txt")
rss_kb=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$out/time.txt")
echo "wall clock: $wall"
echo "peak resident memory: $((rss_kb / 1024)) MiB ($rss_kb kB)"
if [[ $status -ne 0 ]]; then echo "the run did not finish (exit status $status)" >&2; fi
exit $status
