#!/usr/bin/env python3
"""docs/accuracy.md's figure drawn from the saved study (docs/accuracy-results.json) through
`mesoshock plot --chart`: the size convergence.py asks for, each quantity's colour on the plot,
and a chart file with a bad key refused with the key named."""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from png_read import rgb_pixels  # noqa: E402

ARGS = None


class ErrorFigureTest(unittest.TestCase):
    def test_figure_from_the_saved_study(self):
        sys.path.insert(0, ARGS.scripts)
        import convergence  # noqa: E402
        with tempfile.TemporaryDirectory() as d:
            png = os.path.join(d, "acc.png")
            subprocess.run([sys.executable, os.path.join(ARGS.scripts, "convergence.py"), "--from-json",
                            ARGS.results, "--out", os.path.join(d, "acc.md"), "--png", png,
                            "--mesoshock", ARGS.mesoshock], check=True, stdout=subprocess.DEVNULL)
            rows = rgb_pixels(open(png, "rb").read())
        self.assertEqual((len(rows[0]), len(rows)), convergence.PNG_SIZE)
        counts = {}
        for row in rows:
            for p in row:
                counts[p] = counts.get(p, 0) + 1
        # Each quantity: 3 panels of a 2.5 px line through up to 5 markers, a dashed noise floor
        # across each panel and a legend swatch: far over 300 pixels of its exact colour. A
        # quantity missing from the figure, or a blank figure, has none.
        for colour in convergence.COLORS:
            self.assertGreater(counts.get(tuple(colour), 0), 300, colour)
        # Mostly white ground, but not only: a blank figure is all white.
        white = counts.get((255, 255, 255), 0) / (len(rows) * len(rows[0]))
        self.assertTrue(0.5 < white < 0.97, white)

    def test_a_bad_chart_is_refused_naming_the_key(self):
        with tempfile.TemporaryDirectory() as d:
            spec = os.path.join(d, "c.json")
            json.dump({"curves": [{"x": [1, 2], "y": [1], "colour": "#ff0000"}]}, open(spec, "w"))
            p = subprocess.run([ARGS.mesoshock, "plot", "--chart", spec, "--out", os.path.join(d, "c.png")],
                               capture_output=True, text=True)
            self.assertEqual(p.returncode, 2, p.stderr)
            self.assertIn("curves[0].x and .y", p.stderr)
            self.assertFalse(os.path.exists(os.path.join(d, "c.png")))


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--scripts", required=True)
    ap.add_argument("--mesoshock", required=True)
    ap.add_argument("--results", required=True)
    ARGS, rest = ap.parse_known_args()
    unittest.main(argv=[sys.argv[0]] + rest)
