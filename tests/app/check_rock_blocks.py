#!/usr/bin/env python3
"""dem.rocks = "blocks" (docs/design.md, "What a 2D rock stands for"): each disc is one block, a
sphere of its radius whose load is spread over the effective width b.

- Rolling down the 30-degree incline sample without slip, a sphere (I = 2/5 m r^2) reaches
  v = (5/7) g sin(30) t, where the default row of rocks (a cylinder) reaches (2/3) g sin(30) t.
- Dropped on the floor sample, the contact lasts pi sqrt(m / k_n) (undamped, as summary.json
  states it) with m = rho (4/3) pi r^3 t / b, and the auto rule keeps the largest rock's
  overlap at 1 % of its radius.
- The summary says what a rock stands for.

Usage: check_rock_blocks.py IMPACTWALL SAMPLES_DIR OUT_DIR"""
import json
import math
import os
import subprocess
import sys


def fail(msg):
    print("check_rock_blocks: FAIL: " + msg)
    sys.exit(1)


exe, samples, out = sys.argv[1:4]
b = 2.0
blocks = ["--set", 'dem.rocks="blocks"', "--set", "dem.effective_width=%g" % b]


def run(sample, name, extra):
    target = os.path.join(out, name)
    proc = subprocess.run([exe, "run", os.path.join(samples, sample), "-o", target] + extra,
                          capture_output=True, text=True)
    if proc.returncode != 0:
        fail("%s exited %d: %s" % (name, proc.returncode, proc.stderr[-1000:]))
    with open(os.path.join(target, "summary.json")) as f:
        return json.load(f)


rows = run("incline_roll.toml", "roll_rows", [])
roll = run("incline_roll.toml", "roll_blocks", blocks)
t = roll["run"]["duration_s"]
for s, factor, what in ((rows, 2.0 / 3.0, "rows"), (roll, 5.0 / 7.0, "blocks")):
    v = factor * 9.81 * 0.5 * t
    if abs(s["discs"]["max_speed_mps"] - v) > 0.002 * v:
        fail("%s roll at %.5f m/s, expected %.5f m/s" % (what, s["discs"]["max_speed_mps"], v))
if rows["dem"]["rocks"] != "rows" or roll["dem"]["rocks"] != "blocks" or \
        roll["dem"]["effective_width_m"] != b:
    fail("the summary says rocks %r / %r" % (rows["dem"].get("rocks"), roll["dem"].get("rocks")))

drop = run("disc_drop.toml", "drop_blocks", blocks)
r, rho, thickness = 0.1, 2600.0, 1.0
m = rho * 4.0 / 3.0 * math.pi * r ** 3 * thickness / b
kinds = {k["kind"]: k for k in drop["dem"]["contact_kinds"]}
floor = [k for name, k in kinds.items() if name.startswith("rock-boundary")]
if len(floor) != 1:
    fail("contact kinds %s" % list(kinds))
k = floor[0]
if abs(k["duration_s"] - math.pi * math.sqrt(m / k["k_n_N_per_m"])) > 1e-9 * k["duration_s"]:
    fail("contact duration %g s; a block of %g kg on k_n %g gives %g s" % (
        k["duration_s"], m, k["k_n_N_per_m"], math.pi * math.sqrt(m / k["k_n_N_per_m"])))
if abs(k["overlap_m"] - 0.01 * r) > 1e-9:
    fail("overlap %g m at the impact speed, expected 1 %% of r = %g m" % (k["overlap_m"], 0.01 * r))
print("check_rock_blocks: OK: rolls at %.4f m/s (5/7 g sin t), block mass %.3f kg/m over b = %g m"
      % (roll["discs"]["max_speed_mps"], m, b))
