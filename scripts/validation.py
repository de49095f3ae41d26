#!/usr/bin/env python3
"""Runs every computed condition of the seed paper (Tables 2-18) with the mesoshock CLI and
writes docs/validation.md: each paper row beside ours, with the differences.

By default each row is run as the validation test runs it: the paper's stationary-shock
quantities in a bulk powder, i.e. cut sides, 20 particles along the shock and packing seeds 1-4,
with the median of each value and the most frequent label (docs/validation-notes.md says why).
`--bed-sides walls --particles-along 0 --seeds 1` runs the rows as the paper's tables list them
(5 particles along, the deposition box), one packing each.

    python3 scripts/validation.py [--mesoshock build/client/mesoshock] [--fidelity standard]
                                  [--bed-sides cut] [--particles-along 20] [--seeds 4] [--seed 1]
                                  [--jobs 2] [--out docs/validation.md] [--json out.json]
    python3 scripts/validation.py --from-json saved.json [...]   # its own --json, or seed_spread.py's
"""
import argparse
import collections
import concurrent.futures
import json
import os
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
# The CLI's regime labels to the paper's abbreviations. The protobuf enum names are the spelling
# of results recorded before the labels (docs/validation-*.json): read as the same regimes.
REGIME = {"quasistatic": "QS", "transitional": "QDL", "dynamic": "D",
          "REGIME_QUASISTATIC": "QS", "REGIME_QUASISTATIC_DYNAMIC_LOCALLY": "QDL",
          "REGIME_DYNAMIC": "D"}


def run_row(binary, row, fidelity, seed, bed_sides):
    cmd = [binary, "run", "--material", row["material"], "--porosity", str(row["porosity"]),
           "--d-min", str(row["d_min"]), "--d-max", str(row["d_max"]), "--velocity", str(row["u"]),
           "--particles-along", str(row["along"]), "--fidelity", fidelity, "--seed", str(seed),
           "--bed-sides", bed_sides, "--no-record", "--output", "json"]
    t0 = time.time()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        return {"_failed": (proc.stderr.strip().splitlines() or ["exit %d" % proc.returncode])[-1],
                "_wall": time.time() - t0}
    res = json.loads(proc.stdout.strip().splitlines()[-1])
    res["_wall"] = time.time() - t0
    return res


def run_seeds(binary, rows, fidelity, seeds, bed_sides, jobs):
    """Every row at every seed, `jobs` runs at a time; per row the results in seed order."""
    tasks = [(i, s) for i in range(len(rows)) for s in seeds]
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as ex:
        done = list(ex.map(lambda t: run_row(binary, rows[t[0]], fidelity, t[1], bed_sides), tasks))
    per_row = [[] for _ in rows]
    for (i, _), res in zip(tasks, done):
        per_row[i].append(res)
    return per_row


def majority(labels):
    """The most frequent of the labels, or None when two share the top count (no match)."""
    ranked = collections.Counter(labels).most_common()
    if not ranked or (len(ranked) > 1 and ranked[1][1] == ranked[0][1]):
        return None
    return ranked[0][0]


MEDIAN_KEYS = ("rho_final_g_cc", "p_st_gpa", "p_cal_gpa", "e_int_kj_kg", "e_mkin_kj_kg",
               "shock_width_over_d")


def combine(runs):
    """One row over its seeds: the median of each value, the most frequent label (or no label
    when two share the top count) and the summed wall time; failed seeds are left out."""
    ok = [o for o in runs if "_failed" not in o]
    wall = sum(o.get("_wall", 0.0) for o in runs)
    if not ok:
        return {"_failed": runs[0]["_failed"] if runs else "no run", "_wall": wall}
    out = {k: statistics.median(o[k] for o in ok) for k in MEDIAN_KEYS}
    counts = collections.Counter(o["regime"] for o in ok)
    out["regime"] = majority(o["regime"] for o in ok)
    out["_labels"] = {REGIME[k]: v for k, v in counts.items()}
    out["_wall"] = wall
    out["_seeds"] = len(ok)
    return out


def label_text(o):
    if o["regime"] is None:
        return "tie " + "/".join(f"{k}{v}" for k, v in sorted(o["_labels"].items()))
    text = REGIME[o["regime"]]
    if len(o.get("_labels", {})) > 1:  # not every seed agreed
        text += " (" + ", ".join(f"{k} {v}" for k, v in sorted(o["_labels"].items())) + ")"
    return text


def num(v, digits):
    return "nan" if v is None else f"{v:.{digits}f}"


def pct(ours, paper):
    if paper == 0 or ours is None:
        return ""
    return f"{100.0 * (ours - paper) / paper:+.0f}%"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mesoshock", default=os.path.join(ROOT, "build", "client", "mesoshock"))
    ap.add_argument("--fidelity", default="standard")
    ap.add_argument("--seed", type=int, default=1, help="the first packing seed")
    ap.add_argument("--seeds", type=int, default=4, help="packing seeds per row, >= 1")
    ap.add_argument("--particles-along", type=int, default=20,
                    help="every row this many particles long; 0: the paper's own (5, or 11)")
    ap.add_argument("--bed-sides", default="cut", choices=["walls", "cut"],
                    help="the beds' side edges (mesoshock run --bed-sides)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "validation.md"))
    ap.add_argument("--json", default="", help="also save the raw results here")
    ap.add_argument("--from-json", default="", help="render saved results instead of running")
    ap.add_argument("--note", default="", help="a line to put under the title")
    args = ap.parse_args()
    if args.seeds < 1:
        ap.error(f"--seeds must be at least 1 (got {args.seeds})")
    if args.particles_along and not 1 <= args.particles_along <= 100:  # the engine's range
        ap.error(f"--particles-along must be in [1, 100] (got {args.particles_along})")
    rows = json.load(open(os.path.join(HERE, "paper_rows.json")))["rows"]
    if args.from_json:
        saved = json.load(open(args.from_json))
        if isinstance(saved, dict):  # scripts/seed_spread.py's: its settings and seeds per row
            meta = saved["meta"]
            args.fidelity, args.bed_sides = meta["fidelity"], meta["bed_sides"]
            args.particles_along, args.seed, args.seeds = meta.get("along", 0), meta["first_seed"], meta["seeds"]
            per_row = saved["per_row"]
        else:  # this script's own; settings other than the seed count come from the flags
            per_row = [x.get("seeds", [x["ours"]]) for x in saved]
            args.seeds = len(per_row[0])
    else:
        run_rows = [dict(r, along=args.particles_along) if args.particles_along else r for r in rows]
        per_row = run_seeds(args.mesoshock, run_rows, args.fidelity,
                            range(args.seed, args.seed + args.seeds), args.bed_sides, args.jobs)
    results = [combine(runs) if len(runs) > 1 else runs[0] for runs in per_row]
    if args.json:
        json.dump([{"paper": r, "ours": o, "seeds": runs} for r, o, runs in zip(rows, results, per_row)],
                  open(args.json, "w"), indent=1)
    along = args.particles_along

    lines = []
    lines.append("# Validation against the seed paper\n")
    flags = (f"--fidelity {args.fidelity} --bed-sides {args.bed_sides} --particles-along {along} "
             f"--seeds {args.seeds} --seed {args.seed}")
    how = (f"every row is {args.seeds} `mesoshock run`s (packing seeds {args.seed}-{args.seed + args.seeds - 1}), "
           "shown as the median of each value and the most frequent label (the counts where the seeds "
           "differ; a tie is no match)" if args.seeds > 1 else f"every row is one `mesoshock run` (seed {args.seed})")
    shape = (f"{along} particles along the shock" if along else "the paper's 5 particles along (11 for the long row)")
    lines.append(f"Regenerated by `python3 scripts/validation.py {flags}`: {how}, {shape}, "
                 f"{'cut' if args.bed_sides == 'cut' else 'wall'} sides. Paper values from Tables 2-18; "
                 "energies in kJ/kg of fully dense material, pressures in GPa, densities in g/cm^3. "
                 "Labels: QS quasistatic, QDL quasistatic-dynamic-locally, D dynamic.\n")
    if args.note:
        lines.append(args.note + "\n")
    agree = sum(1 for r, o in zip(rows, results)
                if "_failed" not in o and o["regime"] is not None and REGIME[o["regime"]] == r["regime"])
    failed = [r for r, o in zip(rows, results) if "_failed" in o]
    lines.append(f"**Regime labels: {agree} of {len(rows)} rows match the paper"
                 + (f"; {len(failed)} run(s) failed (listed in the table)" if failed else "") + ".**\n")
    lines.append("| table | material | phi | d (um) | u (km/s) | along | regime paper / ours | rho_f paper / ours | P_st paper / ours | P_cal paper / ours | E_int paper / ours | E_mkin paper / ours | Delta/d paper / ours | wall (s) |")
    lines.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r, o in zip(rows, results):
        head = (f"| {r['table']} | {r['material']} | {r['porosity']} | {r['d_min']}-{r['d_max']} | {r['u']} | {along or r['along']} ")
        if "_failed" in o:
            lines.append(head + f"| {r['regime']} / **run failed**: {o['_failed']} | | | | | | | {o['_wall']:.1f} |")
            continue
        reg = label_text(o)
        mark = "" if o["regime"] is not None and REGIME[o["regime"]] == r["regime"] else " **differs**"
        width = f"{r['width']} / {num(o['shock_width_over_d'], 2)}" if "width" in r else f"- / {num(o['shock_width_over_d'], 2)}"
        lines.append(
            head + f"| {r['regime']} / {reg}{mark} "
            f"| {r['rho_f']} / {num(o['rho_final_g_cc'], 2)} ({pct(o['rho_final_g_cc'], r['rho_f'])}) "
            f"| {r['p_st']} / {num(o['p_st_gpa'], 2)} ({pct(o['p_st_gpa'], r['p_st'])}) "
            f"| {r['p_cal']} / {num(o['p_cal_gpa'], 2)} ({pct(o['p_cal_gpa'], r['p_cal'])}) "
            f"| {r['e_int']} / {num(o['e_int_kj_kg'], 1)} ({pct(o['e_int_kj_kg'], r['e_int'])}) "
            f"| {r['e_mkin']} / {num(o['e_mkin_kj_kg'], 1)} ({pct(o['e_mkin_kj_kg'], r['e_mkin'])}) "
            f"| {width} | {o['_wall']:.1f} |")
    lines.append("")
    lines.append("How each of our numbers is measured (engine/src/run/powder_diagnostics.cpp): rho_f is the mean "
                 "density over the middle of the compacted layer (20-60% of the way from the piston face to the "
                 "front), averaged over the frames once two diameters are compacted; P_st is eq (38) with that "
                 "rho_f; P_cal = (P_max + P_min)/2 of the row-averaged pressure over the same layer; E_int is the "
                 "internal energy at the row nearest the front where the pores have closed; E_mkin is the peak "
                 "of the microkinetic energy profile (eq 36, its macrokinetic part from the plain mean of u_y "
                 "across the row, as printed) across the front, averaged over the same frames; Delta/d is the "
                 "0.1-0.9 rise of the "
                 "mean particle velocity over the mean diameter. Energies are divided by the solid density, as "
                 "the paper's tables.\n")
    lines.append("The same rows over packing seeds 1-8, with the spread of single frames and the paper's own "
                 "spread between rows that differ only in particle size: docs/validation-seeds.md "
                 "(`python3 scripts/seed_spread.py`). What differs from the paper, and what was ruled out: docs/validation-notes.md.\n")
    # The transition finder's section (scripts/validation_transitions.py) stays as it was.
    old = open(args.out).read() if os.path.exists(args.out) else ""
    begin, end = "<!-- transitions: written by scripts/validation_transitions.py -->", "<!-- /transitions -->"
    a, b = old.find(begin), old.find(end)
    if a >= 0 and b > a:
        lines.append(old[a:b + len(end)])
    open(args.out, "w").write("\n".join(lines) + "\n")
    print(f"wrote {args.out}: {agree}/{len(rows)} labels match")
    return 0


if __name__ == "__main__":
    sys.exit(main())
