"""CalculiX (ccx) helpers of the checks against it: run a deck, read its .dat (docs/calculix.md)."""
import os
import subprocess

import numpy as np


def run_ccx(ccx, folder, fail):
    """ccx -i wall in `folder` on one thread (its log to ccx.log); `fail(msg)` on an error."""
    env = dict(os.environ, OMP_NUM_THREADS="1")
    with open(os.path.join(folder, "ccx.log"), "w") as log:
        proc = subprocess.run([ccx, "-i", "wall"], cwd=folder, stdout=log, stderr=subprocess.STDOUT,
                              env=env)
    text = open(os.path.join(folder, "ccx.log")).read()
    if proc.returncode != 0 or "*ERROR" in text:
        fail("ccx in %s: exit %d, see ccx.log: %s" % (folder, proc.returncode,
                                                     [l for l in text.splitlines() if "ERROR" in l][:3]))


def read_dat(path):
    """ccx's .dat: {time: {"U": {node0: (ux, uy)}, "S": {element0: [ip rows (sxx syy szz sxy)]}}}"""
    blocks, kind, t = {}, None, None
    for line in open(path):
        if "displacements (vx,vy,vz)" in line or "stresses (elem, integ.pnt." in line:
            kind = "U" if "displacements" in line else "S"
            t = float(line.split()[-1])
            blocks.setdefault(t, {"U": {}, "S": {}})
            continue
        f = line.split()
        if kind == "U" and len(f) == 4:
            blocks[t]["U"][int(f[0]) - 1] = (float(f[1]), float(f[2]))
        elif kind == "S" and len(f) == 8:
            blocks[t]["S"].setdefault(int(f[0]) - 1, []).append([float(v) for v in f[2:6]])
    return blocks


def element_stress(rows):
    """Mean of the integration points: sxx, syy, sxy."""
    m = np.mean(np.array(rows), axis=0)
    return np.array([m[0], m[1], m[3]])
