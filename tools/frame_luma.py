#!/usr/bin/env python3
"""Mean and standard deviation of the luminance over the terrain of frames
written by `lavaflow run --frames` (docs/GALLERY.md): Rec. 709 luma of the
sRGB-encoded pixel, in [0, 1], over the pixels that are neither
lava-coloured (red above green by 20 and above blue by 50 levels, red over
60: tests/render_test.h's is_lava), nor the HUD's box (the top-left
HUD_W x HUD_H pixels), nor sky (blue above red by 40 levels in the top
third). Usage: frame_luma.py FRAME.png [...]. Reads 8-bit RGB or RGBA,
non-interlaced PNG (what lavaflow writes) with the standard library only."""
import math
import struct
import sys
import zlib

HUD_W, HUD_H = 320, 40


def read_png(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"{path}: not a PNG")
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if depth != 8 or ctype not in (2, 6) or interlace:
                raise ValueError(f"{path}: only 8-bit RGB/RGBA, non-interlaced")
            bpp = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw, stride = zlib.decompress(idat), w * bpp
    out, prev = bytearray(), bytearray(stride)
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        out += line
        prev = line
    return w, h, bpp, out


def main():
    if len(sys.argv) < 2:
        sys.exit("usage: frame_luma.py FRAME.png [...]")
    for path in sys.argv[1:]:
        w, h, bpp, px = read_png(path)
        s = s2 = 0.0
        n = 0
        for y in range(h):
            for x in range(w):
                if x < HUD_W and y < HUD_H:
                    continue
                r, g, b = px[(y * w + x) * bpp:(y * w + x) * bpp + 3]
                if r > 60 and r >= g + 20 and r >= b + 50:
                    continue
                if y < h // 3 and b >= r + 40:
                    continue
                l = (0.2126 * r + 0.7152 * g + 0.0722 * b) / 255
                s += l
                s2 += l * l
                n += 1
        mean = s / n
        print(f"{path}: {n} terrain pixels, luminance mean {mean:.3f}, sd {math.sqrt(max(s2 / n - mean * mean, 0)):.3f}")


main()
