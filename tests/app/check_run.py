#!/usr/bin/python3
"""End-to-end check of `impactwall run` on a sample scene: runs the CLI, then reads
summary.json and checks the documented keys and the physics figures it reports.
Usage: check_run.py IMPACTWALL SCENE OUTDIR [--set k=v ...]"""
import json
import math
import subprocess
import sys


def fail(msg):
    print("check_run: FAIL: " + msg)
    sys.exit(1)


def main():
    exe, scene, out = sys.argv[1:4]
    extra = sys.argv[4:]
    proc = subprocess.run([exe, "run", scene, "-o", out] + extra, capture_output=True, text=True)
    if proc.returncode != 0:
        fail("exit code %d: %s" % (proc.returncode, proc.stderr.strip()))
    if proc.stdout.count("\r"):
        fail("progress bar printed into a pipe")
    with open(out + "/summary.json") as f:
        s = json.load(f)
    for key in ("program", "scene", "effects", "run", "probes", "modes_Hz", "warnings", "energy"):
        if key not in s:
            fail("summary.json has no '%s'" % key)
    if not s["program"]["version"]:
        fail("no program.version")
    if len(s["scene"]["sha256"]) != 64:
        fail("scene.sha256 is not a SHA-256 hex digest")
    for key in ("duration_s", "dt_s", "steps", "wall_time_s"):
        if key not in s["run"]:
            fail("run.%s missing" % key)
    if s["run"]["steps"] != round(s["run"]["duration_s"] / s["run"]["dt_s"]):
        fail("run.steps inconsistent with duration and dt")
    # Beam: the first two bending modes are within 2 % of Timoshenko (63.07, 241.03 Hz).
    modes = s["modes_Hz"]
    if abs(modes[0] - 63.07) > 0.02 * 63.07 or abs(modes[1] - 241.03) > 0.02 * 241.03:
        fail("modes %s not near Timoshenko 63.07 / 241.03 Hz" % modes[:2])
    # SS22 with theta = 1/2 closes the energy ledger to round-off.
    err = s["energy"]["max_relative_balance_error"]
    if not (err < 1e-8):
        fail("energy balance error %g" % err)
    for name, p in s["probes"].items():
        if not (p["max_von_mises_Pa"] > 0 and math.isfinite(p["max_von_mises_Pa"])):
            fail("probe %s has no positive finite max von Mises" % name)
    for e in ("fe_elastic_t6", "fe_inertia_consistent", "supports", "point_load"):
        if e not in s["effects"]:
            fail("effects lacks %s: %s" % (e, s["effects"]))
    for e in ("gravity", "rayleigh_damping", "edge_pressure"):
        if e in s["effects"]:
            fail("effects lists %s, which the scene does not ask for" % e)
    print("check_run: ok (%d steps, modes %.3f %.3f Hz)" % (s["run"]["steps"], modes[0], modes[1]))


main()
