#!/usr/bin/env python3
"""Mesh convergence of the powder-bed results, and what the fidelity presets cost.

Runs the seed paper's ni-alloy-1, porosity 0.4, d = 0.74-0.88 um bed at each piston velocity,
resolution (cells per mean diameter) and packing seed with the mesoshock CLI, measures each
result against the reference run of the same seed (the finest resolution at which every seed
ran), sets that beside the seed-to-seed spread at the reference (the packing noise floor), and
writes docs/accuracy.md and a PNG of error against wall time.

    python3 scripts/convergence.py [--resolutions 6,8,10,14,20,28] [--seeds 1,2,3]
                                   [--velocities 0.22,0.75,1.1] [--jobs 2]
                                   [--out docs/accuracy.md] [--png docs/accuracy_error_vs_time.png]
                                   [--json results.json] [--from-json results.json]
"""
import argparse
import concurrent.futures
import hashlib
import json
import math
import os
import shlex
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
# The hand-written sections of docs/accuracy.md ("The envelope: ..."), kept from the first on
# when the file is regenerated.
KEPT_SECTION = "## The envelope"

# The CLI's regime labels to the paper's abbreviations. The protobuf enum names are the spelling
# of results recorded before the labels (docs/validation-*.json): read as the same regimes.
REGIME = {"quasistatic": "QS", "transitional": "QDL", "dynamic": "D",
          "REGIME_QUASISTATIC": "QS", "REGIME_QUASISTATIC_DYNAMIC_LOCALLY": "QDL",
          "REGIME_DYNAMIC": "D"}
# engine/src/run/fidelity.hpp
PRESETS = {8.0: "fast", 10.0: "standard", 20.0: "fine"}
# (result key, name in the tables, unit)
QUANTITIES = [("e_int_kj_kg", "E_int", "kJ/kg"), ("e_mkin_kj_kg", "E_mkin", "kJ/kg"),
              ("p_cal_gpa", "P_cal", "GPa"), ("rho_final_g_cc", "rho_f", "g/cm^3"),
              ("shock_width_over_d", "Delta/d", "")]
COLORS = [(214, 39, 40), (31, 119, 180), (44, 160, 44), (148, 103, 189), (255, 127, 14)]
MARKERS = ["o", "s", "^", "d", "x"]
PNG_SIZE = (1500, 700)


def csv_floats(s):
    return [float(x) for x in s.split(",") if x.strip()]


def csv_ints(s):
    return [int(x) for x in s.split(",") if x.strip()]


def fmt_n(n):
    return f"{n:g}"


def run_one(binary, scene, velocity, cpd, seed):
    cmd = [binary, "run", "--material", scene["material"], "--porosity", str(scene["porosity"]),
           "--d-min", str(scene["d_min"]), "--d-max", str(scene["d_max"]), "--velocity", str(velocity),
           "--cells-per-diameter", fmt_n(cpd), "--seed", str(seed), "--no-record", "--output", "json"]
    if scene.get("particles_across"):
        cmd += ["--particles-across", str(scene["particles_across"])]
    if scene.get("particles_along"):
        cmd += ["--particles-along", str(scene["particles_along"])]
    if scene.get("frames"):
        cmd += ["--frames", str(scene["frames"])]
    out = {"velocity": velocity, "cells_per_diameter": cpd, "seed": seed}
    t0 = time.time()
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True)
    except OSError as e:
        out["process_wall_s"] = time.time() - t0
        out["failed"] = f"could not start {binary}: {e}"
        return out
    out["process_wall_s"] = time.time() - t0
    if proc.returncode != 0:
        out["failed"] = (proc.stderr.strip().splitlines() or ["exit %d" % proc.returncode])[-1]
        return out
    try:
        out["result"] = json.loads(proc.stdout.strip().splitlines()[-1])
    except (IndexError, ValueError):
        out["failed"] = "no JSON result on stdout"
    return out


def private_copy(binary):
    """Copies the binary to a temporary directory (so a rebuild of the tree during the study
    does not change it half-way); returns (path, sha256, tmpdir)."""
    tmp = tempfile.mkdtemp(prefix="convergence-")
    path = os.path.join(tmp, os.path.basename(binary))
    shutil.copy2(binary, path)
    with open(path, "rb") as f:
        digest = hashlib.sha256(f.read()).hexdigest()
    return path, digest, tmp


def show_path(p):
    """p relative to the repository when it is inside it, else as given."""
    rel = os.path.relpath(os.path.abspath(p), ROOT)
    return p if rel.startswith("..") else rel


def git_commit():
    try:
        rev = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                             text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown", ""
    dirty = subprocess.run(["git", "-C", ROOT, "status", "--porcelain", "--", "engine", "client", "proto",
                            "CMakeLists.txt"], capture_output=True, text=True).stdout.strip()
    return rev, ("uncommitted changes in the engine or client sources at the time of the runs"
                 if dirty else "")


# ---------------------------------------------------------------------------------------------
# Analysis


def rel_err(x, ref):
    """|x - ref| / |ref| in %; 0 when both are 0; None when only the reference is 0."""
    if x is None or ref is None:
        return None
    if ref == 0:
        return 0.0 if x == 0 else None
    return 100.0 * abs(x - ref) / abs(ref)


def spread(values):
    """Sample standard deviation over |mean|, in %; None with fewer than two values."""
    v = [x for x in values if x is not None]
    if len(v) < 2:
        return None
    m = statistics.mean(v)
    if m == 0:
        return 0.0 if statistics.stdev(v) == 0 else None
    return 100.0 * statistics.stdev(v) / abs(m)


def median_or_none(values):
    v = [x for x in values if x is not None]
    return statistics.median(v) if v else None


def analyse(data):
    """Per velocity: the reference resolution (the finest at which every seed ran), the seed
    spread there, and per resolution the cost, the errors against the reference of the same
    seed, the means and the labels."""
    cfg = data["config"]
    res_list = sorted(cfg["resolutions"])
    runs = {(r["velocity"], r["cells_per_diameter"], r["seed"]): r for r in data["runs"]}
    seeds = cfg["seeds"]

    def ok_at(u, n):
        return {s: runs[(u, n, s)]["result"] for s in seeds if "result" in runs.get((u, n, s), {})}

    out = []
    for u in cfg["velocities"]:
        complete = [n for n in res_list if len(ok_at(u, n)) == len(seeds)]
        if complete:
            ref_n = complete[-1]
        else:  # no resolution ran for every seed: the one that ran for most, the finer on a tie
            ref_n = max(res_list, key=lambda n: (len(ok_at(u, n)), n))
        refs = {s: ok_at(u, ref_n).get(s) for s in seeds}
        sp = {q: spread([refs[s][q] for s in seeds if refs[s]]) for q, _, _ in QUANTITIES}
        rows = []
        for n in res_list:
            ok = ok_at(u, n)
            failed = {s: runs.get((u, n, s), {}).get("failed", "not run") for s in seeds if s not in ok}
            errs, means = {}, {}
            for q, _, _ in QUANTITIES:
                e = [rel_err(ok[s][q], refs[s][q]) for s in ok if refs[s]]
                errs[q] = statistics.mean(e) if e and None not in e else None
                means[q] = statistics.mean([ok[s][q] for s in ok]) if ok else None
            labels = {s: REGIME.get(ok[s]["regime"], ok[s]["regime"]) for s in ok}
            ref_labels = {s: REGIME.get(refs[s]["regime"], refs[s]["regime"]) for s in ok if refs[s]}
            agree = sum(1 for s in ref_labels if labels[s] == ref_labels[s])
            rows.append({
                "cells_per_diameter": n, "preset": PRESETS.get(float(n), ""),
                "is_reference": n == ref_n, "above_reference": n > ref_n,
                "seeds_ok": sorted(ok), "failed": {str(s): m for s, m in failed.items()},
                "wall_s_median": median_or_none([ok[s]["stats"]["wall_s"] for s in ok]),
                "cell_updates_median": median_or_none([ok[s]["stats"]["cell_updates"] for s in ok]),
                "steps_median": median_or_none([ok[s]["stats"]["steps"] for s in ok]),
                "cells_median": median_or_none([ok[s]["stats"]["cells"] for s in ok]),
                "error_pct": errs, "mean": means,
                "labels": {str(s): labels[s] for s in sorted(labels)},
                "labels_agree": agree, "labels_compared": len(ref_labels)})
        out.append({"velocity": u, "reference": ref_n, "finest_requested": res_list[-1],
                    "reference_complete": bool(complete), "spread_pct": sp,
                    "reference_labels": {str(s): REGIME.get(refs[s]["regime"], "?") for s in seeds if refs[s]},
                    "rows": rows})
    return out


# ---------------------------------------------------------------------------------------------
# Markdown


def num(v, digits=2):
    return "n/a" if v is None else f"{v:.{digits}f}"


def pct_cell(err, floor):
    if err is None:
        return "n/a"
    s = f"{err:.2f}"
    return f"**{s}**" if floor is not None and err <= floor else s


def row_at(v, n):
    return next((r for r in v["rows"] if r["cells_per_diameter"] == n), None)


def render_md(data, summary, json_note):
    cfg = data["config"]
    finest = max(cfg["resolutions"])
    fine_n = next((n for n in cfg["resolutions"] if PRESETS.get(float(n)) == "fine"), None)
    qnames = {q: name for q, name, _ in QUANTITIES}
    L = []
    L.append("# Accuracy and cost of the resolution presets\n")
    L.append(f"Regenerated by `{data['command']}` at commit `{data['commit']}`"
             + (f" ({data['tree_note']})" if data.get("tree_note") else "")
             + (f"; {json_note}" if json_note else "") + ". "
             f"Raw results: `{cfg.get('json_name') or '(not saved)'}`.\n")
    if data.get("load_average_start") is not None:
        took = data.get("total_wall_s", 0)
        took = f"{took / 60:.0f} min" if took >= 120 else f"{took:.0f} s"
        a, b = data["load_average_start"], data.get("load_average_end", float("nan"))
        shared = max(a, b) > cfg["jobs"] + 0.5
        L.append(f"The study took {took} on {data.get('cpus')} cores; the 1-minute load average was {a:.1f} "
                 f"at its start and {b:.1f} at its end, of which up to {cfg['jobs']} is the study's own runs"
                 + ("; other jobs shared the machine, so the wall times are inflated by up to about the load "
                    "over the core count (cell updates are not)" if shared else "") + ".\n")
    if data.get("note"):
        L.append(data["note"] + "\n")
    across = cfg.get("particles_across") or "10 (default)"
    along = cfg.get("particles_along") or "5 (default)"
    L.append(f"Scene: {cfg['material']}, porosity {cfg['porosity']}, d = {cfg['d_min']}-{cfg['d_max']} um "
             f"(the paper's Table 10 bed), {across} particles across, {along} along; piston velocities "
             f"{', '.join(fmt_n(u) for u in cfg['velocities'])} km/s; resolutions "
             f"{', '.join(fmt_n(n) for n in sorted(cfg['resolutions']))} cells per mean diameter; packing "
             f"seeds {', '.join(str(s) for s in cfg['seeds'])}. Every run is one `mesoshock run "
             f"--cells-per-diameter N --seed S --frames {cfg['frames']} --no-record --output json`, "
             f"{cfg['jobs']} at a time on this machine, one engine thread each.\n")
    L.append("**How to read it.** The reference of each run is the run of the *same* packing seed at the "
             f"reference resolution: the finest ({fmt_n(finest)} cells per diameter) unless some seed "
             "failed there, in which case it is the finest at which every seed ran (stated per velocity; "
             "the finer rows then show, for the seeds that ran, how far they are from it). So the error "
             "is the discretisation error alone: error = mean over seeds of |x - x_ref| / x_ref, in %. "
             "The *noise floor* is what the packing itself does to the result: the seed-to-seed spread "
             "at the reference resolution (sample standard deviation / mean over the seeds, in %). An "
             "error at or below it is printed **bold**: there, refining the mesh changes the answer by "
             "less than drawing another random bed does. The error at the reference is 0 by "
             "construction, and every error is measured against a reference that is itself not "
             "converged, so the errors of the resolutions next to it are underestimates. Wall time is "
             "the engine's `stats.wall_s`, the median over the seeds that ran; cell updates the median "
             "`stats.cell_updates`. Regime labels: how many seeds get the same label as their reference "
             "run. The profile frame count (which also sets the piston's start-up ramp, t_cross / "
             f"frames) is held at {cfg['frames']} for every resolution, so only the mesh changes; the "
             "presets themselves also change it (fast 20, standard 40, fine 60 frames).\n")

    # Findings.
    L.append("## Findings\n")
    for v in summary:
        if v["reference"] != finest:
            above = [r for r in v["rows"] if r["above_reference"]]
            bits = [f"{fmt_n(r['cells_per_diameter'])} cells/d ran for {len(r['seeds_ok'])} of "
                    f"{len(cfg['seeds'])} seeds" for r in above]
            L.append(f"- **At {fmt_n(v['velocity'])} km/s the reference is {fmt_n(v['reference'])} cells/d**: "
                     + ", ".join(bits) + " (the others failed; see the list below)."
                     + ("" if v["reference_complete"] else " No resolution ran for every seed."))
    presets_present = [(n, PRESETS[float(n)]) for n in sorted(cfg["resolutions"]) if float(n) in PRESETS]
    for n, pname in presets_present:
        parts = []
        for v in summary:
            row = row_at(v, n)
            cost = ""
            fine_row = row_at(v, fine_n) if fine_n is not None else None
            if (fine_row and fine_row["wall_s_median"] and row["wall_s_median"] is not None
                    and pname != "fine"):
                cost = f", at {100.0 * row['wall_s_median'] / fine_row['wall_s_median']:.1f}% of fine's wall time"
            if row["is_reference"]:
                parts.append(f"{fmt_n(v['velocity'])} km/s: is the reference")
                continue
            if not row["seeds_ok"]:
                parts.append(f"{fmt_n(v['velocity'])} km/s: every seed failed")
                continue
            ok = [qnames[q] for q, _, _ in QUANTITIES
                  if row["error_pct"][q] is not None and v["spread_pct"][q] is not None
                  and row["error_pct"][q] <= v["spread_pct"][q]]
            ran = (f" ({len(row['seeds_ok'])} of {len(cfg['seeds'])} seeds ran)"
                   if len(row["seeds_ok"]) < len(cfg["seeds"]) else "")
            where = ("above the reference" if row["above_reference"] else "") + ran
            parts.append(f"{fmt_n(v['velocity'])} km/s{(' ' + where.strip()) if where else ''}: "
                         f"{', '.join(ok) if ok else 'none'} within the noise floor{cost}; labels "
                         f"{row['labels_agree']}/{row['labels_compared']} agree with the reference")
        L.append(f"- **{pname}** ({fmt_n(n)} cells/d): " + "; ".join(parts) + ".")
    # Cost summary over all velocities.
    if fine_n is not None:
        tot = {}
        for n, pname in presets_present + ([] if finest == fine_n else [(finest, f"{fmt_n(finest)} cells/d")]):
            t = [row_at(v, n)["wall_s_median"] for v in summary]
            tot[pname] = sum(t) if None not in t else None
        if tot.get("fine"):
            bits = [f"{p} {tot[p]:.1f} s ({100.0 * tot[p] / tot['fine']:.1f}% of fine)" for p in tot
                    if tot[p] is not None]
            L.append("- Wall time of one run at each velocity, summed over the velocities (medians over "
                     "the seeds that ran): " + ", ".join(bits) + ".")
    nonmono = []
    for v in summary:
        rows = [r for r in v["rows"] if r["cells_per_diameter"] < v["reference"]]
        for q, name, _ in QUANTITIES:
            e = [r["error_pct"][q] for r in rows]
            if None in e:
                continue
            ups = [f"{fmt_n(a['cells_per_diameter'])}->{fmt_n(b['cells_per_diameter'])}"
                   for a, b, ea, eb in zip(rows, rows[1:], e, e[1:]) if eb > ea]
            if ups:
                nonmono.append(f"{name} at {fmt_n(v['velocity'])} km/s ({', '.join(ups)})")
    if nonmono:
        L.append("- Errors that rise on refinement (they do not fall monotonically with resolution below "
                 "the reference): " + "; ".join(nonmono) + ". Where such an error is below the noise "
                 "floor this is the scatter of a converged result; above it, it is a mesh dependence of "
                 "that measure.")
    else:
        L.append("- Every error falls monotonically with resolution below the reference.")
    failed = [f"{fmt_n(r['velocity'])} km/s, {fmt_n(r['cells_per_diameter'])} cells/d, seed {r['seed']}: "
              f"{r['failed']}" for r in data["runs"] if "failed" in r]
    if failed:
        L.append("- Runs that failed (left out of the medians and errors): " + "; ".join(failed) + ".")
    L.append("")

    for v in summary:
        ref = v["reference"]
        L.append(f"## u = {fmt_n(v['velocity'])} km/s\n")
        if ref != finest:
            L.append(f"Reference: {fmt_n(ref)} cells per diameter, the finest at which every seed ran.\n")
        L.append("| cells/d | preset | wall (s) | cell updates | steps | E_int err % | E_mkin err % | P_cal err % "
                 "| rho_f err % | Delta/d err % | labels agree | labels (seeds " + ",".join(str(s) for s in cfg["seeds"]) + ") |")
        L.append("|---|---|---|---|---|---|---|---|---|---|---|---|")
        for r in v["rows"]:
            errs = " | ".join(pct_cell(r["error_pct"][q], None if r["is_reference"] else v["spread_pct"][q])
                              for q, _, _ in QUANTITIES)
            mark = "(reference)" if r["is_reference"] else "(above the reference)" if r["above_reference"] else ""
            preset = (r["preset"] + " " if r["preset"] else "") + mark
            lab = " ".join(r["labels"].get(str(s), "failed") for s in cfg["seeds"])
            fail = f" ({len(r['failed'])} failed)" if r["failed"] else ""
            L.append(f"| {fmt_n(r['cells_per_diameter'])} | {preset.strip()} | {num(r['wall_s_median'], 2)} "
                     f"| {num(r['cell_updates_median'], 0)} | {num(r['steps_median'], 0)} | {errs} "
                     f"| {r['labels_agree']}/{r['labels_compared']}{fail} | {lab} |")
        L.append("| noise floor | seed spread at " + fmt_n(ref) + " | | | | "
                 + " | ".join(num(v["spread_pct"][q], 2) for q, _, _ in QUANTITIES) + " | | |")
        L.append("")
        L.append("Means over the seeds that ran (for scale):\n")
        L.append("| cells/d | " + " | ".join(f"{name} ({unit})" if unit else name for _, name, unit in QUANTITIES) + " |")
        L.append("|---" * (len(QUANTITIES) + 1) + "|")
        for r in v["rows"]:
            L.append(f"| {fmt_n(r['cells_per_diameter'])} | "
                     + " | ".join(num(r["mean"][q], 3 if q in ("rho_final_g_cc", "shock_width_over_d", "p_cal_gpa") else 1)
                                  for q, _, _ in QUANTITIES) + " |")
        L.append("")
    L.append("How each quantity is measured is written under the table in docs/validation.md "
             "(engine/src/run/powder_diagnostics.cpp). The plot `"
             + os.path.basename(cfg.get("png_name") or "accuracy_error_vs_time.png")
             + "` draws the errors of the resolutions below the reference against wall time, one panel "
               "per velocity, with each quantity's noise floor dashed in its colour; errors of exactly 0 "
               "sit on the bottom axis.\n")
    return "\n".join(L) + "\n"


# ---------------------------------------------------------------------------------------------
# Plot


def hex_colour(rgb):
    return "#%02x%02x%02x" % rgb


def chart_panels(data, summary):
    """The error-vs-wall-time figure as `mesoshock plot --chart` JSON: one panel per velocity,
    log-log, each quantity's error against the wall time of the resolutions below the reference,
    its noise floor (the seed-to-seed spread at the reference) dashed in its colour, the
    resolutions as vertical lines labelled with their cells per diameter (and preset)."""
    cfg = data["config"]
    errs_all, walls = [], []
    for v in summary:
        for r in v["rows"]:
            if r["cells_per_diameter"] >= v["reference"] or r["wall_s_median"] is None:
                continue
            walls.append(r["wall_s_median"])
            errs_all += [e for e in r["error_pct"].values() if e]
        errs_all += [s for s in v["spread_pct"].values() if s]
    # One y range over the panels, so they compare; an error of exactly 0 sits on the bottom axis.
    y_lo = 10 ** math.floor(math.log10(min(errs_all))) if errs_all else 0.1
    y_hi = 10 ** math.ceil(math.log10(max(errs_all))) if errs_all else 100
    x_lo = 10 ** math.floor(math.log10(min(walls) / 1.1)) if walls else 0.1
    x_hi = 1.6 * max(walls) if walls else 100
    panels = []
    for i, v in enumerate(summary):
        rows = [r for r in v["rows"] if r["cells_per_diameter"] < v["reference"] and r["wall_s_median"]]
        ch = {"title": f"u = {fmt_n(v['velocity'])} km/s (ref. {fmt_n(v['reference'])} cells/d)",
              "x_label": "wall time (s)", "y_label": "error (%)" if i == 0 else "",
              "x_log": True, "y_log": True, "x_min": x_lo, "x_max": x_hi, "y_min": y_lo, "y_max": y_hi,
              "curves": [], "vlines": []}
        for r in rows:
            label = fmt_n(r["cells_per_diameter"]) + (f" {r['preset']}" if r["preset"] else "")
            ch["vlines"].append({"x": r["wall_s_median"], "text": label, "dashed": True,
                                 "colour": "#808080" if r["preset"] else "#c8c8c8"})
        for k, (q, name, _) in enumerate(QUANTITIES):
            pts = [(r["wall_s_median"], r["error_pct"][q]) for r in rows if r["error_pct"][q] is not None]
            ch["curves"].append({"label": name if i == 0 else "", "colour": hex_colour(COLORS[k]),
                                 "x": [x for x, _ in pts], "y": [y if y > 0 else y_lo for _, y in pts],
                                 "marker": MARKERS[k] if MARKERS[k] in "os^d" else "o"})
            s = v["spread_pct"][q]
            if s:
                ch["curves"].append({"label": "", "colour": hex_colour(COLORS[k]), "dashed": True,
                                     "width": 1.5, "x": [x_lo, x_hi], "y": [s, s]})
        panels.append(ch)
    panels[0]["notes"] = [
        f"{cfg['material']}, porosity {cfg['porosity']}, d {cfg['d_min']}–{cfg['d_max']} µm: error against "
        "the reference run of the same seed, against wall time.",
        "Dashed in a quantity's colour: its noise floor (the seed-to-seed spread at the reference).",
        "Vertical lines: cells per diameter (fast, standard, fine: the presets); an error of 0 sits on the "
        "bottom axis."]
    return {"panels": panels}


def render_png(data, summary, path, mesoshock):
    """Draws the figure with `mesoshock plot --chart` (cairo, the CLI's own figures' library)."""
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(chart_panels(data, summary), f)
    try:
        W, H = PNG_SIZE
        subprocess.run([mesoshock, "plot", "--chart", f.name, "--out", path, "--width", str(W),
                        "--height", str(H)], check=True, stdout=subprocess.DEVNULL)
    finally:
        os.remove(f.name)


# ---------------------------------------------------------------------------------------------


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mesoshock", default=os.path.join(ROOT, "build", "client", "mesoshock"))
    ap.add_argument("--resolutions", type=csv_floats, default=[6, 8, 10, 14, 20, 28],
                    help="cells per mean diameter, comma-separated; the largest is the reference")
    ap.add_argument("--seeds", type=csv_ints, default=[1, 2, 3])
    ap.add_argument("--velocities", type=csv_floats, default=[0.22, 0.75, 1.1], help="km/s")
    ap.add_argument("--particles-across", type=int, default=0, help="default: the CLI's (10)")
    ap.add_argument("--particles-along", type=int, default=0, help="default: the CLI's (5)")
    ap.add_argument("--frames", type=int, default=40,
                    help="profile frames, held fixed over resolutions (standard preset's 40)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "accuracy.md"))
    ap.add_argument("--png", default=os.path.join(ROOT, "docs", "accuracy_error_vs_time.png"))
    ap.add_argument("--json", default="", help="also save the raw results here")
    ap.add_argument("--from-json", default="", help="render saved results instead of running")
    ap.add_argument("--note", default=None, help="a paragraph to put under the header (kept in the JSON)")
    args = ap.parse_args()

    if args.from_json:
        data = json.load(open(args.from_json))
        json_note = f"rendered from `{show_path(args.from_json)}`"
    else:
        res = sorted(set(args.resolutions))
        if len(res) < 2:
            ap.error("--resolutions needs at least two values (the largest is the reference)")
        commit, tree_note = git_commit()
        cfg = {"material": "ni-alloy-1", "porosity": 0.4, "d_min": 0.74, "d_max": 0.88,
               "resolutions": res, "seeds": args.seeds, "velocities": args.velocities,
               "particles_across": args.particles_across, "particles_along": args.particles_along,
               "frames": args.frames, "jobs": args.jobs}
        jobs = [(u, n, s) for u in args.velocities for n in res for s in args.seeds]
        # Longest first (cost ~ n^3, and a slow piston takes longer to cross the bed).
        jobs.sort(key=lambda j: -(j[1] ** 3) / j[0])
        binary, digest, tmp = private_copy(args.mesoshock)
        argv = [os.path.relpath(os.path.abspath(sys.argv[0]), ROOT)] + sys.argv[1:]
        data = {"command": "python3 " + " ".join(shlex.quote(a) for a in argv), "commit": commit,
                "tree_note": tree_note, "binary_sha256": digest, "config": cfg,
                "load_average_start": os.getloadavg()[0], "cpus": os.cpu_count(), "runs": []}
        t0 = time.time()
        runs, done = data["runs"], 0
        try:
            with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as ex:
                futs = [ex.submit(run_one, binary, cfg, u, n, s) for u, n, s in jobs]
                for f in concurrent.futures.as_completed(futs):
                    r = f.result()
                    runs.append(r)
                    done += 1
                    what = (f"{r['result']['stats']['wall_s']:.1f} s" if "result" in r else "FAILED: " + r["failed"])
                    print(f"[{done}/{len(jobs)}] u={fmt_n(r['velocity'])} cells/d={fmt_n(r['cells_per_diameter'])} "
                          f"seed={r['seed']}: {what} (elapsed {time.time() - t0:.0f} s)", file=sys.stderr, flush=True)
                    if args.json:  # a checkpoint, in case the study is interrupted
                        with open(args.json + ".partial", "w") as fp:
                            json.dump(data, fp, indent=1)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        if args.json and os.path.exists(args.json + ".partial"):
            os.remove(args.json + ".partial")
        runs.sort(key=lambda r: (r["velocity"], r["cells_per_diameter"], r["seed"]))
        data["total_wall_s"] = time.time() - t0
        data["load_average_end"] = os.getloadavg()[0]
        json_note = ""
    if args.note is not None:
        data["note"] = args.note
    cfg = data["config"]
    if args.json:
        cfg["json_name"] = show_path(args.json)
    elif args.from_json:
        cfg.setdefault("json_name", show_path(args.from_json))
    cfg["png_name"] = os.path.basename(args.png) if args.png else ""
    summary = analyse(data)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(dict(data, summary=summary), f, indent=1)
    # Sections written by hand after the generated part (from KEPT_SECTION on) are kept.
    kept = ""
    if os.path.exists(args.out):
        old = open(args.out).read()
        at = old.find(KEPT_SECTION)
        if at >= 0:
            kept = "\n" + old[at:]
    with open(args.out, "w") as f:
        f.write(render_md(data, summary, json_note) + kept)
    if args.png:
        render_png(data, summary, args.png, args.mesoshock)
    nfail = sum(1 for r in data["runs"] if "failed" in r)
    print(f"wrote {args.out}" + (f" and {args.png}" if args.png else "")
          + (f"; {nfail} run(s) failed" if nfail else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
