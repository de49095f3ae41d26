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
