#!/usr/bin/env python3
"""Unit test of scripts/preset_trade.py's report: three synthetic rows with known labels,
energies and costs, so the counts and medians it prints can be checked exactly."""
import argparse
import os
import sys
import unittest

ARGS = None


def row(table, regime, e_mkin, e_int, updates, wall):
    return {"table": table, "regime": regime, "e_mkin_kj_kg": e_mkin, "e_int_kj_kg": e_int,
            "stats": {"cell_updates": updates}, "_wall": wall}


def results():
    paper = [{"table": t, "material": "ni-alloy-1", "porosity": 0.4, "u": u, "regime": r}
             for t, u, r in (("2/10", 0.22, "QS"), ("2/10", 0.75, "D"), ("2/10", 1.1, "D"))]
    qs, qdl, d = ("quasistatic", "transitional", "dynamic")
    fine = [row("a", qs, 2.0, 20.0, 8000, 8.0), row("b", d, 100.0, 200.0, 8000, 8.0),
            row("c", d, 200.0, 400.0, 8000, 8.0)]
    # fast: 10x fewer cell updates, E_mkin half of fine's, E_int +10%; one label differs.
    fast = [row("a", qs, 1.0, 22.0, 800, 2.0), row("b", qdl, 50.0, 220.0, 800, 2.0),
            row("c", d, 100.0, 440.0, 800, 2.0)]
    # standard: 2x fewer, E_mkin -10%, E_int unchanged, every label as fine.
    std = [row("a", qs, 1.8, 20.0, 4000, 4.0), row("b", d, 90.0, 200.0, 4000, 4.0),
           row("c", d, 180.0, 400.0, 4000, 4.0)]
    wrap = lambda ours: [{"paper": p, "ours": o} for p, o in zip(paper, ours)]
    return {"fast": wrap(fast), "standard": wrap(std), "fine": wrap(fine)}


class PresetTradeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        sys.path.insert(0, ARGS.scripts)
        global preset_trade
        import preset_trade  # noqa: F401

    def test_summary_counts_and_medians(self):
        md = preset_trade.render(results(), "abc1234")
        self.assertIn("at commit abc1234", md)
        self.assertIn("`fast`: the same regime label as `fine` on 2 of 3 rows; median cost 10x "
                      "below fine in cell updates (4.0x in wall time); E_mkin -50% median "
                      "(-50% to -50%), E_int +10% median (+10% to +10%)", md)
        self.assertIn("`standard`: the same regime label as `fine` on 3 of 3 rows; median cost "
                      "2x below fine in cell updates (2.0x in wall time); E_mkin -10% median", md)
        # The differing label is marked, and every row has a table line.
        self.assertIn("| **QDL** |", md)
        self.assertEqual(sum(1 for l in md.splitlines() if l.startswith("| 2/10 |")), 3)

    def test_failed_row_is_reported_not_counted(self):
        res = results()
        res["fast"][2]["ours"] = {"_failed": "time step collapsed"}
        md = preset_trade.render(res, "abc1234")
        self.assertIn("Over the 2 rows that ran at all three presets", md)
        self.assertIn("failed: fast: time step collapsed", md)


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--scripts", required=True)
    ARGS, rest = ap.parse_known_args()
    unittest.main(argv=[sys.argv[0]] + rest)
