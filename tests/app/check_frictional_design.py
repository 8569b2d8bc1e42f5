#!/usr/bin/env python3
"""The sample's wall on a frictional base ([[supports]] type = "frictional"; docs/design-checks.md,
"On a frictional base"), `impactwall design` over the first second of the impacts:

- at t = 0 the base carries the wall's weight (N = rho g A t from the mesh in results.h5) and no
  shear;
- at every record the base presses (N >= 0) and its shear stays within Coulomb's mu N;
- summary.json's frictional_base figures are those of /base_motion, taken from t = 0;
- the impact checks read the run's own slide and tilt (their demands are those figures, their
  notes say so), and no check but "rocks passed" has an infinite utilization.

Usage: check_frictional_design.py IMPACTWALL SAMPLES_DIR OUT_DIR"""
import json
import math
import os
import subprocess
import sys

import h5py
import numpy as np


def fail(msg):
    print("check_frictional_design: FAIL: " + msg)
    sys.exit(1)


exe, samples, out = sys.argv[1:4]
os.makedirs(out, exist_ok=True)
with open(os.path.join(samples, "impact_wall.toml")) as f:
    text = f.read()
fixed = '[[supports]]\nset = "base"\nfix = ["x", "y"]'
if fixed not in text:
    fail("the sample's fixed base is not where this check expects it")
mu = 0.6
text = text.replace(fixed, '[[supports]]\nset = "base"\ntype = "frictional"\nmu = %g\n'
                    'subgrade_modulus = "100 MN/m3"' % mu)
scene = os.path.join(out, "wall_on_base.toml")
with open(scene, "w") as f:
    f.write(text)
run = os.path.join(out, "run")
proc = subprocess.run([exe, "design", scene, "-o", run, "--no-sensitivity",
                       "--set", "analysis.transient.duration=1.0",
                       "--set", "output.snapshots=[0.0, 0.5, 1.0]"],
                      capture_output=True, text=True)
if proc.returncode not in (0, 1):   # 1: the design fails its checks, which is a verdict
    fail("impactwall design exited %d: %s" % (proc.returncode, proc.stderr[-2000:]))

with open(os.path.join(run, "summary.json")) as f:
    summary = json.load(f)
if "frictional_base" not in summary.get("effects", []):
    fail("effects %s lack frictional_base" % summary.get("effects"))
with h5py.File(os.path.join(run, "results.h5"), "r") as h5:
    nodes = h5["mesh/nodes"][:]
    elements = h5["mesh/elements"][:]
    base = h5["sections/base"]
    n, v = base["N"][:], base["V"][:]
    motion = {k: h5["base_motion/" + k][:] for k in ("t", "slide", "rotation", "uplift")}
p = nodes[elements]
area = 0.5 * np.abs((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1]) -
                    (p[:, 2, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 0, 1])).sum()
weight = 2400.0 * 9.81 * area * 1.0
if abs(n[0] - weight) > 1e-6 * weight or abs(v[0]) > 1e-6 * weight:
    fail("at t = 0 the base carries N = %.6g N, V = %.3g N; the weight is %.6g N" % (n[0], v[0], weight))
if n.min() < -1e-6 * weight:
    fail("the base pulled on the wall: N = %.6g N" % n.min())
excess = (np.abs(v) - mu * n).max()
if excess > 1e-6 * weight:
    fail("the base shear exceeds mu N by %.3g N" % excess)
slide = np.abs(motion["slide"] - motion["slide"][0]).max()
tilt = np.abs(motion["rotation"] - motion["rotation"][0]).max()
fb = summary.get("frictional_base")
if fb is None:
    fail("summary.json has no frictional_base")
for key, want in (("slide_max_m", slide), ("tilt_max_rad", tilt),
                  ("uplift_max", motion["uplift"].max())):
    if not math.isclose(fb[key], want, rel_tol=1e-12, abs_tol=1e-15):
        fail("frictional_base.%s = %r, /base_motion gives %r" % (key, fb[key], want))
checks = {c["name"]: c for c in summary["design"]["checks"]}
s, r = checks["sliding (impact)"], checks["rocking (impact)"]
if not math.isclose(s["demand"], slide, rel_tol=1e-12) or "in the run" not in s["note"]:
    fail("sliding (impact) does not read the run: %s" % s)
stab = summary["design"]["stability"]["frictional_base"]
if not math.isclose(r["demand"], max(stab["tilt_max_rad"]), rel_tol=1e-12) or "in the run" not in r["note"]:
    fail("rocking (impact) does not read the run: %s" % r)
if stab["base_friction"] != mu:
    fail("the design's base friction is %r, the base's %r" % (stab["base_friction"], mu))
for c in summary["design"]["checks"]:
    if c["name"] != "rocks passed" and (c["utilization"] is None or not math.isfinite(c["utilization"])):
        fail("check %s has utilization %r" % (c["name"], c["utilization"]))
print("check_frictional_design: OK: weight %.1f N on the base at t = 0, |V| <= mu N (mu = %.2f) over %d "
      "records, slide %.4f m, tilt %.4f rad, up to %.0f %% of the base lifted"
      % (weight, mu, len(n), slide, tilt, 100 * motion["uplift"].max()))
