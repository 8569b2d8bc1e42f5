#!/usr/bin/python3
"""The sample wall's stresses under its own rocks against CalculiX (ccx) on the same interface
load (docs/calculix.md, "The sample's wall"; docs/validation.md, "The wall's side").

samples/impact_wall.toml run to END s (the first rocks reach the wall at 0.674 s) with a row of
the interface load and of the critical nodes' stresses at every FE step, and SS22 at theta1 =
theta2 = 1/2, the rule of ccx's *DYNAMIC with ALPHA=0: the like-for-like conditions of the
one-rock check (check_calculix_export.py). (With the sample's own records, 25-step means, and
its theta 0.6, ccx's base-corner peaks differed by +0.4 to +19 % and the histories by up to
30 % of the peak at the run's step: the means smooth the load's high frequencies, and theta 0.6
damps the mesh's highest modes, which ALPHA=0 keeps; docs/calculix.md.) The deck `impactwall
export RUN --format calculix --exact` makes ccx solve the wall's own discrete model from the
first load on, at the run's step. Per critical node, the mean of ccx's stresses in the node's
elements (the run's nodal recovery) against the run's record, every EVERY steps:
- each component's history within HISTORY_TOL of the node's peak |component|;
- the peak von Mises (plane strain, the same formula on both) within PEAK_TOL.
Without ccx it exits 77 (CTest's SKIP_RETURN_CODE).
Usage: check_sample_calculix.py IMPACTWALL SAMPLES_DIR OUTDIR [END]"""
import json
import os
import shutil
import subprocess
import sys
import tomllib

import h5py
import numpy as np

from ccx_dat import element_stress, read_dat, run_ccx

SKIP = 77
PEAK_TOL = 0.02
HISTORY_TOL = 0.02
EVERY = 25   # ccx's output, in increments (FE steps)

exe, samples, out = sys.argv[1:4]
end = float(sys.argv[4]) if len(sys.argv) > 4 else 0.70
run_dir = os.path.join(out, "run")


def fail(msg):
    print("check_sample_calculix: FAIL: " + msg)
    sys.exit(1)


ccx = shutil.which("ccx")
if ccx is None:
    print("check_sample_calculix: SKIPPED: CalculiX (ccx, Debian calculix-ccx, installed by "
          "scripts/install-deps) is not on PATH")
    sys.exit(SKIP)

proc = subprocess.run([exe, "run", os.path.join(samples, "impact_wall.toml"), "-o", run_dir, "-q",
                       "--set", "analysis.transient.duration=%g" % end,
                       "--set", "output.snapshots=[0.0, %g]" % end,
                       "--set", "analysis.transient.theta1=0.5",
                       "--set", "analysis.transient.theta2=0.5",
                       "--set", "output.probe_every=1", "--set", "output.interface_loads=true",
                       "--set", "output.interface_loads_every=1"], capture_output=True, text=True)
if proc.returncode != 0:
    fail("run: exit %d: %s %s" % (proc.returncode, proc.stdout, proc.stderr))
summary = json.load(open(os.path.join(run_dir, "summary.json")))
critical = summary["critical_nodes"]
with h5py.File(os.path.join(run_dir, "results.h5"), "r") as f:
    scene = tomllib.loads(f["meta/scene_text"].asstr()[()])
    elements = f["mesh/elements"][:]
    probes = {c["name"]: {k: f["probes/%s/%s" % (c["name"], k)][:]
                          for k in ("t", "sigma_xx", "sigma_yy", "sigma_xy", "von_mises")}
              for c in critical}
body = scene["bodies"][0]
if body.get("plane") != "strain":
    fail("the von Mises below is written for plane strain")
nu = scene["materials"][0]["nu"]
dt = scene["analysis"]["transient"]["dt"]


def von_mises(s):
    """Plane strain, sigma_zz = nu (sxx + syy), as core/fem/material.cpp."""
    sxx, syy, sxy = s[..., 0], s[..., 1], s[..., 2]
    szz = nu * (sxx + syy)
    j2 = ((sxx - syy) ** 2 + (syy - szz) ** 2 + (szz - sxx) ** 2) / 6.0 + sxy ** 2
    return np.sqrt(3.0 * j2)


at_node = {c["name"]: [e for e in range(len(elements)) if c["node"] in elements[e]] for c in critical}
picked = sorted({e for es in at_node.values() for e in es})
folder = os.path.join(out, "ccx")
shutil.rmtree(folder, ignore_errors=True)
proc = subprocess.run([exe, "export", run_dir, "--format", "calculix", "--exact", "-o", folder,
                       "--every", str(EVERY), "--print-elements",
                       ",".join(str(e) for e in picked)], capture_output=True, text=True)
if proc.returncode != 0:
    fail("export: exit %d: %s %s" % (proc.returncode, proc.stdout, proc.stderr))
origin = [l for l in proc.stdout.splitlines() if "the step starts at run time" in l]
t0 = float(origin[0].split("run time ")[1].split(" s")[0]) if origin else 0.0
run_ccx(ccx, folder, fail)
blocks = read_dat(os.path.join(folder, "wall.dat"))
# A static step (the run's static start) writes its block at step time 1 and offsets the
# transient's times by 1 (docs/calculix.md).
static = "*STATIC" in open(os.path.join(folder, "wall.inp")).read()
times = sorted(t for t in blocks if not (static and abs(t - 1.0) < 1e-12))
run_t = np.array([t0 + (t - 1.0 if static else t) for t in times])
ok = True
for c in critical:
    p = probes[c["name"]]
    # The records at ccx's output times (FE step numbers).
    rec = np.rint(p["t"] / dt).astype(int)
    index = {r: i for i, r in enumerate(rec)}
    want = np.rint(run_t / dt).astype(int)
    if any(w not in index for w in want):
        fail("%s: the probe has no record at some of ccx's output times" % c["name"])
    rows = [index[w] for w in want]
    iw = np.stack([p["sigma_xx"][rows], p["sigma_yy"][rows], p["sigma_xy"][rows]], axis=1)
    if not np.allclose(von_mises(iw), p["von_mises"][rows], rtol=1e-5, atol=1.0):
        fail("%s: the von Mises formula here is not the run's" % c["name"])
    cc = np.array([np.mean([element_stress(blocks[t]["S"][e]) for e in at_node[c["name"]]], axis=0)
                   for t in times])
    peak_iw, peak_cc = von_mises(iw).max(), von_mises(cc).max()
    t_iw, t_cc = run_t[np.argmax(von_mises(iw))], run_t[np.argmax(von_mises(cc))]
    scale = np.abs(iw).max(axis=0).max()
    history = np.abs(cc - iw).max(axis=0) / scale
    peak_err = peak_cc / peak_iw - 1.0
    print("check_sample_calculix: %s (node %d, %d element(s)): peak von Mises impactwall %.3f MPa "
          "at %.4f s, ccx %.3f MPa at %.4f s: %+.2f %% (tolerance %g %%); histories differ by at "
          "most sxx %.2f %%, syy %.2f %%, sxy %.2f %% of the peak component %.3f MPa "
          "(tolerance %g %%)" % (
              c["name"], c["node"], len(at_node[c["name"]]), peak_iw / 1e6, t_iw, peak_cc / 1e6,
              t_cc, 100 * peak_err, 100 * PEAK_TOL, *(100 * history), scale / 1e6,
              100 * HISTORY_TOL))
    if abs(peak_err) > PEAK_TOL or np.any(history > HISTORY_TOL):
        ok = False
if len(times) < 0.9 * (end - t0) / (EVERY * dt):
    fail("ccx wrote %d outputs from %g to %g s" % (len(times), t0, end))
if not ok:
    fail("ccx and impactwall differ by more than the tolerance (above)")
print("check_sample_calculix: OK: %d critical nodes, %d ccx outputs (every %d increments) from "
      "t = %.4f s to %g s" % (len(critical), len(times), EVERY, t0, end))
