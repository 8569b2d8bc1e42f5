#!/usr/bin/env python3
"""The wall under the run's own rock loads (docs/accuracy.md, "The wall under the run's own
loads"), on samples/one_rock.toml, where one rock's path does not depend on the step or the mesh:

- the replay reruns the design's rock path: its run column is the design's own concrete checks;
- its DT/2 and h/2 columns, the wall alone under the recorded load, agree within 2 % with the
  full reruns at DT/2 and at DT/2 with h/2 (the rock and the wall both rerun, two way): the
  one-way load transfer onto the same and onto the finer wall is right, and a stiff wall's own
  motion hardly changes its contact with the rock;
- its changes are |DT/2 - run| / |run| and |h/2 - DT/2| / |DT/2| of its values.

Usage: check_wall_replay.py IMPACTWALL SAMPLES_DIR OUT_DIR"""
import json
import math
import os
import shutil
import subprocess
import sys


def fail(msg):
    print("check_wall_replay: FAIL: " + msg)
    sys.exit(1)


exe, samples, out = sys.argv[1:4]
shutil.rmtree(out, ignore_errors=True)
proc = subprocess.run([exe, "design", os.path.join(samples, "one_rock.toml"), "-o", out, "--quiet"],
                      capture_output=True, text=True)
if proc.returncode not in (0, 1):
    fail("exit %d: %s" % (proc.returncode, proc.stderr.strip()[-2000:]))
with open(os.path.join(out, "summary.json")) as f:
    des = json.load(f)["design"]
sv = des["sensitivity"]
w = sv.get("wall_replay")
if not w or w["status"] != "ok":
    fail("wall_replay %s" % w)
checks = {c["name"]: c for c in des["checks"]}
rows = {r["name"]: r for r in sv["checks"]}
names = [c["name"] for c in w["checks"]]
if names != ["concrete tension", "concrete compression"]:
    fail("replayed checks %s" % names)
worst = 0.0
for c in w["checks"]:
    name = c["name"]
    if not math.isclose(c["run"], checks[name]["utilization"], rel_tol=1e-12):
        fail("%s: replay run %r, the design's %r (not the same rock path)" % (name, c["run"], checks[name]["utilization"]))
    full = rows[name]["variants"]
    for key, k in (("dt_half", 0), ("h_half", 1)):
        d = abs(c[key] - full[k]) / abs(full[k])
        worst = max(worst, d)
        if d > 0.02:
            fail("%s: replay %s %g against the full rerun's %g (%.2f %%)" % (name, key, c[key], full[k], 100 * d))
    for axis, (ref, now) in enumerate(((c["run"], c["dt_half"]), (c["dt_half"], c["h_half"]))):
        want = 0.0 if ref == now else abs(now - ref) / abs(ref)
        if not math.isclose(c["change"][axis], want, rel_tol=1e-9, abs_tol=1e-15):
            fail("%s: change %d %r, from the values %r" % (name, axis, c["change"][axis], want))
print("check_wall_replay: OK: the replay keeps the path; against the full reruns within %.2f %%" % (100 * worst))
