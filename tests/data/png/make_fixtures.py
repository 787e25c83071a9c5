#!/usr/bin/python3
"""Writes the PNG fixtures of tests/png_decode_test.cpp: small images whose rows use every
one of PNG's five filter types (row y uses filter y % 5), filtered here from the
specification, and the raw pixels they must decode to. Pillow reads each file back and must
agree, so that the fixtures do not rest on this script alone. Run from any folder:
/usr/bin/python3 tests/data/png/make_fixtures.py"""
import os
import random
import struct
import zlib

from PIL import Image

HERE = os.path.dirname(os.path.abspath(__file__))


def paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    if pa <= pb and pa <= pc:
        return a
    return b if pb <= pc else c


def filtered(rows, bpp):
    out = bytearray()
    prev = bytes(len(rows[0]))
    for y, row in enumerate(rows):
        f = y % 5
        out.append(f)
        for i, v in enumerate(row):
            left = row[i - bpp] if i >= bpp else 0
            up = prev[i]
            upleft = prev[i - bpp] if i >= bpp else 0
            pred = [0, left, up, (left + up) // 2, paeth(left, up, upleft)][f]
            out.append((v - pred) & 0xFF)
        prev = row
    return bytes(out)


def chunk(kind, data):
    body = kind + data
    return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))


def write(name, width, height, colour, channels, seed):
    rng = random.Random(seed)
    rows = [bytes(rng.randrange(256) for _ in range(width * channels)) for _ in range(height)]
    png = b"\x89PNG\r\n\x1a\n"
    png += chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, colour, 0, 0, 0))
    packed = zlib.compress(filtered(rows, channels), 9)
    half = len(packed) // 2  # two IDAT chunks: a decoder must join them
    png += chunk(b"IDAT", packed[:half]) + chunk(b"IDAT", packed[half:]) + chunk(b"IEND", b"")
    with open(os.path.join(HERE, name + ".png"), "wb") as f:
        f.write(png)
    raw = b"".join(rows)
    with open(os.path.join(HERE, name + ".raw"), "wb") as f:
        f.write(raw)
    mode = {0: "L", 2: "RGB", 4: "LA", 6: "RGBA"}[colour]
    assert Image.open(os.path.join(HERE, name + ".png")).convert(mode).tobytes() == raw, name


write("rgb_filters", 13, 10, 2, 3, 1)
write("rgba_filters", 9, 7, 6, 4, 2)
write("grey_filters", 6, 5, 0, 1, 3)
write("grey_alpha_filters", 5, 5, 4, 2, 4)
Image.new("P", (4, 4)).save(os.path.join(HERE, "palette.png"))
