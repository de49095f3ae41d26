#!/usr/bin/env python3
"""Unit test of scripts/pngplot.py: a tiny plot decodes to the expected PNG."""
import argparse
import os
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from png_read import SIGNATURE, read_png  # noqa: E402

ARGS = None


class PngPlotTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        sys.path.insert(0, ARGS.scripts)
        global pngplot
        import pngplot  # noqa: F401

    def test_encoder_round_trip(self):
        w, h = 3, 2
        rgb = bytes(range(3 * w * h))
        data = pngplot.encode_png(w, h, rgb)
        self.assertEqual(data[:8], SIGNATURE)
        pw, ph, depth, ctype, raw = read_png(data)
        self.assertEqual((pw, ph, depth, ctype), (w, h, 8, 2))
        self.assertEqual(len(raw), h * (1 + 3 * w))
        rows = [raw[y * (1 + 3 * w):(y + 1) * (1 + 3 * w)] for y in range(h)]
        self.assertTrue(all(r[0] == 0 for r in rows))  # filter 0 on every row
        self.assertEqual(b"".join(r[1:] for r in rows), rgb)

    def test_encoder_rejects_wrong_size(self):
        with self.assertRaises(ValueError):
            pngplot.encode_png(2, 2, bytes(11))

    def test_tiny_plot_decodes(self):
        w, h = 160, 120
        c = pngplot.Canvas(w, h)
        ax = pngplot.LogAxes(c, (40, 10, 150, 90), x_range=(0.1, 10), y_range=(1, 100))
        ax.frame(x_label="t (s)", y_label="err", scale=1)
        ax.polyline([(0.2, 50), (1, 10), (5, 2)], (200, 0, 0), marker="o")
        ax.hline(20, (0, 0, 200))
        pngplot.legend(c, 45, 100, [("a", (200, 0, 0), "o")], scale=1)
        c.text(-20, -3, "clipped text", scale=2)  # off the canvas: must not wrap or raise
        path = os.path.join(ARGS.work, "tiny.png")
        c.save(path)
        data = open(path, "rb").read()
        pw, ph, depth, ctype, raw = read_png(data)
        self.assertEqual((pw, ph, depth, ctype), (w, h, 8, 2))
        self.assertEqual(len(raw), h * (1 + 3 * w))
        # Something was drawn in red (the line) and in black (the frame); the right edge column
        # of the first row stays white (nothing wrapped around from the clipped text).
        pix = b"".join(raw[y * (1 + 3 * w) + 1:(y + 1) * (1 + 3 * w)] for y in range(h))
        colours = {pix[i:i + 3] for i in range(0, len(pix), 3)}
        self.assertIn(bytes((200, 0, 0)), colours)
        self.assertIn(bytes((0, 0, 0)), colours)
        self.assertEqual(pix[3 * (w - 1):3 * w], bytes((255, 255, 255)))

    def test_log_axes_mapping(self):
        c = pngplot.Canvas(10, 10)
        ax = pngplot.LogAxes(c, (0, 0, 100, 200), x_range=(1, 100), y_range=(1, 100))
        self.assertAlmostEqual(ax.px(10), 50)
        self.assertAlmostEqual(ax.py(10), 100)
        self.assertEqual(pngplot.nice_log_range([0.3, 40]), (0.1, 100.0))

    def test_text_width(self):
        self.assertEqual(pngplot.Canvas.text_width("ab", 2), 22)


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--scripts", required=True)
    ap.add_argument("--work", required=True)
    ARGS, rest = ap.parse_known_args()
    os.makedirs(ARGS.work, exist_ok=True)
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
