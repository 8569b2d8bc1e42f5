#!/usr/bin/env python3
"""`impactwall study` end to end on the paper's beam: a 2 x 2 study (mesh size x element order)
with the transient shortened to a few steps.

Checks: study.csv has one row per variant; the reference (the last combination, T6 on the fine
mesh) has f1 error 0; T3 on the coarse mesh is further from it than T6 on the coarse mesh (T3 is
stiffer: a physics fact, not a tolerance); study.png is a non-blank PNG when Qt is there
(--expect-png); --reference analytic puts T6 within 1 % of Timoshenko; a bad key exits 2 naming
the variant, before anything runs.

usage: check_study.py IMPACTWALL SCENE OUT_DIR [--expect-png]
"""
import csv
import os
import shutil
import struct
import subprocess
import sys
import zlib


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def num(row, col):
    try:
        return float(row[col])
    except (KeyError, ValueError):
        fail(f"variant {row.get('variant')}: {col} is {row.get(col)!r}, expected a number")


def run(exe, args):
    p = subprocess.run([exe] + args, capture_output=True, text=True, timeout=600)
    return p.returncode, p.stdout, p.stderr


def png_pixels(path):
    """Decodes an 8-bit RGB/RGBA non-interlaced PNG into rows of bytes (no PIL needed)."""
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        fail(f"{path} is not a PNG")
    pos, idat, width = 8, b"", 0
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if depth != 8 or colour not in (2, 6) or interlace:
                fail(f"{path}: unexpected PNG format depth {depth} colour {colour}")
            bpp = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += body
    raw = zlib.decompress(idat)
    stride = width * bpp
    rows, prev = [], bytearray(stride)
    for y in range(height):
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
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                pr = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pr) & 255
        rows.append(bytes(line))
        prev = line
    return width, height, bpp, rows


def main():
    exe, scene, out = sys.argv[1], sys.argv[2], sys.argv[3]
    expect_png = "--expect-png" in sys.argv[4:]
    shutil.rmtree(out, ignore_errors=True)
    short = ["--set", "analysis.transient.duration=0.002", "--set", "output.snapshots=[0.0]"]
    vary = ["--vary", "bodies[0].geometry.element_size=0.5,0.25", "--vary", "bodies[0].order=1,2"]

    d = os.path.join(out, "finest")
    rc, so, se = run(exe, ["study", scene, "-o", d] + vary + short)
    if rc != 0:
        fail(f"study exited {rc}\n{so}\n{se}")
    rows = list(csv.DictReader(open(os.path.join(d, "study.csv"))))
    if len(rows) != 4:
        fail(f"study.csv has {len(rows)} rows, expected 4")
    by = {(r["bodies[0].geometry.element_size"], r["bodies[0].order"]): r for r in rows}
    for r in rows:
        if r["status"] != "ok":
            fail(f"variant {r['variant']} is {r['status']}: {r['message']}")
        for col in ("f1_Hz", "f2_Hz", "vm_quarter_span_Pa", "steps", "wall_time_s",
                    "energy_balance_error"):
            if r.get(col, "") == "":
                fail(f"variant {r['variant']}: no {col}")
    fine_t6, coarse_t6, coarse_t3 = by[("0.25", "2")], by[("0.5", "2")], by[("0.5", "1")]
    if rows[-1] is not fine_t6:
        fail("the last row is not the last combination (0.25, T6)")
    if num(fine_t6, "f1_rel_error") != 0.0 or num(fine_t6, "wall_time_ratio") != 1.0:
        fail(f"reference row: f1 error {fine_t6['f1_rel_error']}, wall ratio "
             f"{fine_t6['wall_time_ratio']} (expected 0 and 1)")
    e3, e6 = num(coarse_t3, "f1_rel_error"), num(coarse_t6, "f1_rel_error")
    if not e3 > e6:
        fail(f"coarse T3 f1 error {e3} is not above coarse T6's {e6} (T3 is stiffer)")
    if num(coarse_t3, "f1_Hz") <= num(fine_t6, "f1_Hz"):
        fail("coarse T3 f1 is not above the reference (T3 is stiffer)")
    if "wall/ref" not in so or "reference: finest: variant 04" not in so:
        fail("printed table lacks the wall-time ratio or the reference line:\n" + so)
    for k in range(1, 5):
        if not os.path.exists(os.path.join(d, f"variant_{k:02d}", "summary.json")):
            fail(f"variant_{k:02d}/summary.json missing")

    png = os.path.join(d, "study.png")
    if expect_png:
        if not os.path.exists(png):
            fail("study.png missing")
        w, h, bpp, px = png_pixels(png)
        colours, non_white = set(), 0
        for line in px:
            for i in range(0, len(line), bpp):
                p = line[i:i + 3]
                colours.add(p)
                non_white += p != b"\xff\xff\xff"
        if w < 400 or h < 300 or len(colours) < 8 or non_white < 0.01 * w * h:
            fail(f"study.png looks blank ({w}x{h}, {len(colours)} colours, {non_white} non-white)")
    elif "plot      skipped" not in so:
        fail("without Qt the study should say the plot was skipped")

    # Analytic reference: T6 at h = 0.25 within 1 % of Timoshenko (point supports soften a bit).
    d2 = os.path.join(out, "analytic")
    rc, so, se = run(exe, ["study", scene, "-o", d2, "--reference", "analytic", "-q",
                           "--vary", "bodies[0].order=1,2"] + short)
    if rc != 0:
        fail(f"study --reference analytic exited {rc}\n{so}\n{se}")
    rows = list(csv.DictReader(open(os.path.join(d2, "study.csv"))))
    if not num(rows[1], "f1_rel_error") < 0.01 or not num(rows[0], "f1_rel_error") > 0.01:
        fail(f"analytic f1 errors T3 {rows[0]['f1_rel_error']}, T6 {rows[1]['f1_rel_error']}")
    if rows[0]["vm_quarter_span_rel_error"] != "":
        fail("the analytic reference has no probe value, its error should be empty")

    # A bad key: exit 2, the loader's message naming the variant, nothing run.
    d3 = os.path.join(out, "bad")
    rc, so, se = run(exe, ["study", scene, "-o", d3, "--vary", "bodies[0].order=1,2",
                           "--vary", "bodies[0].geometry.elemnt_size=0.5"] + short)
    if rc != 2 or "variant 01" not in se or "did you mean 'element_size'" not in se:
        fail(f"bad key: exit {rc}, stderr {se!r}")
    if os.path.exists(os.path.join(d3, "variant_01")):
        fail("bad key: a variant was run before the error")
    rc, so, se = run(exe, ["study", scene, "-o", d3, "--vary", "bodies[0].order=1,3"] + short)
    if rc != 2 or "variant 02" not in se:
        fail(f"bad value: exit {rc}, stderr {se!r}")
    print("ok")


if __name__ == "__main__":
    main()
