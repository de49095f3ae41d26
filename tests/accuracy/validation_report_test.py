#!/usr/bin/env python3
"""Unit test of scripts/validation.py's ensemble rows: the median of each value over the seeds,
the most frequent label (no label on a tie), failed seeds left out, and the label text."""
import argparse
import sys
import unittest

ARGS = None
QS, QDL, D = ("quasistatic", "transitional", "dynamic")


def seed(regime, e_mkin, wall=1.0):
    keys = ("rho_final_g_cc", "p_st_gpa", "p_cal_gpa", "e_int_kj_kg", "shock_width_over_d")
    out = {k: 1.0 for k in keys}
    out.update(regime=regime, e_mkin_kj_kg=e_mkin, _wall=wall)
    return out


class ValidationReportTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        sys.path.insert(0, ARGS.scripts)
        global validation
        import validation  # noqa: F401

    def test_median_majority_and_wall(self):
        row = validation.combine([seed(D, 30.0), seed(QDL, 20.0), seed(QDL, 22.0), seed(QDL, 21.0)])
        self.assertEqual(row["regime"], QDL)
        self.assertAlmostEqual(row["e_mkin_kj_kg"], 21.5)  # the mean of the middle two
        self.assertAlmostEqual(row["_wall"], 4.0)
        self.assertEqual(validation.label_text(row), "QDL (D 1, QDL 3)")

    def test_a_tie_has_no_label(self):
        row = validation.combine([seed(D, 30.0), seed(QDL, 20.0)])
        self.assertIsNone(row["regime"])
        self.assertEqual(validation.label_text(row), "tie D1/QDL1")

    def test_failed_seeds_are_left_out(self):
        row = validation.combine([seed(D, 30.0), {"_failed": "time step collapsed", "_wall": 2.0},
                                  seed(D, 40.0)])
        self.assertEqual(row["regime"], D)
        self.assertEqual(row["_seeds"], 2)
        self.assertAlmostEqual(row["e_mkin_kj_kg"], 35.0)
        self.assertEqual(validation.label_text(row), "D")
        none = validation.combine([{"_failed": "bad input", "_wall": 0.5}])
        self.assertEqual(none["_failed"], "bad input")


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--scripts", required=True)
    ARGS, rest = ap.parse_known_args()
    unittest.main(argv=[sys.argv[0]] + rest)
