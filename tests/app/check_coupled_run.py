#!/usr/bin/python3
"""End-to-end check of `impactwall design` on the impact wall sample (paper 5.2), shortened to
DURATION seconds: runs the CLI (design = run + checks), then checks summary.json (coupling
block, rocks against the wall, critical nodes, energy, the design block), probes.csv, and
results.h5 (FE and disc snapshots, probes) with h5py; then --fail-on-check exits 3 on a
failing verdict.
Usage: check_coupled_run.py IMPACTWALL SCENE OUTDIR DURATION [--expect-report]
With --expect-report (a build with Qt) report.pdf must exist, hold every section (pdftotext)
and its snapshot and history pages must carry drawings (pdftoppm: non-white pixels)."""
import json
import subprocess
import sys

import h5py


def fail(msg):
    print("check_coupled_run: FAIL: " + msg)
    sys.exit(1)


exe, scene, out, duration = sys.argv[1:5]
expect_report = "--expect-report" in sys.argv[5:]
half = float(duration) / 2
cmd = [exe, "design", scene, "-o", out, "--quiet", "--set", "analysis.transient.duration=" + duration,
       "--set", "output.snapshots=[0.0, %g, %s]" % (half, duration),
       "--set", "output.interface_loads=true", "--set", "output.interface_loads_every=25"]
proc = subprocess.run(cmd, capture_output=True, text=True)
if proc.returncode != 0:
    fail("exit code %d: %s" % (proc.returncode, proc.stderr.strip()))
with open(out + "/summary.json") as f:
    s = json.load(f)
for key in ("coupling", "discs", "dem", "energy", "effects", "critical_nodes", "probes", "sections"):
    if key not in s:
        fail("summary.json has no '%s'" % key)
for effect in ("fe_elastic_t3", "dem_contacts", "rigid_boundaries", "fe_coupling_pinballs",
               "gravity", "friction"):
    if effect not in s["effects"]:
        fail("effect '%s' missing from %s" % (effect, s["effects"]))
if len(s["effects"]) != len(set(s["effects"])):
    fail("an effect is listed twice: %s" % s["effects"])
c, d = s["coupling"], s["discs"]
if c["pinballs"] <= 0 or c["substeps"] < 1:
    fail("coupling block %s" % c)
if abs(c["fe_dt_s"] - c["substeps"] * c["dem_dt_s"]) > 1e-9 * c["fe_dt_s"]:
    fail("DT %g is not n = %d DEM steps of %g" % (c["fe_dt_s"], c["substeps"], c["dem_dt_s"]))
# The sample gives its own DT (no preset): summary.json says "custom" with the DT the run used.
acc = s.get("accuracy")
if acc is None or acc["preset"] != "custom" or acc["fe_dt_s"] != c["fe_dt_s"] or c["fe_dt_s"] != 4e-6:
    fail("accuracy block %s (the sample's DT is 4e-6 s, no preset)" % acc)
if abs(acc["dt_factor"] * c["staggered_limit_s"] - c["fe_dt_s"]) > 1e-12 or "measured" in acc:
    fail("accuracy block %s against the staggered limit %g s" % (acc, c["staggered_limit_s"]))
# The phase times account for every FE step of the loop and fit in the run's wall time.
ph = s["run"].get("phases_s")
parts = ("detection", "contact_forces", "dem_integration", "fe_solve", "coupling", "output")
if ph is None or any(k not in ph for k in parts + ("steps",)):
    fail("summary.json run.phases_s is %s (expected %s and steps)" % (ph, parts))
if ph["steps"] != s["run"]["steps"] or any(ph[k] < 0 for k in parts) or ph["fe_solve"] <= 0:
    fail("run.phases_s %s against %d FE steps" % (ph, s["run"]["steps"]))
if sum(ph[k] for k in parts) > s["run"]["wall_time_s"]:
    fail("run.phases_s sum to more than the run's wall time %g s" % s["run"]["wall_time_s"])
if d["count"] != 138:
    fail("%d rocks, the paper has 138" % d["count"])
if d["retained"] + d["passed"] < d["in_domain"]:
    fail("retained %d + passed %d < in domain %d" % (d["retained"], d["passed"], d["in_domain"]))
# The rocks reach the wall: work goes into it, and the wall feels more than its weight.
if not c["work_on_fe_J"] > 1.0:
    fail("the rocks did %g J of work on the wall" % c["work_on_fe_J"])
if not (d["highest_point_at_wall_m"] or 0) > 0.1:
    fail("no rock came to the wall (highest point %s)" % d["highest_point_at_wall_m"])
self_weight = 2400 * 9.81 * 1.0   # Pa, rho g h at the base of a 1 m wall, order of magnitude
crit = s["critical_nodes"]
if len(crit) != 3:
    fail("%d critical nodes, the sample asks for 3" % len(crit))
if not all(crit[i]["max_von_mises_Pa"] >= crit[i + 1]["max_von_mises_Pa"] for i in range(2)):
    fail("critical nodes not sorted by peak: %s" % crit)
if not crit[0]["max_von_mises_Pa"] > 10 * self_weight:
    fail("peak von Mises %g Pa: the impacts did not load the wall" % crit[0]["max_von_mises_Pa"])
err = s["energy"]["max_relative_balance_error"]
if not err < 0.02:
    fail("coupled energy balance error %g (tolerance 0.02)" % err)
with h5py.File(out + "/results.h5", "r") as h:
    if len(h["snapshots"]) != 3 or len(h["disc_snapshots"]) != 3:
        fail("snapshots %d FE, %d discs (want 3 each)" % (len(h["snapshots"]), len(h["disc_snapshots"])))
    for name in ("bottom_right", "critical_1", "critical_2", "critical_3"):
        if name not in h["probes"]:
            fail("probe %s missing in results.h5" % name)
        vm = h["probes"][name]["von_mises"][:]
        if len(vm) < 10:
            fail("probe %s has %d records" % (name, len(vm)))
    if "transferred_to_fe" not in h["dem_energy"]:
        fail("/dem_energy has no transferred_to_fe")
    # Newton's second law on the wall (docs/validation.md, "The wall's side"): the impulse of
    # the base reactions (the base section's N and V, trapezoid rule over its records), of the
    # rocks (the recorded interface load, every row's mean times its interval) and of the
    # wall's weight (rho g times the mesh area) add up to the wall's momentum at the end (it
    # starts at rest; its momentum at the end, the integral of rho v over the last snapshot's
    # velocity field, is that of its ringing, 1-2 % of the rocks' impulse). Tolerance: 2 % of
    # the rocks' impulse in x, and of the weight's in y: the base resultants are records every
    # 25 steps of a ringing force, whose trapezoid rule is off by 0.2-0.8 % (measured on two
    # rock paths); a 10 % error in the section forces or the loads breaks it.
    import tomllib
    import numpy as np
    scene_data = tomllib.loads(h["meta/scene_text"].asstr()[()])
    rho = scene_data["materials"][0]["rho"]
    g = 9.81
    nodes = h["mesh/nodes"][()]
    area = 0.0
    for e in h["mesh/elements"][()]:
        (x0, y0), (x1, y1), (x2, y2) = nodes[e[0]], nodes[e[1]], nodes[e[2]]
        area += 0.5 * abs((x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0))
    thickness = h["meta"].attrs["thickness"]
    weight = rho * g * area * thickness
    base = h["sections/base"]
    t = base["t"][()]
    reaction = (np.trapz(base["V"][()], t), np.trapz(base["N"][()], t))
    loads = h["interface_loads"]
    dt_rows = loads["t_end"][()] - loads["t_start"][()]
    total = loads["force"][()].sum(axis=1)
    rocks = ((total[:, 0] * dt_rows).sum(), (total[:, 1] * dt_rows).sum())
    gravity = (0.0, -weight * (t[-1] - t[0]))
    last = str(len(h["time"]) - 1)
    if abs(h["time"][-1] - t[-1]) > 1e-9:
        fail("the last snapshot (t = %g s) is not at the end of the records (%g s)" % (h["time"][-1], t[-1]))
    velocity = h["snapshots/" + last + "/velocity"][()]
    momentum = np.zeros(2)
    for e in h["mesh/elements"][()]:
        (x0, y0), (x1, y1), (x2, y2) = nodes[e[0]], nodes[e[1]], nodes[e[2]]
        a_e = 0.5 * abs((x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0))
        momentum += rho * thickness * a_e * velocity[e[:3]].mean(axis=0)   # exact for T3
    scale = (abs(rocks[0]), abs(gravity[1]))
    if not scale[0] > 0.1 * scale[1]:
        fail("the rocks' impulse on the wall in x is %g N s: the rocks did not load it" % rocks[0])
    for k, axis in enumerate("xy"):
        residual = reaction[k] + rocks[k] + gravity[k] - momentum[k]
        if not abs(residual) <= 0.02 * scale[k]:
            fail("wall impulse in %s: base %g + rocks %g + weight %g - momentum at the end %g = "
                 "%g N s (tolerance %g)" % (axis, reaction[k], rocks[k], gravity[k], momentum[k],
                                            residual, 0.02 * scale[k]))
    # /wall_load is the resultant of the same load: its impulse and its moment sums about the
    # origin (at the nodes' reference positions) equal those of /interface_loads, row by row
    # (relative 1e-9 of the largest row).
    wl = h["wall_load"]
    node_ids = loads["nodes"][()]
    fxy = loads["force"][()]
    px, py = nodes[node_ids, 0], nodes[node_ids, 1]
    expect = {"fx": fxy[:, :, 0].sum(axis=1), "fy": fxy[:, :, 1].sum(axis=1),
              "y_fx": (fxy[:, :, 0] * py).sum(axis=1), "x_fy": (fxy[:, :, 1] * px).sum(axis=1)}
    if wl["t_end"].shape != loads["t_end"].shape or np.abs(wl["t_end"][()] - loads["t_end"][()]).max() > 1e-12:
        fail("/wall_load rows %s do not match /interface_loads rows %s" % (wl["t_end"].shape, loads["t_end"].shape))
    for key, want in expect.items():
        got = wl[key][()]
        tol = 1e-9 * max(1.0, np.abs(want).max())
        if np.abs(got - want).max() > tol:
            fail("/wall_load/%s differs from the interface loads by %g (tolerance %g)" % (key, np.abs(got - want).max(), tol))
    impulse_note = "impulse balance %.2f %% / %.2f %% (the wall's momentum at the end %.2f %% / %.2f %%)" % (
        tuple(100 * abs(reaction[k] + rocks[k] + gravity[k] - momentum[k]) / scale[k] for k in range(2)) +
        tuple(100 * abs(momentum[k]) / scale[k] for k in range(2)))
# The wall ledger: the work the rocks did on the wall and the work it received agree (the
# interface solve, docs/design.md), scaled on the wall's own energy; bound 1e-3 (measured 3e-6
# at the end, 1.5e-5 at worst on 0.8 s).
wall = s["energy"]
for key in ("wall_relative_balance_error", "wall_relative_balance_error_max"):
    if not wall[key] <= 1e-3:
        fail("energy.%s = %g (tolerance 1e-3)" % (key, wall[key]))
des = s.get("design")
if des is None:
    fail("summary.json has no 'design'")
names = [c["name"] for c in des["checks"]]
for name in ("concrete tension", "concrete compression", "overturning (static)", "sliding (static)",
             "resultant in the middle third", "bearing", "sliding (impact)", "rocking (impact)",
             "overturning (impact)", "height", "rocks passed", "accumulation"):
    if name not in names:
        fail("design check '%s' missing (%s)" % (name, names))
if des["code"] != "nbr11682" or des["verdict"] not in ("pass", "fail"):
    fail("design block %s" % {k: des[k] for k in ("code", "verdict")})
verdict = all(chk["pass"] for chk in des["checks"])
if (des["verdict"] == "pass") != verdict:
    fail("verdict %s but checks say %s" % (des["verdict"], verdict))
for chk in des["checks"]:
    if chk["name"] in ("overturning (static)", "sliding (static)") and not chk["unconfirmed"]:
        fail("the NBR 11682 default factor of '%s' is not marked unconfirmed" % chk["name"])
    if not chk["clause"]:
        fail("check '%s' names no clause" % chk["name"])
    # No factor of 0 and no infinite utilization from a transient instant (the stability checks
    # read the wall as a rigid block: docs/design-checks.md).
    if chk["name"] != "rocks passed" and (chk["utilization"] is None or chk["capacity"] is None
                                          or chk["capacity"] <= 0):
        fail("check '%s': capacity %s, utilization %s" % (chk["name"], chk["capacity"], chk["utilization"]))
stab = des.get("stability")
if stab is None or "impact" not in stab or "rotation_max_rad" not in stab["impact"]:
    fail("design.stability is %s" % stab)
blk = stab["block"]
if abs(blk["weight_N"] - weight) > 1e-6 * weight:
    fail("design.stability.block weight %g N, the mesh's rho g A t %g N" % (blk["weight_N"], weight))
# The sample's peaks sit at the base corners: each is measured on the wall against the mesh.
# Physics: at a singular corner the stress grows under refinement, one element away it changes
# far less.
corners = des.get("corner_mesh_check")
if not corners:
    fail("design.corner_mesh_check is empty, but the sample's peaks sit at base corners")
for cm in corners:
    coarse, fine = cm["corner_von_mises_Pa"]
    inside_coarse, inside_fine = cm["inside_von_mises_Pa"]
    growth = fine / coarse - 1.0
    change = abs(inside_fine / inside_coarse - 1.0)
    if growth < 0.05:
        fail("corner node %d: von Mises %g -> %g Pa under refinement, expected growth" % (cm["node"], coarse, fine))
    if change > growth:
        fail("node %d: one element away it changed %.3g, the corner %.3g" % (cm["node"], change, growth))
    ec, ef = cm["elements"]
    if not (3 * ec < ef < 6 * ec):
        fail("corner check meshes %d and %d elements (want about 4x)" % (ec, ef))
# The concrete checks read the base section's N and M over a linear stress distribution
# (docs/design-checks.md): recomputed here from results.h5 and the mesh's base width.
import numpy as np
with h5py.File(out + "/results.h5", "r") as h5:
    xy = h5["mesh/nodes"][()]
    sec = h5["sections/base"]
    N, M, ts = sec["N"][()], sec["M"][()], sec["t"][()]
ybase = xy[:, 1].min()
at_base = np.abs(xy[:, 1] - ybase) < 1e-9
B = xy[at_base, 0].max() - xy[at_base, 0].min()
sigma_t = np.abs(M) / (B * B / 6.0) - N / B
sigma_c = np.abs(M) / (B * B / 6.0) + N / B
ss = des.get("section_stress")
if ss is None or ss["section"] != "base":
    fail("design.section_stress is %s" % ss)
for key, series in (("tension", sigma_t), ("compression", sigma_c)):
    want, when = series.max(), ts[series.argmax()]
    if abs(ss[key + "_Pa"] - want) > 1e-9 * abs(want) or abs(ss[key + "_time_s"] - when) > 1e-12:
        fail("section %s %g Pa at %g s, from /sections/base %g Pa at %g s"
             % (key, ss[key + "_Pa"], ss[key + "_time_s"], want, when))
    chk = next(c for c in des["checks"] if c["name"] == "concrete " + key)
    if abs(chk["demand"] - want) > 1e-9 * abs(want):
        fail("check 'concrete %s' demand %g, the section's %g" % (key, chk["demand"], want))
# The sensitivity reruns (docs/accuracy.md): DT/2, then h/2 or 2 k_n beside it; the changes as
# stated in design.sensitivity.method, recomputed from the values.
sv = des.get("sensitivity")
if sv is None:
    fail("summary.json has no design.sensitivity")
if [v["name"] for v in sv["variants"]] != ["DT/2", "DT/2, h/2", "DT/2, 2 k_n"]:
    fail("sensitivity variants %s" % [v["name"] for v in sv["variants"]])
dt = s["run"]["dt_s"]
for v in sv["variants"]:
    if v["status"] != "ok":
        fail("sensitivity rerun %s: %s %s" % (v["name"], v["status"], v["message"]))
    if "analysis.transient.dt=%.9g" % (dt / 2) not in v["overrides"]:
        fail("rerun %s does not halve DT = %g: %s" % (v["name"], dt, v["overrides"]))
    if abs(v["steps"] - 2 * s["run"]["steps"]) > 1:
        fail("rerun %s took %d steps, the run %d (want twice)" % (v["name"], v["steps"], s["run"]["steps"]))
if "bodies[0].geometry.element_count=960" not in sv["variants"][1]["overrides"]:
    fail("the h/2 rerun does not give 4x the 240 elements: %s" % sv["variants"][1]["overrides"])
if "dem.max_overlap=%.9g" % (0.01 / 2 ** 0.5) not in sv["variants"][2]["overrides"]:
    fail("the 2 k_n rerun does not take max_overlap / sqrt 2: %s" % sv["variants"][2]["overrides"])
if [r["name"] for r in sv["checks"]] != names:
    fail("sensitivity rows %s, checks %s" % ([r["name"] for r in sv["checks"]], names))
for row, chk in zip(sv["checks"], des["checks"]):
    by_u = chk["capacity"] is not None and chk["capacity"] > 0 and chk["utilization"] is not None
    want = chk["utilization"] if by_u else chk["demand"]
    if row["quantity"] != ("utilization" if by_u else chk["unit"]) or abs(row["run"] - want) > 1e-12 * abs(want):
        fail("sensitivity row %s: %s %g, the check's %g" % (row["name"], row["quantity"], row["run"], want))
    v = row["variants"]
    refs = (row["run"], v[0], v[0])
    for axis in range(3):
        a, b = v[axis], refs[axis]
        want = 0.0 if a == b else (None if b == 0 else abs(a - b) / abs(b))
        got = row["change"][axis]
        if (want is None) != (got is None) or (want is not None and abs(got - want) > 1e-12 * max(1.0, want)):
            fail("sensitivity row %s axis %d: change %s, from the values %s" % (row["name"], axis, got, want))
    conv = all(c is not None and c < sv["tolerance"] for c in row["change"])
    if row["converged"] != conv:
        fail("sensitivity row %s: converged %s, changes %s" % (row["name"], row["converged"], row["change"]))
# The wall under the run's own loads: the same rock path rerun (its run column is the design's
# own concrete checks, bit for bit: the run is deterministic), and the changes from its values.
w = sv.get("wall_replay")
if not w or w["status"] != "ok":
    fail("design.sensitivity.wall_replay: %s" % w)
for wc in w["checks"]:
    chk = next(k for k in des["checks"] if k["name"] == wc["name"])
    if wc["run"] != chk["utilization"]:
        fail("wall replay %s: run %r, the design's %r (another rock path)" % (wc["name"], wc["run"], chk["utilization"]))
    for axis, (ref, now) in enumerate(((wc["run"], wc["dt_half"]), (wc["dt_half"], wc["h_half"]))):
        want = 0.0 if ref == now else abs(now - ref) / abs(ref)
        if abs(wc["change"][axis] - want) > 1e-12 * max(1.0, want):
            fail("wall replay %s axis %d: change %r, from the values %r" % (wc["name"], axis, wc["change"][axis], want))
with open(out + "/probes.csv") as f:
    rows = f.read().splitlines()
if not rows[0].startswith("probe,node,x_m,y_m,t_s,sigma_xx_Pa") or len(rows) < 40:
    fail("probes.csv: header %r, %d rows" % (rows[0], len(rows)))
if not any(r.startswith("critical_1,") for r in rows) or not any(r.startswith("bottom_right,") for r in rows):
    fail("probes.csv lacks the critical or bottom-right histories")
import os
pdf = out + "/report.pdf"
if expect_report:
    if not os.path.exists(pdf):
        fail("no report.pdf (this build has Qt)")
    text = subprocess.run(["pdftotext", pdf, "-"], capture_output=True, text=True).stdout
    for section in ("Verdict", "Basis of design", "Inputs", "Checks", "Sensitivity",
                    "Geometry, mesh and snapshots",
                    "Histories", "Energy ledger", "Validation appendix", "Provenance"):
        if section not in text:
            fail("report.pdf has no section '%s'" % section)
    for needle in ("ABNT NBR 11682", "Governing check", "UNCONFIRMED", des["governing"],
                   "Measured on this wall", "custom (analysis.transient.dt given): DT = 4e-06 s",
                   s["scene"]["sha256"], "beam_impact"):
        if needle not in text:
            fail("report.pdf does not mention '%s'" % needle)
    # One page per check: its heading, what governs it, its sensitivity and what would pass.
    for k, name in enumerate(names):
        heading = "Check %d of %d: %s" % (k + 1, len(names), name)
        if heading not in text:
            fail("report.pdf has no page '%s'" % heading)
    for needle in ("What governs it", "Its sensitivity", "What would pass"):
        if text.count(needle) != len(names):
            fail("report.pdf has '%s' %d times for %d checks" % (needle, text.count(needle), len(names)))
    # The figure pages are drawn: count non-white pixels of the snapshot and the history pages
    # (found by their headings: the text pages before them may run onto a second page).
    def page_of(heading):
        for page in range(1, 20):
            t = subprocess.run(["pdftotext", "-f", str(page), "-l", str(page), pdf, "-"],
                               capture_output=True, text=True)
            if t.returncode != 0:
                break
            if heading in t.stdout:
                return page
        fail("no page holds the heading '%s'" % heading)
    for page in (page_of("Geometry, mesh and snapshots"), page_of("Histories")):
        png = subprocess.run(["pdftoppm", "-r", "30", "-gray", "-f", str(page), "-l", str(page),
                              pdf], capture_output=True).stdout
        # PGM (P5): header of three tokens then width height maxval, then bytes.
        parts = png.split(b"\n", 3)
        w, hgt = (int(v) for v in parts[1].split())
        pixels = parts[3]
        dark = sum(1 for b in pixels if b < 200)
        if dark < 0.02 * w * hgt:
            fail("report page %d is nearly blank (%d dark pixels of %d)" % (page, dark, w * hgt))
elif os.path.exists(pdf):
    fail("report.pdf written by a build said to have no Qt")
if des["verdict"] == "fail":
    proc = subprocess.run(cmd + ["--fail-on-check", "--no-sensitivity"], capture_output=True, text=True)
    if proc.returncode != 3:
        fail("--fail-on-check on a failing verdict exited %d (want 3)" % proc.returncode)
print("check_coupled_run: OK: verdict %s (governing %s);" % (des["verdict"], des["governing"]), end=" ")
print(impulse_note)
print("check_coupled_run: OK: %d pinballs, n = %d, %d retained, %d passed, peak %.3g MPa, "
      "coupled energy error %.2e" % (c["pinballs"], c["substeps"], d["retained"], d["passed"],
                                     crit[0]["max_von_mises_Pa"] / 1e6, err))
