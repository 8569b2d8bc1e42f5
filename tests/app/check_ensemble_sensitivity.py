#!/usr/bin/env python3
"""`impactwall design --ensemble N` with its sensitivity (docs/accuracy.md, "The design's own
sensitivity"): each rerun is an ensemble of the same N rock paths, and the table compares the
checks on the 95th percentiles.

Checked against the records the ensembles themselves wrote (ensemble/ensemble.json and
ensemble/sensitivity_K/ensemble.json, K = 1, 2, 3): the run column is the base ensemble's checks,
each rerun's column its own ensemble's, each compared by its utilization (its demand where the
capacity is 0); the changes are |DT/2 - run| / |run| and |rerun - DT/2| / |DT/2|; every rerun
drew the same packing seeds; the h/2 rerun applied the element count times 4 and the k_n rerun
max_overlap / sqrt 2; and every rerun ran at half the design run's step (its samples took twice
the steps, from the scene's duration).

Usage: check_ensemble_sensitivity.py IMPACTWALL SCENE OUT"""
import csv
import json
import math
import os
import shutil
import subprocess
import sys


def fail(msg):
    print("check_ensemble_sensitivity: FAIL: " + msg)
    sys.exit(1)


exe, scene, out = sys.argv[1:4]
N = 2
shutil.rmtree(out, ignore_errors=True)
proc = subprocess.run([exe, "design", scene, "-o", out, "--quiet", "--ensemble", str(N),
                       "--ensemble-seed", "11", "--set", "analysis.transient.duration=0.7",
                       "--set", "output.snapshots=[0.0, 0.7]"], capture_output=True, text=True)
if proc.returncode not in (0, 1):
    fail("exit %d: %s" % (proc.returncode, proc.stderr.strip()[-2000:]))
with open(os.path.join(out, "summary.json")) as f:
    summary = json.load(f)
sv = summary["design"].get("sensitivity")
if sv is None or sv.get("ensemble_samples") != N:
    fail("design.sensitivity.ensemble_samples is %r" % (sv or {}).get("ensemble_samples"))


def value(c):
    u = c["utilization"]
    return u if c["capacity"] > 0 and u is not None and math.isfinite(u) else c["demand"]


def ensemble(path):
    with open(os.path.join(path, "ensemble.json")) as f:
        j = json.load(f)
    with open(os.path.join(path, "ensemble.csv")) as f:
        rows = list(csv.DictReader(f))
    return j, rows


base, base_rows = ensemble(os.path.join(out, "ensemble"))
seeds = [r["dem.sources[0].seed"] for r in base_rows]
columns = [{c["name"]: value(c) for c in base["design"]["checks"]}]
steps = [[int(r["steps"]) for r in base_rows]]
expected_keys = [[], ["bodies[0].geometry.element_count=960"], ["dem.max_overlap=0.00707106781"]]
for k in range(3):
    j, rows = ensemble(os.path.join(out, "ensemble", "sensitivity_%d" % (k + 1)))
    if [r["dem.sources[0].seed"] for r in rows] != seeds:
        fail("rerun %d drew other seeds" % (k + 1))
    extra = [o for o in j["overrides"] if not o.startswith(("analysis.transient.duration",
                                                             "output.snapshots"))]
    if extra != expected_keys[k]:
        fail("rerun %d applied %s, expected %s" % (k + 1, extra, expected_keys[k]))
    columns.append({c["name"]: value(c) for c in j["design"]["checks"]})
    steps.append([int(r["steps"]) for r in rows])
for row in sv["checks"]:
    name = row["name"]
    if not math.isclose(row["run"], columns[0][name], rel_tol=1e-12, abs_tol=1e-300):
        fail("%s: run %r, the base ensemble's %r" % (name, row["run"], columns[0][name]))
    for k in range(3):
        if not math.isclose(row["variants"][k], columns[k + 1][name], rel_tol=1e-12, abs_tol=1e-300):
            fail("%s: rerun %d %r, its ensemble's %r" % (name, k + 1, row["variants"][k], columns[k + 1][name]))
    refs = [row["run"], row["variants"][0], row["variants"][0]]
    for k in range(3):
        ref, now = refs[k], row["variants"][k]
        want = 0.0 if ref == now else (None if ref == 0 else abs(now - ref) / abs(ref))
        got = row["change"][k]
        if (want is None) != (got is None) or (want is not None and not math.isclose(got, want, rel_tol=1e-9, abs_tol=1e-15)):
            fail("%s: change %d is %r, expected %r" % (name, k, got, want))
for k in range(3):
    if steps[k + 1] != [2 * n for n in steps[0]]:
        fail("rerun %d took %s FE steps, the base ensemble %s: not half its step" % (k + 1, steps[k + 1], steps[0]))
for v in sv["variants"]:
    if v["status"] != "ok":
        fail("rerun %s: %s %s" % (v["name"], v["status"], v["message"]))
print("check_ensemble_sensitivity: OK: %d checks over 3 reruns of %d rock paths" % (len(sv["checks"]), N))
