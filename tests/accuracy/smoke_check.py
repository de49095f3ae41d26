#!/usr/bin/env python3
"""Smoke test of scripts/convergence.py at a tiny cost: 5 resolutions, 2 seeds, one velocity,
a 4 x 3 particle bed. Checks the markdown (a row per resolution, finite errors, exactly 0 at
the finest, the reference), the PNG (signature, IHDR size) and the JSON, and that --from-json
renders the same tables."""
import argparse
import json
import math
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from png_read import SIGNATURE, read_png  # noqa: E402

RESOLUTIONS = [4, 5, 6, 7, 8]
SEEDS = [1, 2]
N_ERRORS = 5  # E_int, E_mkin, P_cal, rho_f, Delta/d
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def table_rows(md):
    """The rows of the per-velocity tables: lists of cells, keyed by the first cell."""
    rows = {}
    in_table = False
    for line in md.splitlines():
        if line.startswith("| cells/d | preset |"):
            in_table = True
            continue
        if in_table and line.startswith("|---"):
            continue
        if in_table and line.startswith("|"):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            rows[cells[0]] = cells
            continue
        in_table = False
    return rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scripts", required=True)
    ap.add_argument("--mesoshock", required=True)
    ap.add_argument("--work", required=True)
    args = ap.parse_args()
    os.makedirs(args.work, exist_ok=True)
    md_path, png_path, json_path = (os.path.join(args.work, "accuracy." + e) for e in ("md", "png", "json"))
    for p in (md_path, png_path, json_path):
        if os.path.exists(p):
            os.remove(p)
    script = os.path.join(args.scripts, "convergence.py")
    cmd = [sys.executable, script, "--mesoshock", args.mesoshock,
           "--resolutions", ",".join(map(str, RESOLUTIONS)), "--seeds", ",".join(map(str, SEEDS)),
           "--velocities", "0.75", "--particles-across", "4", "--particles-along", "3", "--jobs", "2",
           "--out", md_path, "--png", png_path, "--json", json_path]
    t0 = time.time()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    print(f"convergence.py: exit {proc.returncode} in {time.time() - t0:.1f} s")
    if proc.returncode != 0:
        print(proc.stdout, proc.stderr)
        return 1

    md = open(md_path).read()
    rows = table_rows(md)
    for n in RESOLUTIONS:
        check(str(n) in rows, f"markdown has a row for {n} cells per diameter")
    finest = str(max(RESOLUTIONS))
    for key, cells in rows.items():
        errs = cells[5:5 + N_ERRORS]
        for e in errs:
            try:
                v = float(e.strip("*"))
            except ValueError:
                v = float("nan")
            check(math.isfinite(v), f"row {key}: error {e!r} is a finite number")
        if key == finest:
            check(all(e == "0.00" for e in errs), f"finest row errors are 0: {errs}")
            check("reference" in cells[1], "finest row is marked as the reference")
        if key == "8":
            check("fast" in cells[1], "8 cells per diameter is marked as the fast preset")
    check("noise floor" in rows, "markdown has the noise-floor row")
    check("at commit `" in md, "header names the commit")
    check("scripts/convergence.py" in md.splitlines()[2], "header names the command")

    data = json.load(open(json_path))
    check(len(data["runs"]) == len(RESOLUTIONS) * len(SEEDS), "JSON holds every run")
    check(not [r for r in data["runs"] if "failed" in r], "no run failed")
    for v in data["summary"]:
        for r in v["rows"]:
            for q, e in r["error_pct"].items():
                check(e is not None and math.isfinite(e), f"JSON error {q} at {r['cells_per_diameter']} finite")
                if r["cells_per_diameter"] == max(RESOLUTIONS):
                    check(e == 0.0, f"JSON error {q} at the finest is exactly 0 (got {e})")

    png = open(png_path, "rb").read()
    check(png[:8] == SIGNATURE, "PNG signature")
    sys.path.insert(0, args.scripts)
    import convergence  # noqa: E402
    w, h, depth, ctype, raw = read_png(png)
    check((w, h) == convergence.PNG_SIZE, f"PNG IHDR is {convergence.PNG_SIZE}, got {(w, h)}")
    check((depth, ctype) == (8, 2), "PNG is 8-bit RGB")
    check(len(raw) == h * (1 + 3 * w), "IDAT decompresses to height * (1 + 3 * width) bytes")

    md2_path = os.path.join(args.work, "accuracy-rerender.md")
    proc = subprocess.run([sys.executable, script, "--from-json", json_path, "--out", md2_path,
                           "--png", os.path.join(args.work, "accuracy-rerender.png"),
                           "--mesoshock", args.mesoshock],
                          capture_output=True, text=True)
    check(proc.returncode == 0, "--from-json re-renders: " + proc.stderr.strip())
    if proc.returncode == 0:
        tables = [x for x in md.splitlines() if x.startswith("|")]
        tables2 = [x for x in open(md2_path).read().splitlines() if x.startswith("|")]
        check(tables == tables2, "--from-json gives the same tables")

    print(f"{len(failures)} failure(s); total {time.time() - t0:.1f} s")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
