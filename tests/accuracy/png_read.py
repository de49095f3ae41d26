"""Reads back the chunks of a PNG file (standard library only) for the accuracy tests."""
import struct
import zlib

SIGNATURE = b"\x89PNG\r\n\x1a\n"


def read_png(data):
    """Returns (width, height, bit_depth, colour_type, raw) where raw is the decompressed IDAT
    stream. Raises AssertionError on a malformed file (bad signature, CRC, missing chunks)."""
    assert data[:8] == SIGNATURE, "no PNG signature"
    pos, chunks = 8, []
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + n]
        (crc,) = struct.unpack(">I", data[pos + 8 + n:pos + 12 + n])
        assert crc == zlib.crc32(kind + body) & 0xFFFFFFFF, "bad CRC in %r" % kind
        chunks.append((kind, body))
        pos += 12 + n
    assert chunks and chunks[0][0] == b"IHDR", "IHDR is not the first chunk"
    assert chunks[-1][0] == b"IEND", "no IEND at the end"
    w, h, depth, ctype, comp, filt, interlace = struct.unpack(">IIBBBBB", chunks[0][1])
    assert (comp, filt, interlace) == (0, 0, 0)
    raw = zlib.decompress(b"".join(b for k, b in chunks if k == b"IDAT"))
    return w, h, depth, ctype, raw


def rgb_pixels(data):
    """The pixels of an 8-bit RGB PNG (non-interlaced) as a list of rows of (r, g, b), the scanline
    filters (PNG specification, section 9) undone."""
    w, h, depth, ctype, raw = read_png(data)
    assert (depth, ctype) == (8, 2), "not 8-bit RGB"
    stride, bpp = 3 * w, 3
    rows, prev, pos = [], bytearray(stride), 0
    for _ in range(h):
        kind, line = raw[pos], bytearray(raw[pos + 1:pos + 1 + stride])
        pos += 1 + stride
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if kind == 1:
                line[i] = (line[i] + a) & 0xFF
            elif kind == 2:
                line[i] = (line[i] + b) & 0xFF
            elif kind == 3:
                line[i] = (line[i] + (a + b) // 2) & 0xFF
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pred) & 0xFF
            else:
                assert kind == 0, "unknown filter %d" % kind
        rows.append([tuple(line[3 * x:3 * x + 3]) for x in range(w)])
        prev = line
    return rows
