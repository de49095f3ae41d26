#!/usr/bin/env python3
"""How much of each validation row is the packing's chance: runs every computed condition of the
seed paper (Tables 2-18) over several packing seeds and writes docs/validation-seeds.md, with per
row the regime labels over the seeds, the median and range of E_mkin, E_mkin/E_ds and E_int, and
where the paper's own value falls in that range. It also sets beside each other the paper's rows
that the model makes physically identical (same material, porosity, velocity and length, sizes
in the same ratio: the model has no length scale, section 3.3.3), which is the spread the paper
itself shows for one condition.

    python3 scripts/seed_spread.py [--seeds 8] [--first-seed 1] [--fidelity standard]
                                   [--bed-sides walls|cut] [--jobs 2] [--out FILE.md]
                                   [--json out.json] [--from-json saved.json]
"""
import argparse
import collections
import json
import os
import statistics
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
from preset_trade import git_head  # noqa: E402
from validation import REGIME, majority, run_seeds  # noqa: E402  (one way to run the rows, shared)

LABELS = ("QS", "QDL", "D")


def equivalent_key(row):
    """Rows the model cannot tell apart: only the absolute particle size differs."""
    return (row["material"], row["porosity"], row["u"], row.get("paper_along", row["along"]),
            round(row["d_max"] / row["d_min"], 2))


def paper_spread(rows):
    """Groups of two or more paper rows that differ only in absolute size, with the ratio of the
    largest to the smallest E_mkin and E_int the paper gives for them."""
    groups = collections.OrderedDict()
    for r in rows:
        groups.setdefault(equivalent_key(r), []).append(r)
    out = []
    for key, members in groups.items():
        if len(members) < 2:
            continue
        mk = [m["e_mkin"] for m in members]
        ei = [m["e_int"] for m in members]
        out.append({"key": key, "members": members, "e_mkin_ratio": max(mk) / min(mk),
                    "e_int_ratio": max(ei) / min(ei)})
    return out


def summarise(paper, runs):
    """One row's seeds: labels, medians and ranges; failed runs are counted, not used."""
    ok = [o for o in runs if "_failed" not in o]
    s = {"n": len(runs), "failed": [o["_failed"] for o in runs if "_failed" in o],
         "labels": collections.Counter(REGIME[o["regime"]] for o in ok)}
    if not ok:
        return s
    e_d = statistics.median(o["e_d_kj_kg"] for o in ok)
    for key, name in (("e_mkin_kj_kg", "e_mkin"), ("e_int_kj_kg", "e_int")):
        vals = sorted(o[key] for o in ok)
        s[name] = (statistics.median(vals), vals[0], vals[-1])
    s["ratio"] = tuple(v / e_d for v in s["e_mkin"]) if e_d > 0 else None
    s["paper_ratio"] = paper["e_mkin"] / e_d if e_d > 0 else None
    s["majority"] = majority(s["labels"].elements())  # None on a tie: no match
    s["e_mkin_in_range"] = s["e_mkin"][1] <= paper["e_mkin"] <= s["e_mkin"][2]
    # Each run's E_mkin is the mean of its frames' peaks; the paper read one moment. The lowest
    # and highest single frame over all seeds bound what a one-moment reading could give.
    frames = [o["e_mkin_frames_kj_kg"] for o in ok if o.get("e_mkin_frames_kj_kg", {}).get("frames")]
    if frames:
        s["frame_range"] = (min(f["min"] for f in frames), max(f["max"] for f in frames))
        s["paper_in_frames"] = s["frame_range"][0] <= paper["e_mkin"] <= s["frame_range"][1]
    return s


def spread_text(triple, digits):
    if triple is None:
        return "-"
    med, lo, hi = triple
    return f"{med:.{digits}f} [{lo:.{digits}f}-{hi:.{digits}f}]"


def frames_text(lo_hi):
    return "-" if lo_hi is None else f"{lo_hi[0]:.1f}-{lo_hi[1]:.1f}"


def ratio_text(x):
    return "-" if x is None else f"{x:.2f}"  # None: E_ds = 0 (a fluid), always dynamic


def render(rows, per_row, meta):
    """The report. per_row[i] is the list of result objects of row i over the seeds."""
    sums = [summarise(p, runs) for p, runs in zip(rows, per_row)]
    ran = [(p, s) for p, s in zip(rows, sums) if "e_mkin" in s]
    majority = sum(1 for p, s in ran if s["majority"] == p["regime"])
    seen = sum(1 for p, s in ran if s["labels"][p["regime"]] > 0)
    in_range = sum(1 for p, s in ran if s["e_mkin_in_range"])
    framed = [(p, s) for p, s in ran if "frame_range" in s]
    in_frames = sum(1 for p, s in framed if s["paper_in_frames"])
    below_frames = sum(1 for p, s in framed if p["e_mkin"] < s["frame_range"][0])
    n_fail = sum(len(s["failed"]) for s in sums)
    n_none = len(rows) - len(ran)  # rows whose every seed failed: counted against, not dropped
    ties = sum(1 for p, s in ran if s["majority"] is None)
    sides = "" if meta["bed_sides"] == "walls" else f" --bed-sides {meta['bed_sides']}"
    seeds = f"{meta['first_seed']}-{meta['first_seed'] + meta['seeds'] - 1}"
    json_arg = f" --json {meta['json']}" if meta.get("json") else ""  # the raw results beside it
    if meta.get("along"):
        json_arg = f" --particles-along {meta['along']}" + json_arg
    lines = ["# Validation rows over packing seeds\n",
             f"Regenerated by `python3 scripts/seed_spread.py --seeds {meta['seeds']} --first-seed "
             f"{meta['first_seed']} --fidelity {meta['fidelity']}{sides}{json_arg}` at commit {meta['commit']}: "
             f"every row of the paper's tables (scripts/paper_rows.json) run with packing seeds {seeds}, one `mesoshock run` "
             "each. The paper ran one packing per condition. Energies in kJ/kg of fully dense "
             "material; E_ds is the geometrically necessary energy of the classifier "
             "(docs/materials.md), which calls a run QS below E_mkin/E_ds = 0.37 and D from 0.72. "
             "Ranges are the smallest and largest seed; a run's E_mkin is the mean of the peaks of its "
             "frames after two diameters of compaction, and the column \"one frame\" gives the lowest "
             "and highest of those single peaks over all seeds.\n",
             f"- The paper's label is our most frequent label on **{majority} of {len(rows)}** rows "
             f"and is given by at least one seed on **{seen} of {len(rows)}**"
             + (f"; {ties} row(s) have two labels tied for most frequent, which counts as no match"
                if ties else "") + ".",
             f"- The paper's E_mkin lies inside our range over the seeds on {in_range} of {len(rows)} "
             "rows."]
    if framed:
        lines.append(f"- It lies between the lowest and the highest single frame's peak (over all "
                     f"seeds) on {in_frames} of {len(rows)} rows, and below every frame's peak on "
                     f"{below_frames}. A one-moment reading, as the paper's, is one such frame.")
    if n_fail:
        lines.append(f"- {n_fail} run(s) failed; they are listed in the table and not counted"
                     + (f" ({n_none} row(s) have no run at all and count as no match)" if n_none else "")
                     + ".")
    lines.append("")
    lines.append("| table | material | phi | d (um) | u (km/s) | along | label paper | ours QS / QDL / D "
                 "| E_mkin paper | E_mkin ours | one frame, all seeds | E_mkin/E_ds paper | E_mkin/E_ds ours | E_int paper "
                 "| E_int ours |")
    lines.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for p, s in zip(rows, sums):
        head = f"| {p['table']} | {p['material']} | {p['porosity']} | {p['d_min']}-{p['d_max']} | {p['u']} | {p['along']} "
        counts = " / ".join(str(s["labels"][lab]) for lab in LABELS)
        if s["failed"]:
            counts += f" ({len(s['failed'])} failed: {s['failed'][0]})"
        if "e_mkin" not in s:
            lines.append(head + f"| {p['regime']} | {counts} | {p['e_mkin']} | - | - | - | - | {p['e_int']} | - |")
            continue
        bold = "" if s["majority"] == p["regime"] else "**"  # the paper's label is not ours
        lines.append(
            head + f"| {p['regime']} | {bold}{counts}{bold} | {p['e_mkin']} "
            f"| {spread_text(s['e_mkin'], 1)} | {frames_text(s.get('frame_range'))} | {ratio_text(s['paper_ratio'])} | {spread_text(s['ratio'], 2)} "
            f"| {p['e_int']} | {spread_text(s['e_int'], 1)} |")
    lines.append("")
    groups = paper_spread(rows)
    if groups:
        lines.append("## The paper's own spread\n")
        lines.append("The model has no length scale (no rate dependence, no heat conduction), so rows "
                     "that differ only in the absolute particle size are one condition twice, and the "
                     "paper reports perfect scaling of the deformed geometry (section 3.3.3). It does "
                     "not say whether those runs shared a packing or how their moments were chosen. "
                     "Its values for them:\n")
        lines.append("| material | phi | u (km/s) | sizes (um) | E_mkin paper | max/min | E_int paper | max/min |")
        lines.append("|---|---|---|---|---|---|---|---|")
        for g in groups:
            mat, phi, u, _, _ = g["key"]
            sizes = ", ".join(f"{m['d_min']}-{m['d_max']}" for m in g["members"])
            mk = ", ".join(str(m["e_mkin"]) for m in g["members"])
            ei = ", ".join(str(m["e_int"]) for m in g["members"])
            lines.append(f"| {mat} | {phi} | {u} | {sizes} | {mk} | {g['e_mkin_ratio']:.2f} | {ei} "
                         f"| {g['e_int_ratio']:.2f} |")
        lines.append("")
    return "\n".join(lines) + "\n"


def default_report_name(meta):
    """docs/ file name for runs made with these settings, so that reports do not overwrite each
    other: validation-seeds[-cut][-alongN][-fast|-fine].md."""
    name = "validation-seeds" + ("" if meta["bed_sides"] == "walls" else "-cut")
    name += f"-along{meta['along']}" if meta.get("along") else ""
    name += "" if meta["fidelity"] == "standard" else f"-{meta['fidelity']}"
    return name + ".md"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mesoshock", default=os.path.join(ROOT, "build", "client", "mesoshock"))
    ap.add_argument("--fidelity", default="standard", choices=["fast", "standard", "fine"])
    ap.add_argument("--bed-sides", default="walls", choices=["walls", "cut"])
    ap.add_argument("--seeds", type=int, default=8, help="how many seeds per row, >= 2")
    ap.add_argument("--first-seed", type=int, default=1)
    ap.add_argument("--particles-along", type=int, default=0,
                    help="run every row this many particles long (default: the paper's 5, or 11)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default="",
                    help="default docs/validation-seeds.md, docs/validation-seeds-cut.md for cut sides, "
                         "-alongN and -fast or -fine added for those runs")
    ap.add_argument("--json", default="", help="also save the raw results here")
    ap.add_argument("--from-json", default="", help="render saved results instead of running")
    args = ap.parse_args()
    if args.seeds < 2:
        ap.error(f"--seeds must be at least 2 (got {args.seeds})")
    if args.first_seed < 0:
        ap.error(f"--first-seed must be >= 0 (got {args.first_seed})")
    if args.particles_along and not 1 <= args.particles_along <= 100:  # the engine's range
        ap.error(f"--particles-along must be in [1, 100] (got {args.particles_along})")
    rows = json.load(open(os.path.join(HERE, "paper_rows.json")))["rows"]
    meta = {"seeds": args.seeds, "first_seed": args.first_seed, "fidelity": args.fidelity,
            "bed_sides": args.bed_sides, "along": args.particles_along, "commit": git_head()}
    saved = json.load(open(args.from_json)) if args.from_json else None
    if saved:
        meta.update(saved["meta"])
    if meta.get("along"):  # every row as long as asked, not as the paper ran it
        rows = [dict(r, along=meta["along"], paper_along=r["along"]) for r in rows]
    if saved:
        per_row = saved["per_row"]
    else:
        per_row = run_seeds(args.mesoshock, rows, args.fidelity,
                            range(args.first_seed, args.first_seed + args.seeds), args.bed_sides, args.jobs)
    if args.json:
        json.dump({"meta": meta, "per_row": per_row}, open(args.json, "w"), indent=1)
    saved_to = args.json or args.from_json
    if saved_to:
        meta["json"] = os.path.relpath(os.path.abspath(saved_to), ROOT)
    if not args.out:  # after --from-json: the saved runs' own settings choose the default
        args.out = os.path.join(ROOT, "docs", default_report_name(meta))
    md = render(rows, per_row, meta)
    open(args.out, "w").write(md)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
