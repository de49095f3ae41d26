"""Small PNG plotting in the Python standard library (zlib + struct): an RGB canvas with lines,
rectangles, markers and a built-in 5x7 bitmap font, log-log axes, and a PNG encoder.

    from pngplot import Canvas, LogAxes
    c = Canvas(640, 480)
    ax = LogAxes(c, (70, 20, 620, 420), x_range=(0.1, 100), y_range=(0.01, 100))
    ax.frame(x_label="wall time (s)", y_label="error (%)")
    ax.polyline([(1, 10), (10, 1)], (200, 0, 0), marker="o")
    ax.hline(0.5, (200, 0, 0), dash=(6, 4))
    c.save("plot.png")

Colours are (r, g, b) tuples of 0-255. Pixel coordinates have their origin at the top left.
"""
import math
import struct
import zlib

BLACK = (0, 0, 0)
WHITE = (255, 255, 255)
GREY = (150, 150, 150)
LIGHT_GREY = (225, 225, 225)

# 5x7 glyphs for ASCII 32..126, five columns each, bit 0 the top row.
_FONT = bytes([
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x5F, 0x00, 0x00, 0x00, 0x07, 0x00, 0x07, 0x00,
    0x14, 0x7F, 0x14, 0x7F, 0x14, 0x24, 0x2A, 0x7F, 0x2A, 0x12, 0x23, 0x13, 0x08, 0x64, 0x62,
    0x36, 0x49, 0x55, 0x22, 0x50, 0x00, 0x05, 0x03, 0x00, 0x00, 0x00, 0x1C, 0x22, 0x41, 0x00,
    0x00, 0x41, 0x22, 0x1C, 0x00, 0x08, 0x2A, 0x1C, 0x2A, 0x08, 0x08, 0x08, 0x3E, 0x08, 0x08,
    0x00, 0x50, 0x30, 0x00, 0x00, 0x08, 0x08, 0x08, 0x08, 0x08, 0x00, 0x60, 0x60, 0x00, 0x00,
    0x20, 0x10, 0x08, 0x04, 0x02, 0x3E, 0x51, 0x49, 0x45, 0x3E, 0x00, 0x42, 0x7F, 0x40, 0x00,
    0x42, 0x61, 0x51, 0x49, 0x46, 0x21, 0x41, 0x45, 0x4B, 0x31, 0x18, 0x14, 0x12, 0x7F, 0x10,
    0x27, 0x45, 0x45, 0x45, 0x39, 0x3C, 0x4A, 0x49, 0x49, 0x30, 0x01, 0x71, 0x09, 0x05, 0x03,
    0x36, 0x49, 0x49, 0x49, 0x36, 0x06, 0x49, 0x49, 0x29, 0x1E, 0x00, 0x36, 0x36, 0x00, 0x00,
    0x00, 0x56, 0x36, 0x00, 0x00, 0x08, 0x14, 0x22, 0x41, 0x00, 0x14, 0x14, 0x14, 0x14, 0x14,
    0x00, 0x41, 0x22, 0x14, 0x08, 0x02, 0x01, 0x51, 0x09, 0x06, 0x32, 0x49, 0x79, 0x41, 0x3E,
    0x7E, 0x11, 0x11, 0x11, 0x7E, 0x7F, 0x49, 0x49, 0x49, 0x36, 0x3E, 0x41, 0x41, 0x41, 0x22,
    0x7F, 0x41, 0x41, 0x22, 0x1C, 0x7F, 0x49, 0x49, 0x49, 0x41, 0x7F, 0x09, 0x09, 0x01, 0x01,
    0x3E, 0x41, 0x41, 0x51, 0x32, 0x7F, 0x08, 0x08, 0x08, 0x7F, 0x00, 0x41, 0x7F, 0x41, 0x00,
    0x20, 0x40, 0x41, 0x3F, 0x01, 0x7F, 0x08, 0x14, 0x22, 0x41, 0x7F, 0x40, 0x40, 0x40, 0x40,
    0x7F, 0x02, 0x04, 0x02, 0x7F, 0x7F, 0x04, 0x08, 0x10, 0x7F, 0x3E, 0x41, 0x41, 0x41, 0x3E,
    0x7F, 0x09, 0x09, 0x09, 0x06, 0x3E, 0x41, 0x51, 0x21, 0x5E, 0x7F, 0x09, 0x19, 0x29, 0x46,
    0x46, 0x49, 0x49, 0x49, 0x31, 0x01, 0x01, 0x7F, 0x01, 0x01, 0x3F, 0x40, 0x40, 0x40, 0x3F,
    0x1F, 0x20, 0x40, 0x20, 0x1F, 0x7F, 0x20, 0x18, 0x20, 0x7F, 0x63, 0x14, 0x08, 0x14, 0x63,
    0x03, 0x04, 0x78, 0x04, 0x03, 0x61, 0x51, 0x49, 0x45, 0x43, 0x00, 0x7F, 0x41, 0x41, 0x00,
    0x02, 0x04, 0x08, 0x10, 0x20, 0x00, 0x41, 0x41, 0x7F, 0x00, 0x04, 0x02, 0x01, 0x02, 0x04,
    0x40, 0x40, 0x40, 0x40, 0x40, 0x00, 0x01, 0x02, 0x04, 0x00, 0x20, 0x54, 0x54, 0x54, 0x78,
    0x7F, 0x48, 0x44, 0x44, 0x38, 0x38, 0x44, 0x44, 0x44, 0x20, 0x38, 0x44, 0x44, 0x48, 0x7F,
    0x38, 0x54, 0x54, 0x54, 0x18, 0x08, 0x7E, 0x09, 0x01, 0x02, 0x08, 0x14, 0x54, 0x54, 0x3C,
    0x7F, 0x08, 0x04, 0x04, 0x78, 0x00, 0x44, 0x7D, 0x40, 0x00, 0x20, 0x40, 0x44, 0x3D, 0x00,
    0x00, 0x7F, 0x10, 0x28, 0x44, 0x00, 0x41, 0x7F, 0x40, 0x00, 0x7C, 0x04, 0x18, 0x04, 0x78,
    0x7C, 0x08, 0x04, 0x04, 0x78, 0x38, 0x44, 0x44, 0x44, 0x38, 0x7C, 0x14, 0x14, 0x14, 0x08,
    0x08, 0x14, 0x14, 0x18, 0x7C, 0x7C, 0x08, 0x04, 0x04, 0x08, 0x48, 0x54, 0x54, 0x54, 0x20,
    0x04, 0x3F, 0x44, 0x40, 0x20, 0x3C, 0x40, 0x40, 0x20, 0x7C, 0x1C, 0x20, 0x40, 0x20, 0x1C,
    0x3C, 0x40, 0x30, 0x40, 0x3C, 0x44, 0x28, 0x10, 0x28, 0x44, 0x0C, 0x50, 0x50, 0x50, 0x3C,
    0x44, 0x64, 0x54, 0x4C, 0x44, 0x00, 0x08, 0x36, 0x41, 0x00, 0x00, 0x00, 0x7F, 0x00, 0x00,
    0x00, 0x41, 0x36, 0x08, 0x00, 0x08, 0x04, 0x08, 0x10, 0x08,
])
GLYPH_W, GLYPH_H, GLYPH_ADVANCE = 5, 7, 6


def _glyph(ch):
    code = ord(ch)
    if code < 32 or code > 126:
        code = ord("?")
    i = (code - 32) * 5
    return _FONT[i:i + 5]


def encode_png(width, height, rgb):
    """PNG bytes of an 8-bit RGB image; rgb is a bytes-like of height rows of 3*width bytes."""
    if len(rgb) != 3 * width * height:
        raise ValueError("rgb holds %d bytes, expected %d" % (len(rgb), 3 * width * height))
    stride = 3 * width
    raw = bytearray()
    for y in range(height):
        raw.append(0)  # filter type 0 (None)
        raw += rgb[y * stride:(y + 1) * stride]

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(bytes(raw), 9))
            + chunk(b"IEND", b""))


class Canvas:
    """An RGB raster. Drawing outside it is clipped silently."""

    def __init__(self, width, height, background=WHITE):
        self.width, self.height = int(width), int(height)
        self.pix = bytearray(bytes(background) * (self.width * self.height))

    def set(self, x, y, color):
        x, y = int(x), int(y)
        if 0 <= x < self.width and 0 <= y < self.height:
            i = 3 * (y * self.width + x)
            self.pix[i:i + 3] = bytes(color)

    def fill_rect(self, x0, y0, x1, y1, color):
        x0, x1 = sorted((int(x0), int(x1)))
        y0, y1 = sorted((int(y0), int(y1)))
        x0, x1 = max(0, x0), min(self.width - 1, x1)
        y0, y1 = max(0, y0), min(self.height - 1, y1)
        if x0 > x1 or y0 > y1:
            return
        row = bytes(color) * (x1 - x0 + 1)
        for y in range(y0, y1 + 1):
            i = 3 * (y * self.width + x0)
            self.pix[i:i + len(row)] = row

    def rect(self, x0, y0, x1, y1, color):
        self.line(x0, y0, x1, y0, color)
        self.line(x1, y0, x1, y1, color)
        self.line(x1, y1, x0, y1, color)
        self.line(x0, y1, x0, y0, color)

    def line(self, x0, y0, x1, y1, color, width=1, dash=None):
        """A straight line; width in pixels (a square pen), dash=(on, off) in pixels."""
        dx, dy = x1 - x0, y1 - y0
        n = max(1, int(math.ceil(max(abs(dx), abs(dy)))))
        length = math.hypot(dx, dy)
        r0 = -((width - 1) // 2)
        for k in range(n + 1):
            t = k / n
            if dash:
                s = t * length % (dash[0] + dash[1])
                if s >= dash[0]:
                    continue
            x, y = int(round(x0 + t * dx)), int(round(y0 + t * dy))
            for ox in range(r0, r0 + width):
                for oy in range(r0, r0 + width):
                    self.set(x + ox, y + oy, color)

    def marker(self, x, y, color, shape="o", size=4):
        """A filled marker centred on (x, y): o disk, s square, ^ triangle, d diamond, x cross."""
        x, y = int(round(x)), int(round(y))
        for oy in range(-size, size + 1):
            for ox in range(-size, size + 1):
                if shape == "o":
                    inside = ox * ox + oy * oy <= size * size + size
                elif shape == "s":
                    inside = True
                elif shape == "^":
                    inside = abs(ox) * 2 <= (oy + size)
                elif shape == "d":
                    inside = abs(ox) + abs(oy) <= size
                else:  # "x"
                    inside = abs(abs(ox) - abs(oy)) <= 1
                if inside:
                    self.set(x + ox, y + oy, color)

    @staticmethod
    def text_width(s, scale=1):
        return max(0, len(s) * GLYPH_ADVANCE - 1) * scale

    @staticmethod
    def text_height(scale=1):
        return GLYPH_H * scale

    def text(self, x, y, s, color=BLACK, scale=1, align="left", valign="top", vertical=False):
        """Draws s with the bitmap font. (x, y) is the anchor: align left|center|right and
        valign top|middle|bottom place the text around it. vertical=True reads bottom to top."""
        w, h = self.text_width(s, scale), self.text_height(scale)
        if vertical:
            w, h = h, w
        if align == "center":
            x -= w // 2
        elif align == "right":
            x -= w
        if valign == "middle":
            y -= h // 2
        elif valign == "bottom":
            y -= h
        for n, ch in enumerate(s):
            cols = _glyph(ch)
            for c in range(GLYPH_W):
                bits = cols[c]
                for r in range(GLYPH_H):
                    if not bits >> r & 1:
                        continue
                    u, v = n * GLYPH_ADVANCE + c, r  # along the text, down the glyph
                    if vertical:
                        px, py = x + v * scale, y + h - 1 - (u * scale + scale - 1)
                    else:
                        px, py = x + u * scale, y + v * scale
                    self.fill_rect(px, py, px + scale - 1, py + scale - 1, color)

    def png_bytes(self):
        return encode_png(self.width, self.height, self.pix)

    def save(self, path):
        with open(path, "wb") as f:
            f.write(self.png_bytes())


def _decade_label(e):
    if -3 <= e <= 4:
        return ("%.*f" % (max(0, -e), 10.0 ** e))
    return "1e%d" % e


class LogAxes:
    """Log-log axes in the pixel box (left, top, right, bottom) of a canvas."""

    def __init__(self, canvas, box, x_range, y_range):
        self.c = canvas
        self.left, self.top, self.right, self.bottom = box
        self.lx = (math.log10(x_range[0]), math.log10(x_range[1]))
        self.ly = (math.log10(y_range[0]), math.log10(y_range[1]))

    def px(self, x):
        f = (math.log10(x) - self.lx[0]) / (self.lx[1] - self.lx[0])
        return self.left + f * (self.right - self.left)

    def py(self, y):
        f = (math.log10(y) - self.ly[0]) / (self.ly[1] - self.ly[0])
        return self.bottom - f * (self.bottom - self.top)

    def clamp_y(self, y):
        return min(max(y, 10 ** self.ly[0]), 10 ** self.ly[1])

    def frame(self, x_label="", y_label="", title="", scale=2, grid=True):
        """Box, decade ticks (with minor 2..9 ticks), tick labels, axis labels and a title."""
        c = self.c
        for lo, hi, horizontal in ((self.lx[0], self.lx[1], True), (self.ly[0], self.ly[1], False)):
            for e in range(int(math.floor(lo)), int(math.ceil(hi)) + 1):
                for m in range(1, 10):
                    v = math.log10(m) + e
                    if v < lo - 1e-9 or v > hi + 1e-9:
                        continue
                    major = m == 1
                    if horizontal:
                        p = self.px(10 ** v)
                        if grid and major:
                            c.line(p, self.top, p, self.bottom, LIGHT_GREY)
                        t = 7 if major else 4
                        c.line(p, self.bottom, p, self.bottom - t, BLACK)
                        if major:
                            c.text(p, self.bottom + 10, _decade_label(e), scale=scale, align="center")
                    else:
                        p = self.py(10 ** v)
                        if grid and major:
                            c.line(self.left, p, self.right, p, LIGHT_GREY)
                        t = 7 if major else 4
                        c.line(self.left, p, self.left + t, p, BLACK)
                        if major:
                            c.text(self.left - 6, p, _decade_label(e), scale=scale, align="right",
                                   valign="middle")
        c.rect(self.left, self.top, self.right, self.bottom, BLACK)
        if x_label:
            c.text((self.left + self.right) // 2, self.bottom + 18 + c.text_height(scale), x_label,
                   scale=scale, align="center")
        if y_label:
            c.text(self.left - 14 - c.text_width("0.01", scale) - c.text_height(scale),
                   (self.top + self.bottom) // 2, y_label, scale=scale, valign="middle", vertical=True)
        if title:
            c.text((self.left + self.right) // 2, self.top - 6, title, scale=scale, align="center",
                   valign="bottom")

    def polyline(self, points, color, width=2, marker=None, marker_size=4, dash=None):
        """Joins (x, y) points in data units; y is clamped into the axes' range."""
        pts = [(self.px(x), self.py(self.clamp_y(y))) for x, y in points]
        for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
            self.c.line(x0, y0, x1, y1, color, width=width, dash=dash)
        if marker:
            for x, y in pts:
                self.c.marker(x, y, color, marker, marker_size)

    def hline(self, y, color, width=1, dash=(6, 4)):
        p = self.py(self.clamp_y(y))
        self.c.line(self.left + 1, p, self.right - 1, p, color, width=width, dash=dash)

    def vline(self, x, color, width=1, dash=None):
        p = self.px(x)
        self.c.line(p, self.top + 1, p, self.bottom - 1, color, width=width, dash=dash)


def nice_log_range(values, pad=0.15):
    """Decade-aligned (lo, hi) covering the positive values, widened by pad decades."""
    v = [x for x in values if x is not None and x > 0 and math.isfinite(x)]
    if not v:
        return 0.1, 10.0
    lo, hi = math.log10(min(v)) - pad, math.log10(max(v)) + pad
    lo, hi = math.floor(lo), math.ceil(hi)
    if hi - lo < 1:
        hi = lo + 1
    return 10.0 ** lo, 10.0 ** hi


def legend(canvas, x, y, entries, scale=2, swatch=26):
    """Entries (label, color, style) in a column from (x, y); style "line", "dash" or a marker
    shape. Returns the y below the last entry."""
    step = canvas.text_height(scale) + 8
    for label, color, style in entries:
        mid = y + canvas.text_height(scale) // 2
        if style == "dash":
            canvas.line(x, mid, x + swatch, mid, color, width=2, dash=(6, 4))
        elif style == "line":
            canvas.line(x, mid, x + swatch, mid, color, width=2)
        else:
            canvas.line(x, mid, x + swatch, mid, color, width=2)
            canvas.marker(x + swatch // 2, mid, color, style, 4)
        canvas.text(x + swatch + 8, y, label, scale=scale)
        y += step
    return y
