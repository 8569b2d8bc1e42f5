#!/usr/bin/env python3
"""Peak contact force and contact duration of a rock hitting a near-rigid FE block head on
(docs/validation.md, "The wall's side"), against the closed form of the clipped linear
spring-dashpot on a rigid surface.

Usage: check_contact_force.py IMPACTWALL SAMPLES_DIR WORK_DIR OFFSET [--set KEY=VALUE ...]

OFFSET [m] moves the point of impact up the face from mid-height (a mesh node of the face).

The run is samples/one_rock.toml with E = 1e13 Pa, rho = 1e5 kg/m3 (the block takes under 2 %
of the rock's energy), the rock sent at 5 m/s along the impact face's normal, and the interface
load recorded at every FE step (1e-6 s, about 940 steps per contact). The measured force is the
sum of the recorded nodal loads (the force the rock puts on the block); the duration runs from
the first to the last step that carries a load.

Reference, with m = rho pi r^2 t of the rock, k_n from summary.json (the scene's input: the
automatic stiffness), zeta the damping ratio for which the clipped law returns e_n = 0.5, and
omega = sqrt(k / m): the overlap x(t) = v0 exp(-zeta w t) sin(w_d t) / w_d solves
m x'' + c x' + k x = 0, x(0) = 0, x'(0) = v0; the force is F = k x + c x' until it reaches 0
(the clip), which ends the contact. Tolerance 2 % on both."""
import json
import math
import subprocess
import sys

import h5py


def clipped_restitution(z):
    w = math.sqrt(1.0 - z * z)
    phase = math.pi - math.atan2(2.0 * z * w, 1.0 - 2.0 * z * z)
    t = phase / w
    return -math.exp(-z * t) * (math.cos(phase) - z / w * math.sin(phase))


def zeta_for(e):
    lo, hi = 0.0, 0.99
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if clipped_restitution(mid) > e:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def closed_form(k, m, e, v0):
    z = zeta_for(e)
    w = math.sqrt(k / m)
    wd = w * math.sqrt(1.0 - z * z)
    c = 2.0 * z * math.sqrt(k * m)
    # The clip: k x + c x' = 0 first at w_d t = pi - atan2(2 zeta sqrt(1 - zeta^2), 1 - 2 zeta^2).
    t_end = (math.pi - math.atan2(2.0 * z * math.sqrt(1 - z * z), 1.0 - 2.0 * z * z)) / wd
    peak = 0.0
    n = 200000
    for i in range(n + 1):
        t = t_end * i / n
        x = v0 * math.exp(-z * w * t) * math.sin(wd * t) / wd
        xd = v0 * math.exp(-z * w * t) * (math.cos(wd * t) - z * w / wd * math.sin(wd * t))
        peak = max(peak, k * x + c * xd)
    return peak, t_end


def main():
    impactwall, samples, work = sys.argv[1], sys.argv[2], sys.argv[3]
    offset = float(sys.argv[4])
    extra = sys.argv[5:]
    nx, ny = -1.0 / math.hypot(1.0, 0.2), 0.2 / math.hypot(1.0, 0.2)
    v0, r = 5.0, 0.15
    face = (7.1 + 0.2 * offset, 0.5 + offset)
    start = (face[0] + (r + 0.005) * nx, face[1] + (r + 0.005) * ny)
    sets = ["materials[0].E=1e13", "materials[0].rho=1e5", "analysis.transient.duration=0.004",
            "dem.discs[0].velocity=[%r, %r]" % (-v0 * nx, -v0 * ny),
            "dem.discs[0].position=[%r, %r]" % start,
            "output.interface_loads=true", "output.interface_loads_every=1"]
    cmd = [impactwall, "run", samples + "/one_rock.toml", "-o", work, "-q"]
    for s in sets:
        cmd += ["--set", s]
    cmd += extra
    subprocess.run(cmd, check=True)
    summary = json.load(open(work + "/summary.json"))
    k = summary["dem"]["normal_stiffness_N_per_m"]
    m = 2600.0 * math.pi * r * r * 1.0
    peak_ref, t_ref = closed_form(k, m, 0.5, v0)
    with h5py.File(work + "/results.h5", "r") as f:
        force = f["interface_loads/force"][()]
        t0 = f["interface_loads/t_start"][()]
        t1 = f["interface_loads/t_end"][()]
    total = force.sum(axis=1)
    mag = [math.hypot(fx, fy) for fx, fy in total]
    peak = max(mag)
    loaded = [i for i, v in enumerate(mag) if v > 1e-9 * peak]
    duration = t1[loaded[-1]] - t0[loaded[0]]
    ok = True
    for name, got, ref in (("peak force [N]", peak, peak_ref), ("duration [s]", duration, t_ref)):
        err = 100.0 * (got - ref) / ref
        good = abs(err) <= 2.0
        ok &= good
        print("%-15s measured %.6g closed form %.6g error %+.2f %% (tolerance 2 %%) %s"
              % (name, got, ref, err, "ok" if good else "FAIL"))
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
