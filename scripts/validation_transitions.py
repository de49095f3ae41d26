#!/usr/bin/env python3
"""Runs the transition finder on every series of the seed paper's Tables 10-17 (one material,
porosity and size range at several piston velocities) and writes its section of
docs/validation.md (between the markers below, the rest of the file left as it is): each regime
boundary the paper's labels imply (between two of its rows) beside the boundaries
the finder reports, u* with its interval and P_st at u*, and Nesterenko's P_c1 and P_c2.

A paper boundary is matched when every boundary the finder reports between the same labels
(a quasistatic -> dynamic step of the paper is matched by the finder's quasistatic ->
locally dynamic and locally dynamic -> dynamic boundaries, or by one merged boundary) has its u*
between the paper's two bracketing rows. Series whose rows all carry one label imply no
boundary and are listed as such (the finder is not run for them).

The studies go through a mesoshock server (its result cache makes a repeated or interrupted
run of this script cost only the runs it lacks):

    build/server/mesoshock-server --listen 127.0.0.1:0 --data-dir /tmp/vt --workers 2 &
    python3 scripts/validation_transitions.py --server 127.0.0.1:PORT \\
        [--fidelity standard] [--bed-sides cut] [--particles-along 20] [--seeds 4] \\
        [--rel-width 0.05] [--max-runs 48] [--json docs/validation-transitions.json]
    python3 scripts/validation_transitions.py --from-json docs/validation-transitions.json
"""

import argparse
import json
import os
import re
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LABELS = {"QS": "quasistatic", "QDL": "transitional", "D": "dynamic"}
ORDER = ["quasistatic", "transitional", "dynamic"]
SHORT = {"quasistatic": "QS", "transitional": "QDL", "dynamic": "D"}
# The section's markers in docs/validation.md (scripts/validation.py keeps it when it rewrites
# the rest).
BEGIN = "<!-- transitions: written by scripts/validation_transitions.py -->"
END = "<!-- /transitions -->"


def series_of(rows):
    """The paper's series: rows grouped by material, porosity and size range, one label per
    velocity (the tables' 5- and 11-along rows of one velocity carry the same label)."""
    groups = {}
    for r in rows:
        key = (r["table"], r["material"], r["porosity"], r["d_min"], r["d_max"])
        groups.setdefault(key, {})
        labels = groups[key]
        if r["u"] in labels and labels[r["u"]] != r["regime"]:
            sys.exit(f"paper rows disagree at {key} u={r['u']}")
        labels[r["u"]] = r["regime"]
    out = []
    for key, labels in groups.items():
        us = sorted(labels)
        implied = []
        for a, b in zip(us, us[1:]):
            if labels[a] != labels[b]:
                implied.append({"from": LABELS[labels[a]], "to": LABELS[labels[b]], "u_low": a, "u_high": b})
        out.append({"table": key[0], "material": key[1], "porosity": key[2], "d_min": key[3],
                    "d_max": key[4], "rows": [[u, labels[u]] for u in us], "implied": implied})
    return out


def run_series(args, s):
    cmd = [args.mesoshock, "transition", "--server", args.server, "--output", "json",
           "--material", s["material"], "--porosity", str(s["porosity"]),
           "--d-min", str(s["d_min"]), "--d-max", str(s["d_max"]),
           "--fidelity", args.fidelity, "--bed-sides", args.bed_sides,
           "--particles-along", str(args.particles_along), "--seeds", str(args.seeds),
           "--rel-width", str(args.rel_width), "--max-runs", str(args.max_runs),
           "--name", "validation-transitions"]
    t0 = time.time()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        sys.exit(f"{' '.join(cmd)}\nexited {proc.returncode}: {proc.stderr}")
    result = json.loads(proc.stdout)
    result["wall_s"] = round(time.time() - t0, 1)
    return result


def rank(label):
    return ORDER.index(label)


def key_of(s):
    return f"{s['table']} {s['material']}"


def agrees_with_rows(s, found):
    """Whether each boundary the finder reports puts every paper row of the series on its
    side: rows labelled at or above its upper label above u*, at or below its lower one below."""
    for b in found:
        if not b.get("found"):
            continue
        for u, lab in s["rows"]:
            r = rank(LABELS[lab])
            if (r >= rank(b["to"]) and u < b["velocity_km_s"]) or (r <= rank(b["from"]) and u > b["velocity_km_s"]):
                return False
    return True


def matches(implied, found):
    """The finder's boundaries that fall within the paper's step (same labels or a part of it)
    and whether every one has its u* between the paper's bracketing rows."""
    lo, hi = rank(implied["from"]), rank(implied["to"])
    inside = [b for b in found if b.get("found") and rank(b["from"]) >= lo and rank(b["to"]) <= hi]
    ok = bool(inside) and all(implied["u_low"] <= b["velocity_km_s"] <= implied["u_high"] for b in inside)
    return inside, ok


def num(v, digits=3):
    return "-" if v is None else f"{v:.{digits}f}"


def render(args, series, results):
    lines = [BEGIN, "", "## Transition velocities against the paper's series", ""]
    lines.append(
        "Regenerated by `python3 scripts/validation_transitions.py` (the flags under the table): "
        "for each series of Tables 10-17 (one material, porosity and size range at several "
        "velocities) the regime boundaries its labels imply, between two of its rows, beside the "
        "boundaries `mesoshock transition` finds in the validation's beds. u* is the piston "
        "velocity where the fitted E_mkin/E_ds of the study's packings (a line in log u with one "
        "offset per packing, docs/studies.md) crosses the classifier's threshold (0.37 QS->QDL, "
        "0.72 QDL->D), with its 90% interval (Fieller's), and where a packing not in the study "
        "crosses (90%: the interval widened by the study's packings' spread); Tables 10 and 11 differ only in the "
        "particles' size, which the model does not see (it has no rate or length scale), so they "
        "give the same u* to the last digit; P_st at u* is eq (38) read off the runs; "
        "P_c1 and P_c2 are Nesterenko's criterion (eq 1) on the consistent porous Hugoniot, "
        "with the velocities u_c1, u_c2 where the bracket starts. A paper boundary is matched "
        "when each of the finder's boundaries inside its step has u* between the paper's two rows; 'every "
        "row on its side' checks all the finder's boundaries of the series (also those the paper's rows "
        "do not bracket, such as QS->QDL below a series that starts locally dynamic) against all its rows.")
    lines.append("")
    matched = sum(1 for s in series for i in s["implied"] if i.get("ok"))
    total = sum(len(s["implied"]) for s in series)
    lines.append(f"**Paper boundaries matched: {matched} of {total}.**")
    lines.append("")
    lines.append("| table | material | phi | d (um) | paper rows | paper boundary (km/s) | finder: boundary, u* [90% interval] km/s, width | P_st at u* (GPa) | P_c1 / P_c2 (GPa) at u_c1 / u_c2 (km/s) | runs, wall | match | every row on its side |")
    lines.append("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for s in series:
        rows = ", ".join(f"{lab} {u}" for u, lab in s["rows"])
        r = results.get(key_of(s))
        if not s["implied"]:
            lines.append(f"| {s['table']} | {s['material']} | {s['porosity']} | {s['d_min']}-{s['d_max']} | {rows} | none (one label) | not run | | | | | |")
            continue
        n = r["nesterenko"]
        nest = f"{num(n['p_c1_gpa'], 2)} / {num(n['p_c2_gpa'], 2)} at {num(n['u_c1_km_s'])} / {num(n['u_c2_km_s'])}"
        for imp in s["implied"]:
            inside = imp["inside"]
            found = "<br>".join(
                f"{SHORT[b['from']]}->{SHORT[b['to']]} {num(b['velocity_km_s'])} [{num(b['low_km_s'])}, {num(b['high_km_s'])}], "
                f"{100 * (b['high_km_s'] - b['low_km_s']) / b['velocity_km_s']:.1f}%"
                + (f"; another packing {num(b['packing_low_km_s'])}-{num(b['packing_high_km_s'])}"
                   if b.get("packing_low_km_s") else "")
                + ("" if b.get("converged") else " (not converged)") for b in inside) or "none found"
            pst = "<br>".join(num(b["p_st_gpa"], 2) for b in inside)
            lines.append(
                f"| {s['table']} | {s['material']} | {s['porosity']} | {s['d_min']}-{s['d_max']} | {rows} | "
                f"{SHORT[imp['from']]}->{SHORT[imp['to']]} in [{imp['u_low']}, {imp['u_high']}] | {found} | {pst} | {nest} | "
                f"{r['runs']}, {r['wall_s']:.0f} s | {'yes' if imp['ok'] else '**no**'} | {'yes' if agrees_with_rows(s, r['boundaries']) else '**no**'} |")
    lines.append("")
    p = args.params
    lines.append(
        f"Flags: `--fidelity {p['fidelity']} --bed-sides {p['bed_sides']} --particles-along {p['particles_along']} "
        f"--seeds {p['seeds']} --rel-width {p['rel_width']} --max-runs {p['max_runs']}` at results revision "
        f"{p.get('results_revision', '?')}, the bracket from Nesterenko's "
        "criterion (no `--low/--high`), through one server with 2 workers. Every boundary the finder reports is listed "
        "(the finder's notes are in the raw JSON); wall is the study's when it ran its runs (a study the "
        "result cache answers whole takes under a second; docs/validation-transitions.json keeps the first). Raw results: docs/validation-transitions.json.")
    lines.append("")
    lines.append(END)
    return "\n".join(lines) + "\n"


def write_section(path, section):
    """Puts the section between its markers in the file, or at its end where it has none."""
    text = open(path).read() if os.path.exists(path) else ""
    a, b = text.find(BEGIN), text.find(END)
    if a >= 0 and b > a:
        text = text[:a] + section + text[b + len(END) + 1:]
    else:
        text = text.rstrip("\n") + "\n\n" + section
    open(path, "w").write(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mesoshock", default=os.path.join(ROOT, "build", "client", "mesoshock"))
    ap.add_argument("--server", default="")
    ap.add_argument("--fidelity", default="standard")
    ap.add_argument("--bed-sides", default="cut", choices=["walls", "cut"])
    ap.add_argument("--particles-along", type=int, default=20)
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--rel-width", type=float, default=0.05)
    ap.add_argument("--max-runs", type=int, default=48)
    ap.add_argument("--only", default="", help="comma-separated tables to run, e.g. 2/10,8/17")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "validation.md"))
    ap.add_argument("--json", default=os.path.join(ROOT, "docs", "validation-transitions.json"))
    ap.add_argument("--from-json", default="")
    args = ap.parse_args()

    paper = json.load(open(os.path.join(ROOT, "scripts", "paper_rows.json")))["rows"]
    series = series_of(paper)
    if args.from_json:
        saved = json.load(open(args.from_json))
        results, args.params = saved["results"], saved["params"]
    else:
        if not args.server:
            sys.exit("--server HOST:PORT is needed to run the studies (or --from-json FILE)")
        args.params = {k: getattr(args, k) for k in ("fidelity", "bed_sides", "particles_along", "seeds", "rel_width", "max_runs")}
        version = subprocess.run([args.mesoshock, "--version"], capture_output=True, text=True).stdout
        args.params["results_revision"] = int(re.search(r"results revision (\d+)", version).group(1))
        results = {}
        if os.path.exists(args.json):
            saved = json.load(open(args.json))
            if saved.get("params") == args.params:
                results = saved["results"]
        only = set(filter(None, args.only.split(",")))
        for s in series:
            if not s["implied"] or (only and s["table"] not in only):
                continue
            print(f"{s['table']} {s['material']} porosity {s['porosity']} {s['d_min']}-{s['d_max']} um ...", file=sys.stderr, flush=True)
            results[key_of(s)] = run_series(args, s)
            json.dump({"params": args.params, "results": results}, open(args.json, "w"), indent=1)
            print(f"  {results[key_of(s)]['runs']} runs, {results[key_of(s)]['wall_s']} s", file=sys.stderr, flush=True)
    for s in series:
        r = results.get(key_of(s))
        for imp in s["implied"]:
            imp["inside"], imp["ok"] = matches(imp, r["boundaries"]) if r else ([], False)
    series = [s for s in series if not s["implied"] or key_of(s) in results]
    write_section(args.out, render(args, series, results))
    print(f"wrote {args.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
