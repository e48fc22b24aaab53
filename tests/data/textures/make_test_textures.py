#!/usr/bin/env python3
"""Writes the small texture files tests/TextureTest.cpp reads, byte for byte the same on every run.

Good files have texel values the tests know; bad files are broken in one known way each.
Run from anywhere: python3 tests/data/textures/make_test_textures.py
"""
import os
import random
import struct
import zlib

here = os.path.dirname(os.path.abspath(__file__))


def png(width, height, channels, rows, bit_depth=8):
    color_type = {1: 0, 2: 4, 3: 2, 4: 6}[channels]
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xffffffff)
    raw = b""
    for row in rows:
        raw += b"\x00" + (bytes(row) if bit_depth == 8 else b"".join(struct.pack(">H", v) for v in row))
    header = struct.pack(">IIBBBBB", width, height, bit_depth, color_type, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")


def bmp565(width, height, pixels, masks=(0xF800, 0x07E0, 0x001F), header_size=40, compression=3):
    """A 16-bit BI_BITFIELDS BMP; `pixels` top row first, each (r5, g6, b5)."""
    stride = (width * 2 + 3) // 4 * 4
    data = b""
    for row in reversed(pixels):  # BMP rows run bottom-up
        line = b"".join(struct.pack("<H", (r << 11) | (g << 5) | b) for r, g, b in row)
        data += line + b"\x00" * (stride - len(line))
    offset = 14 + 40 + 12
    info = struct.pack("<IiiHHIIiiII", header_size, width, height, 1, 16, compression, len(data), 2835, 2835, 0, 0)
    fields = struct.pack("<III", *masks)
    return b"BM" + struct.pack("<IHHI", offset + len(data), 0, 0, offset) + info + fields + data


def write(name, data):
    with open(os.path.join(here, name), "wb") as f:
        f.write(data)


# A 2 x 2 gray image: top row 0, 255; bottom row 128, 64.
gray = png(2, 2, 1, [[0, 255], [128, 64]])
write("gray2x2.png", gray)
# RGBA 2 x 1: opaque red, half-transparent green.
write("rgba2x1.png", png(2, 1, 4, [[255, 0, 0, 255, 0, 255, 0, 128]]))
# 16-bit gray 1 x 1 of 32768.
write("gray16.png", png(1, 1, 1, [[32768]], bit_depth=16))
# 16-bit 5-6-5 BMP, 2 x 2: red, green / blue, white.
write("rgb565.bmp", bmp565(2, 2, [[(31, 0, 0), (0, 63, 0)], [(0, 0, 31), (31, 63, 31)]]))

# Radiance HDR, 2 x 1, flat RGBE (no run-length encoding for widths below 8): every texel the
# flat tangent-space normal (0.5, 0.5, 1), exact in RGBE (mantissas 64, 64, 128, exponent 129).
write("flat_normal.hdr", b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 2\n" + bytes([64, 64, 128, 129]) * 2)
# Uncompressed 24-bit TGA, 2 x 1, bottom-up: blue-green-red bytes of (10, 20, 30) and (200, 100, 50).
write("rgb2x1.tga", struct.pack("<BBBHHBHHHHBB", 0, 0, 2, 0, 0, 0, 0, 0, 2, 1, 24, 0) + bytes([30, 20, 10, 50, 100, 200]))

# Bad files.
write("truncated.png", gray[: len(gray) // 2])
rng = random.Random(4)
write("random_bytes.png", bytes(rng.randrange(256) for _ in range(512)))
write("empty.png", b"")
# A 16-bit BMP whose info header claims bitfields compression with a size no BMP version has.
write("bad_header16.bmp", bmp565(2, 2, [[(1, 2, 3), (4, 5, 6)], [(7, 8, 9), (10, 11, 12)]], header_size=20))
# A 16-bit BMP with an unknown compression code.
write("bad_compression16.bmp", bmp565(2, 2, [[(1, 2, 3), (4, 5, 6)], [(7, 8, 9), (10, 11, 12)]], compression=9))
