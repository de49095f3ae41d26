#!/usr/bin/env python3
"""How good the progress ETA is: runs beds with `mesoshock run` on a database of its own, reads
the run's stored progress (fraction, eta_s; written at most every 0.5 s) every 0.1 s while it
runs, and compares the ETA of the first report at or past each checkpoint with the time the run
actually took from there until its row reads succeeded.

    python3 scripts/eta_check.py [--mesoshock build/client/mesoshock] [--fidelity standard]

Prints one line per bed and checkpoint: the ETA then, the time that was actually left, and the
ETA's error relative to it (positive: it promised a later end). The reads lag the engine's
reports by up to 0.6 s and the end includes the result's measures (a few tenths of a second),
so errors below about 0.6 s / (time left) are not resolved.
"""
import argparse
import json
import os
import sqlite3
import subprocess
import tempfile
import time

# Beds of the paper's tables (scripts/paper_rows.json): two nickel, one steel, the steel weak.
BEDS = [
    ("ni-alloy-1", 0.4, 0.74, 0.88, 0.75),
    ("ni-alloy-1", 0.4, 0.74, 0.88, 1.1),
    ("stainless-steel", 0.4, 310, 440, 0.7),
    ("stainless-steel", 0.4, 310, 440, 1.29),
]
CHECKPOINTS = (0.25, 0.5, 0.75)


def measure(binary, bed, fidelity, along):
    material, porosity, d_min, d_max, u = bed
    with tempfile.TemporaryDirectory() as tmp:
        db = os.path.join(tmp, "eta.db")
        cmd = [binary, "run", "--material", material, "--porosity", str(porosity),
               "--d-min", str(d_min), "--d-max", str(d_max), "--velocity", str(u),
               "--fidelity", fidelity, "--particles-along", str(along), "--seed", "1",
               "--db", db, "-o", "json"]
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
        samples = []  # (local time, fraction, eta_s), one per stored report
        last = None
        end = None  # when the row first reads succeeded: the loop's end and the measures
        while proc.poll() is None and end is None:
            time.sleep(0.1)
            try:
                con = sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=1)
                row = con.execute("SELECT state, progress_json FROM jobs").fetchone()
                con.close()
            except sqlite3.Error:
                continue
            if not row:
                continue
            if row[0] == "succeeded":
                end = time.monotonic()
                break
            if row[0] != "running" or not row[1]:
                continue
            p = json.loads(row[1])
            key = (p.get("steps"), p.get("fraction"))
            if key != last:
                last = key
                samples.append((time.monotonic(), p.get("fraction", 0.0), p.get("eta_s", 0.0)))
        out = json.loads(proc.stdout.read())
        return samples, out["stats"]["wall_s"], end


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mesoshock", default="build/client/mesoshock")
    ap.add_argument("--fidelity", default="standard")
    ap.add_argument("--particles-along", type=int, default=10,
                    help="longer beds than the paper's 5 along, so that the 0.5 s reads resolve the ETA")
    args = ap.parse_args()
    print("bed | at | ETA s | left s | error")
    for bed in BEDS:
        samples, wall, end = measure(args.mesoshock, bed, args.fidelity, args.particles_along)
        if len(samples) < 4 or end is None:
            print(f"{bed}: too short to measure ({len(samples)} reports)")
            continue
        for c in CHECKPOINTS:
            at = next((s for s in samples if s[1] >= c), None)
            if not at:
                continue
            left = end - at[0]
            err = (at[2] - left) / left if left > 0 else float("nan")
            print(f"{bed[0]} {bed[1]} {bed[2]}-{bed[3]} um {bed[4]} km/s | f={at[1]:.2f} | "
                  f"{at[2]:.1f} | {left:.1f} | {100 * err:+.0f}% (wall {wall:.1f} s)")


if __name__ == "__main__":
    main()
