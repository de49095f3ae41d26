#!/usr/bin/env python3
"""Unit test of scripts/seed_spread.py's report: synthetic seeds with known labels and energies,
so the counts, medians, ranges and the paper's own spread it prints can be checked exactly."""
import argparse
import sys
import unittest

ARGS = None
QS, QDL, D = ("quasistatic", "transitional", "dynamic")


def paper_row(table, d_min, d_max, u, regime, e_mkin, e_int):
    return {"table": table, "material": "ni-alloy-1", "porosity": 0.4, "d_min": d_min,
            "d_max": d_max, "u": u, "along": 5, "regime": regime, "e_mkin": e_mkin, "e_int": e_int}


def run(regime, e_mkin, e_int, frame_lo, frame_hi, e_d=50.0):
    return {"regime": regime, "e_mkin_kj_kg": e_mkin, "e_int_kj_kg": e_int, "e_d_kj_kg": e_d,
            "e_mkin_frames_kj_kg": {"frames": 10, "min": frame_lo, "max": frame_hi}}


def case():
    rows = [paper_row("2/10", 0.74, 0.88, 0.75, "D", 66.0, 217.0),
            paper_row("3/11", 2.22, 2.64, 0.75, "D", 44.0, 155.0),  # same condition, 3x the size
            paper_row("7/16", 0.74, 0.88, 0.48, "QDL", 20.0, 55.0)]
    per_row = [
        # D in every seed; the paper's 66 inside [60, 80].
        [run(D, 60.0, 250.0, 40.0, 90.0), run(D, 70.0, 240.0, 50.0, 95.0), run(D, 80.0, 260.0, 55.0, 99.0)],
        # The same seeds as the row above (the model has no length scale); the paper's 44 is
        # below the seeds' range but inside the frames'.
        [run(D, 60.0, 250.0, 40.0, 90.0), run(D, 70.0, 240.0, 50.0, 95.0), run(D, 80.0, 260.0, 55.0, 99.0)],
        # Two seeds D, one QDL: majority D, the paper's QDL seen once; 20 below every frame.
        [run(D, 40.0, 80.0, 30.0, 50.0), run(QDL, 30.0, 70.0, 25.0, 45.0), run(D, 45.0, 90.0, 35.0, 60.0)],
    ]
    meta = {"seeds": 3, "first_seed": 1, "fidelity": "standard", "bed_sides": "walls",
            "commit": "abc1234"}
    return rows, per_row, meta


class SeedSpreadTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        sys.path.insert(0, ARGS.scripts)
        global seed_spread
        import seed_spread  # noqa: F401

    def test_counts_ranges_and_frames(self):
        md = seed_spread.render(*case())
        self.assertIn("at commit abc1234", md)
        self.assertIn("our most frequent label on **2 of 3** rows and is given by at least one "
                      "seed on **3 of 3**", md)
        self.assertIn("inside our range over the seeds on 1 of 3 rows", md)
        self.assertIn("highest single frame's peak (over all seeds) on 2 of 3 rows, and below "
                      "every frame's peak on 1.", md)
        # Medians and ranges of E_mkin, E_mkin/E_ds (E_ds = 50) and E_int; the frames' extremes.
        self.assertIn("| 2/10 | ni-alloy-1 | 0.4 | 0.74-0.88 | 0.75 | 5 | D | 0 / 0 / 3 | 66.0 "
                      "| 70.0 [60.0-80.0] | 40.0-99.0 | 1.32 | 1.40 [1.20-1.60] | 217.0 "
                      "| 250.0 [240.0-260.0] |", md)
        # The row whose majority is not the paper's label is marked.
        self.assertIn("| QDL | **0 / 1 / 2** | 20.0 | 40.0 [30.0-45.0] | 25.0-60.0 | 0.40 |", md)

    def test_paper_spread_pairs_rows_that_differ_only_in_size(self):
        md = seed_spread.render(*case())
        self.assertIn("| ni-alloy-1 | 0.4 | 0.75 | 0.74-0.88, 2.22-2.64 | 66.0, 44.0 | 1.50 "
                      "| 217.0, 155.0 | 1.40 |", md)
        # The 0.48 km/s row has no partner and gets no line of its own there.
        self.assertEqual(sum(1 for l in md.splitlines() if l.startswith("| ni-alloy-1 | 0.4 |")), 1)

    def test_failed_seed_is_listed_not_counted(self):
        rows, per_row, meta = case()
        per_row[2][1] = {"_failed": "time step collapsed"}
        md = seed_spread.render(rows, per_row, meta)
        self.assertIn("- 1 run(s) failed; they are listed in the table and not counted.", md)
        self.assertIn("| QDL | **0 / 0 / 2 (1 failed: time step collapsed)** | 20.0 "
                      "| 42.5 [40.0-45.0] |", md)
        self.assertIn("is given by at least one seed on **2 of 3**", md)

    def test_a_tie_is_no_match(self):
        rows, per_row, meta = case()
        per_row[2] = per_row[2][:2]  # D and QDL once each
        md = seed_spread.render(rows, per_row, meta)
        self.assertIn("most frequent label on **2 of 3** rows and is given by at least one seed on "
                      "**3 of 3**; 1 row(s) have two labels tied for most frequent, which counts as "
                      "no match.", md)
        self.assertIn("| QDL | **0 / 1 / 1** |", md)

    def test_a_row_without_any_run_stays_in_the_count(self):
        rows, per_row, meta = case()
        per_row[0] = [{"_failed": "bad input"}] * 3
        md = seed_spread.render(rows, per_row, meta)
        self.assertIn("most frequent label on **1 of 3** rows", md)
        self.assertIn("- 3 run(s) failed; they are listed in the table and not counted (1 row(s) "
                      "have no run at all and count as no match).", md)
        self.assertIn("| D | 0 / 0 / 0 (3 failed: bad input) | 66.0 | - | - | - | - | 217.0 | - |", md)

    def test_fluid_and_missing_frames(self):
        rows, per_row, meta = case()
        # E_ds = 0 (a fluid): no ratio; a result without frame peaks: no single-frame range.
        per_row[1] = [dict(r, e_d_kj_kg=0.0) for r in per_row[1]]
        for r in per_row[1]:
            del r["e_mkin_frames_kj_kg"]
        md = seed_spread.render(rows, per_row, meta)
        self.assertIn("| D | 0 / 0 / 3 | 44.0 | 70.0 [60.0-80.0] | - | - | - | 155.0 "
                      "| 250.0 [240.0-260.0] |", md)
        self.assertIn("highest single frame's peak (over all seeds) on 1 of 3 rows, and below "
                      "every frame's peak on 1.", md)

    def test_rows_run_longer_pair_by_the_papers_length(self):
        rows, per_row, meta = case()
        # --particles-along 11: every row runs 11 long, the twins are paired by the paper's own
        # lengths; here the second row's paper length differs, so nothing is paired.
        rows = [dict(r, along=11, paper_along=5) for r in rows]
        self.assertIn("| 0.75 | 11 | D |", seed_spread.render(rows, per_row, meta))
        self.assertIn("## The paper's own spread", seed_spread.render(rows, per_row, meta))
        rows[1]["paper_along"] = 11
        self.assertNotIn("## The paper's own spread", seed_spread.render(rows, per_row, meta))

    def test_report_names_keep_runs_of_different_settings_apart(self):
        meta = case()[2]
        self.assertEqual(seed_spread.default_report_name(meta), "validation-seeds.md")
        meta.update(bed_sides="cut", along=20)
        self.assertEqual(seed_spread.default_report_name(meta), "validation-seeds-cut-along20.md")
        meta.update(fidelity="fast")
        self.assertEqual(seed_spread.default_report_name(meta),
                         "validation-seeds-cut-along20-fast.md")

    def test_main_renders_saved_runs_without_running_any(self):
        # Saved results for all the paper's rows; a binary that does not exist, so any attempt to
        # run would show up as failed runs in the report. Once as the paper ran the rows, once
        # all 11 particles long with cut sides.
        import json
        import os
        import subprocess
        import tempfile
        with open(os.path.join(ARGS.scripts, "paper_rows.json")) as f:
            n_rows = len(json.load(f)["rows"])
        for extra, flags, along in (({}, "--fidelity standard --json ", None),
                                    ({"bed_sides": "cut", "along": 11},
                                     "--bed-sides cut --particles-along 11 --json ", 11)):
            with tempfile.TemporaryDirectory() as tmp:
                saved = os.path.join(tmp, "saved.json")
                meta = dict(case()[2], **extra)
                with open(saved, "w") as f:
                    json.dump({"meta": meta,
                               "per_row": [[run(D, 60.0, 250.0, 40.0, 90.0)] * 2] * n_rows}, f)
                out = os.path.join(tmp, "out.md")
                subprocess.run([sys.executable, os.path.join(ARGS.scripts, "seed_spread.py"),
                                "--from-json", saved, "--out", out, "--mesoshock", "/nonexistent"],
                               check=True, capture_output=True, timeout=30)
                with open(out) as f:
                    md = f.read()
            self.assertNotIn("failed", md)
            self.assertIn(flags, md)
            rows = [l for l in md.splitlines() if l.startswith("| ") and "0 / 0 / 2" in l]
            self.assertEqual(len(rows), n_rows)
            if along:
                self.assertTrue(all(f" | {along} | " in l for l in rows))

if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--scripts", required=True)
    ARGS, rest = ap.parse_known_args()
    unittest.main(argv=[sys.argv[0]] + rest)
