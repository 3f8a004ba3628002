#!/usr/bin/python3
"""Checks two screenshots of a `cotrans view` page (at an early and a late time) by their pixels:
each is not blank (many distinct colours, many pixels off the background), the object (orange,
a colour nothing else on the page has) is drawn in both and its centroid moved between them, and
the obstacle (magenta) is drawn. Exit 0 when every check holds, 1 naming each that fails.

usage: view_pixels.py EARLY.png LATE.png
Pure python (zlib): no imaging package needed."""
import struct
import sys
import zlib

BACKGROUND = (0xF3, 0xF5, 0xF8)
MIN_COLOURS = 200  # distinct colours in a screenshot
MIN_DRAWN = 0.05  # fraction of pixels off the background
MIN_OBJECT = 200  # orange pixels
MIN_OBSTACLE = 200  # magenta pixels
MIN_MOVE = 15.0  # pixels between the object's centroids


def read_png(path):
    """(width, height, rows of (r, g, b) tuples) of an 8-bit RGB or RGBA PNG."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"{path}: not a PNG")
    pos, idat, head = 8, b"", None
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if kind == b"IHDR":
            head = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        elif kind == b"IEND":
            break
    w, h, depth, colour, _, _, interlace = head
    if depth != 8 or colour not in (2, 6) or interlace:
        raise ValueError(f"{path}: 8-bit RGB(A), non-interlaced PNG expected")
    bpp = 3 if colour == 2 else 4
    raw = zlib.decompress(idat)
    stride = w * bpp
    prev = bytearray(stride)
    rows = []
    for y in range(h):
        ftype = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if ftype == 1:
                line[x] = (line[x] + a) & 255
            elif ftype == 2:
                line[x] = (line[x] + b) & 255
            elif ftype == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif ftype == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[x] = (line[x] + pred) & 255
        rows.append([tuple(line[x:x + 3]) for x in range(0, stride, bpp)])
        prev = line
    return w, h, rows


def report(shots, failures, min_move):
    """The object's move between the first two shots (at least min_move pixels), then every
    failure; the exit code (shared with render_pixels.py)."""
    a, b = shots[0]["centroid"], shots[1]["centroid"]
    if a and b:
        move = ((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2) ** 0.5
        print(f"the object's centroid moved {move:.1f} px")
        if move < min_move:
            failures.append(f"the object did not move ({move:.1f} px, at least {min_move})")
    for f in failures:
        print("FAIL: " + f)
    return 1 if failures else 0


def is_object(p):  # orange: red high, green half, blue low
    r, g, b = p
    return r > 150 and 0.3 * r < g < 0.75 * r and b < 0.25 * r


def is_obstacle(p):  # magenta: red and blue high and alike, green low
    r, g, b = p
    return r > 80 and b > 80 and g < 0.35 * min(r, b) and abs(r - b) < 0.35 * max(r, b)


def measure(path):
    w, h, rows = read_png(path)
    colours, drawn, obj, obs = set(), 0, [], 0
    for y, row in enumerate(rows):
        for x, p in enumerate(row):
            colours.add(p)
            if max(abs(p[k] - BACKGROUND[k]) for k in range(3)) > 12:
                drawn += 1
            if is_object(p):
                obj.append((x, y))
            if is_obstacle(p):
                obs += 1
    centroid = None
    if obj:
        centroid = (sum(x for x, _ in obj) / len(obj), sum(y for _, y in obj) / len(obj))
    return {"colours": len(colours), "drawn": drawn / (w * h), "object": len(obj),
            "centroid": centroid, "obstacle": obs}


def main(argv):
    if len(argv) != 3:
        print(__doc__)
        return 2
    shots = [measure(p) for p in argv[1:]]
    failures = []
    for path, m in zip(argv[1:], shots):
        print(f"{path}: {m['colours']} colours, {100 * m['drawn']:.1f}% drawn, "
              f"object {m['object']} px at {m['centroid']}, obstacle {m['obstacle']} px")
        if m["colours"] < MIN_COLOURS or m["drawn"] < MIN_DRAWN:
            failures.append(f"{path}: blank ({m['colours']} colours, "
                            f"{100 * m['drawn']:.1f}% of the pixels drawn)")
        if m["object"] < MIN_OBJECT:
            failures.append(f"{path}: no object drawn ({m['object']} orange pixels)")
        if m["obstacle"] < MIN_OBSTACLE:
            failures.append(f"{path}: no obstacle drawn ({m['obstacle']} magenta pixels)")
    return report(shots, failures, MIN_MOVE)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
