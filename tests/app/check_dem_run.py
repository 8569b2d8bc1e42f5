#!/usr/bin/python3
"""End-to-end check of `impactwall run` on a DEM sample scene: runs the CLI and checks
summary.json against the sample's physics.
Usage: check_dem_run.py IMPACTWALL SCENE OUTDIR CASE   (CASE: disc_drop | incline_roll | pile)"""
import json
import math
import subprocess
import sys


def fail(msg):
    print("check_dem_run: FAIL: " + msg)
    sys.exit(1)


exe, scene, out, case = sys.argv[1:5]
proc = subprocess.run([exe, "run", scene, "-o", out], capture_output=True, text=True)
if proc.returncode != 0:
    fail("exit code %d: %s" % (proc.returncode, proc.stderr.strip()))
with open(out + "/summary.json") as f:
    s = json.load(f)
for key in ("discs", "dem", "energy", "effects", "run"):
    if key not in s:
        fail("summary.json has no '%s'" % key)
d, dem = s["discs"], s["dem"]
if not (0 < dem["dt_s"] <= dem["dt_critical_s"]):
    fail("dt %g not within the critical step %g" % (dem["dt_s"], dem["dt_critical_s"]))
err = s["energy"]["max_relative_balance_error"]
if not (err < 0.02):
    fail("energy balance error %g (tolerance 0.02)" % err)
if d["removed"] != 0:
    fail("%d discs left the domain" % d["removed"])
e = dem["energy_J"]
if case == "disc_drop":
    # Dropped from 1 m (centre 1.1 m, r 0.1): impact speed sqrt(2 g h) = 4.43 m/s.
    if abs(d["max_speed_mps"] - math.sqrt(2 * 9.81 * 1.0)) > 0.01 * 4.43:
        fail("max speed %g, expected 4.43 m/s" % d["max_speed_mps"])
    if sorted(s["effects"]) != ["friction", "gravity", "rigid_boundaries"]:
        fail("effects %s" % s["effects"])
    if not dem["stiffness_auto"]:
        fail("stiffness should be auto")
elif case == "incline_roll":
    # Rolls without slip: v = (2/3) g sin(30) t at t = 1.5 s -> 4.905 m/s.
    v = 2.0 / 3.0 * 9.81 * 0.5 * s["run"]["duration_s"]
    if abs(d["max_speed_mps"] - v) > 0.01 * v:
        fail("max speed %g, expected %g m/s (rolling)" % (d["max_speed_mps"], v))
    if e["friction"] > 1e-6 * abs(e["potential"]):
        fail("a rolling disc dissipated %g J by sliding" % e["friction"])
elif case == "pile":
    if d["count"] != 250:
        fail("%d discs, expected 250" % d["count"])
    if "dem_contacts" not in s["effects"]:
        fail("effects %s" % s["effects"])
    # Settling: the pile ends nearly at rest (kinetic < 1 % of the potential energy released).
    if not (e["kinetic"] < 0.01 * abs(e["potential"])):
        fail("kinetic %g J vs released %g J" % (e["kinetic"], -e["potential"]))
print("check_dem_run: %s ok (%d discs, %d steps, balance error %.2e)" % (case, d["count"], dem["steps"], err))
