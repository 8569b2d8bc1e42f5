#!/usr/bin/python3
"""Checks an impactwall results file the way its users read it.

Opens RESULTS.h5 with h5py and checks every dataset documented in docs/results-format.md
(presence, shape, dtype, finite values, cross-references), then opens the XDMF beside it with
meshio (TimeSeriesReader when there are snapshots, meshio.read for a mesh-only file) and checks
the mesh and the point/cell data of every time step. A DEM-only file (0 nodes, 0 elements) has
no FE XDMF. When the file has discs, also checks /discs, /disc_time, /disc_snapshots and
/dem_energy, and reads RESULTS_discs.xdmf with meshio's TimeSeriesReader.

Run with the Debian python (/usr/bin/python3), which has python3-h5py and python3-meshio:

    check_results.py RESULTS.h5 [--expect-snapshots N] [--expect-probes a,b]
                     [--expect-sections s] [--expect-modes M]
                     [--expect-disc-snapshots N]

Exits 0 when everything holds, 1 with one line per failure otherwise, 2 on bad usage.
"""

import argparse
import math
import pathlib
import sys
from xml.etree import ElementTree

try:
    import h5py
    import meshio
    import numpy as np
except ImportError as error:  # the wrong python (e.g. a pyenv one) is the usual cause
    sys.exit(f"check_results: cannot import {error.name} with {sys.executable}; "
             "run with /usr/bin/python3 (python3-h5py, python3-meshio)")

SNAPSHOT_FIELDS = {  # name -> (columns or None for 1D, "node" | "element")
    "displacement": (2, "node"),
    "velocity": (2, "node"),
    "stress": (3, "element"),
    "stress_nodal": (3, "node"),
    "von_mises_nodal": (None, "node"),
}
PROBE_COLUMNS = ["t", "sigma_xx", "sigma_yy", "sigma_xy", "von_mises"]
SECTION_COLUMNS = ["t", "N", "V", "M"]
ENERGY_COLUMNS = ["t", "kinetic", "strain", "external_work", "damping_dissipated"]
DISC_FIELDS = {"id": (None, "i4"), "position": (2, "f8"), "velocity": (2, "f8"),
               "theta": (None, "f8"), "omega": (None, "f8"), "radius": (None, "f8"),
               "vertex": (None, "i4")}
META_STRINGS = ["program_version", "scene_sha256", "scene_path", "units", "plane", "created"]


class Checker:
    def __init__(self):
        self.failures = []

    def fail(self, message):
        self.failures.append(message)

    def expect(self, condition, message):
        if not condition:
            self.fail(message)
        return condition

    def dataset(self, f, path, shape, kind="f8"):
        """Dataset at path with shape (None entries match any length); returns it or None."""
        if path not in f:
            self.fail(f"{path}: missing")
            return None
        ds = f[path]
        if not isinstance(ds, h5py.Dataset):
            self.fail(f"{path}: not a dataset")
            return None
        if len(ds.shape) != len(shape) or any(
                want is not None and got != want for got, want in zip(ds.shape, shape)):
            self.fail(f"{path}: shape {ds.shape}, expected {tuple(shape)}")
            return None
        if ds.dtype != np.dtype(kind):
            self.fail(f"{path}: dtype {ds.dtype}, expected {np.dtype(kind)}")
            return None
        if kind == "f8" and ds.size > 0 and not np.all(np.isfinite(ds[()])):
            self.fail(f"{path}: non-finite values")
        return ds

    def series(self, f, group, columns):
        """Equal-length 1D float64 datasets group/column; returns their length or None."""
        lengths = set()
        for column in columns:
            ds = self.dataset(f, f"{group}/{column}", [None])
            if ds is not None:
                lengths.add(ds.shape[0])
                if f[group][column].chunks is None:
                    self.fail(f"{group}/{column}: not chunked (must be extendible)")
        if len(lengths) > 1:
            self.fail(f"{group}: columns have different lengths {sorted(lengths)}")
            return None
        return lengths.pop() if lengths else None


def names(text):
    return sorted(n for n in text.split(",") if n) if text is not None else None


def check_h5(c, f, args):
    """Checks the HDF5 side; returns (n_nodes, n_elements, nodes_per_element, times, nodes,
    connectivity) for the XDMF check, or None when the mesh itself is unusable."""
    # /meta
    if c.expect("meta" in f, "/meta: missing"):
        meta = f["meta"].attrs
        for key in META_STRINGS:
            if c.expect(key in meta, f"/meta: attribute {key} missing"):
                c.expect(isinstance(meta[key], str), f"/meta {key}: not a string")
        c.expect(meta.get("units") == "SI", f"/meta units: {meta.get('units')!r}, expected 'SI'")
        # A DEM-only run has no FE body and says plane = "none" (with an empty /mesh).
        fe_nodes = f["mesh/nodes"].shape[0] if "mesh/nodes" in f else 0
        allowed = ("stress", "strain") if fe_nodes > 0 else ("stress", "strain", "none")
        c.expect(meta.get("plane") in allowed,
                 f"/meta plane: {meta.get('plane')!r}, expected one of {allowed}")
        thickness = meta.get("thickness")
        c.expect(thickness is not None and math.isfinite(float(thickness)) and thickness > 0,
                 f"/meta thickness: {thickness!r}, expected a finite value > 0")
        if c.expect("scene_text" in f["meta"], "/meta/scene_text: missing"):
            c.expect(isinstance(f["meta/scene_text"].asstr()[()], str),
                     "/meta/scene_text: not a string")

    # /mesh
    nodes = c.dataset(f, "/mesh/nodes", [None, 2])
    elements = c.dataset(f, "/mesh/elements", [None, None], "i4")
    if nodes is None or elements is None:
        return None
    n, e, npe = nodes.shape[0], elements.shape[0], elements.shape[1]
    order = elements.attrs.get("order")
    c.expect((order, npe) in ((1, 3), (2, 6)),
             f"/mesh/elements: order attribute {order!r} with {npe} nodes per element")
    conn = elements[()]
    c.expect(conn.size == 0 or (conn.min() >= 0 and conn.max() < n),
             "/mesh/elements: node index out of range")
    for name, ds in f["mesh/node_sets"].items():
        ds = c.dataset(f, f"/mesh/node_sets/{name}", [None], "i4")
        if ds is not None and ds.size:
            c.expect(ds[()].min() >= 0 and ds[()].max() < n,
                     f"/mesh/node_sets/{name}: node index out of range")
    for name in f["mesh/edge_sets"]:
        ds = c.dataset(f, f"/mesh/edge_sets/{name}", [None, 2 if npe == 3 else 3], "i4")
        if ds is not None and ds.size:
            c.expect(ds[()].min() >= 0 and ds[()].max() < n,
                     f"/mesh/edge_sets/{name}: node index out of range")

    # /time and /snapshots
    time = c.dataset(f, "/time", [None])
    times = time[()] if time is not None else np.empty(0)
    c.expect(time is None or time.chunks is not None, "/time: not chunked (must be extendible)")
    c.expect(np.all(np.diff(times) >= 0), "/time: not non-decreasing")
    if args.expect_snapshots is not None:
        c.expect(len(times) == args.expect_snapshots,
                 f"/time: {len(times)} snapshots, expected {args.expect_snapshots}")
    if c.expect("snapshots" in f, "/snapshots: missing"):
        groups = sorted(f["snapshots"], key=lambda k: int(k) if k.isdigit() else -1)
        c.expect(groups == [str(k) for k in range(len(times))],
                 f"/snapshots: groups {groups}, expected {len(times)} groups named 0, 1, ... "
                 "(one per /time entry)")
    for k in range(len(times)):
        g = f"/snapshots/{k}"
        if g not in f:
            continue
        c.expect(f[g].attrs.get("time") == times[k],
                 f"{g}: attribute time {f[g].attrs.get('time')!r} != /time[{k}] {times[k]!r}")
        for field, (columns, centre) in SNAPSHOT_FIELDS.items():
            rows = n if centre == "node" else e
            c.dataset(f, f"{g}/{field}", [rows] if columns is None else [rows, columns])

    # /probes, /sections, /energy
    for group, columns, expected in (("probes", PROBE_COLUMNS, names(args.expect_probes)),
                                     ("sections", SECTION_COLUMNS, names(args.expect_sections))):
        if not c.expect(group in f, f"/{group}: missing"):
            continue
        present = sorted(f[group])
        if expected is not None:
            c.expect(present == expected, f"/{group}: {present}, expected {expected}")
        for name in present:
            c.series(f, f"/{group}/{name}", columns)
            if group == "probes":
                attrs = f[f"probes/{name}"].attrs
                for key in ("x", "y", "node"):
                    c.expect(key in attrs, f"/probes/{name}: attribute {key} missing")
    c.series(f, "/energy", ENERGY_COLUMNS)

    # /modes (absent when no modal analysis ran)
    if "modes" in f:
        freq = c.dataset(f, "/modes/frequencies_Hz", [None])
        m = freq.shape[0] if freq is not None else None
        c.dataset(f, "/modes/shapes", [m, n, 2])
    else:
        m = 0
    if args.expect_modes is not None:
        c.expect(m == args.expect_modes, f"/modes: {m} modes, expected {args.expect_modes}")

    check_interface_loads(c, f, n)
    return n, e, npe, times, nodes[()], conn


def check_interface_loads(c, f, n):
    """/interface_loads (only with output.interface_loads): ascending nodes of the mesh, rows of
    intervals that follow each other from 0, force R x P x 2, extendible."""
    if "interface_loads" not in f:
        return
    attrs = f["interface_loads"].attrs
    every, dt = attrs.get("every"), attrs.get("dt")
    c.expect(every is not None and int(every) >= 1, f"/interface_loads: every {every!r}")
    c.expect(dt is not None and math.isfinite(float(dt)) and dt > 0,
             f"/interface_loads: dt {dt!r}")
    nodes = c.dataset(f, "/interface_loads/nodes", [None], "i4")
    rows = c.series(f, "/interface_loads", ["t_start", "t_end"])
    if nodes is None or rows is None:
        return
    ids = nodes[()]
    c.expect(ids.size > 0 and np.all(np.diff(ids) > 0) and ids.min() >= 0 and ids.max() < n,
             "/interface_loads/nodes: not ascending node indices of the mesh")
    force = c.dataset(f, "/interface_loads/force", [rows, ids.size, 2])
    c.expect(force is None or force.chunks is not None,
             "/interface_loads/force: not chunked (must be extendible)")
    t0, t1 = f["interface_loads/t_start"][()], f["interface_loads/t_end"][()]
    if rows:
        c.expect(t0[0] == 0.0, f"/interface_loads/t_start[0] = {t0[0]!r}, expected 0")
        c.expect(np.all(t1 > t0), "/interface_loads: an interval with t_end <= t_start")
        c.expect(np.array_equal(t0[1:], t1[:-1]),
                 "/interface_loads: the intervals do not follow each other")


def check_cells(c, where, cells, e, npe, conn):
    cell_type = "triangle" if npe == 3 else "triangle6"
    if not c.expect(len(cells) == 1, f"{where}: {len(cells)} cell blocks, expected 1"):
        return
    block = cells[0]
    c.expect(block.type == cell_type, f"{where}: cell type {block.type}, expected {cell_type}")
    c.expect(len(block.data) == e, f"{where}: {len(block.data)} cells, expected {e}")
    c.expect(np.array_equal(block.data, conn), f"{where}: connectivity differs from /mesh")


def check_xdmf(c, xdmf, mesh_info):
    n, e, npe, times, nodes, conn = mesh_info
    if n == 0 and e == 0:
        # DEM-only file: no FE snapshots and no FE XDMF (it would describe nothing).
        c.expect(len(times) == 0, f"/time: {len(times)} FE snapshots in a file without mesh")
        c.expect(not xdmf.exists(), f"{xdmf}: present, but the file has no FE mesh")
        return
    if not c.expect(xdmf.exists(), f"{xdmf}: missing"):
        return
    # Which form: a Temporal collection (snapshots) or a single mesh grid (none yet).
    domain = ElementTree.parse(xdmf).getroot().find("Domain")
    temporal = domain is not None and any(
        g.get("GridType") == "Collection" and g.get("CollectionType") == "Temporal"
        for g in domain.findall("Grid"))
    if temporal != (len(times) > 0):
        c.fail(f"{xdmf}: {'a' if temporal else 'no'} temporal collection, but /time has "
               f"{len(times)} snapshots")
        return
    if len(times) == 0:
        # Mesh-only file: a single Uniform grid, the form meshio.read understands.
        mesh = meshio.read(xdmf)
        c.expect(mesh.points.shape == (n, 2), f"{xdmf}: points {mesh.points.shape}, "
                 f"expected {(n, 2)}")
        check_cells(c, str(xdmf), mesh.cells, e, npe, conn)
        return
    with meshio.xdmf.TimeSeriesReader(xdmf) as reader:
        points, cells = reader.read_points_cells()
        c.expect(points.shape == (n, 2), f"{xdmf}: points {points.shape}, expected {(n, 2)}")
        c.expect(points.shape != (n, 2) or np.array_equal(points, nodes),
                 f"{xdmf}: points differ from /mesh/nodes")
        check_cells(c, str(xdmf), cells, e, npe, conn)
        c.expect(reader.num_steps == len(times),
                 f"{xdmf}: {reader.num_steps} time steps, expected {len(times)} (/time)")
        for k in range(reader.num_steps):
            t, point_data, cell_data = reader.read_data(k)
            where = f"{xdmf} step {k}"
            c.expect(k >= len(times) or t == times[k], f"{where}: time {t} != /time {times[k]}")
            for name, shape in (("displacement", (n, 2)), ("velocity", (n, 2)),
                                ("von_mises_nodal", (n,)), ("stress_nodal", (n, 3))):
                if c.expect(name in point_data, f"{where}: point data {name} missing"):
                    got = np.asarray(point_data[name]).shape
                    c.expect(got == shape, f"{where}: point data {name} {got}, expected {shape}")
            if c.expect("stress" in cell_data, f"{where}: cell data stress missing"):
                got = [np.asarray(b).shape for b in cell_data["stress"]]
                c.expect(got == [(e, 3)], f"{where}: cell data stress {got}, expected {[(e, 3)]}")


def discs_xdmf_path(results):
    return results.with_name(results.stem + "_discs.xdmf")


def check_discs_h5(c, f, args):
    """Checks /discs, /disc_time, /disc_snapshots and /dem_energy; returns the list of
    per-snapshot dicts {time, id, position, velocity, omega, radius} for the XDMF check."""
    expected = args.expect_disc_snapshots
    if "dem_energy" in f:
        columns = list(f["dem_energy"])
        if c.expect("t" in columns, "/dem_energy/t: missing"):
            c.series(f, "/dem_energy", ["t"] + sorted(n for n in columns if n != "t"))
    if "discs" not in f:
        for path in ("disc_time", "disc_snapshots"):
            c.expect(path not in f, f"/{path}: present without /discs")
        c.expect(expected in (None, 0), f"/discs: missing, expected {expected} disc snapshots")
        return []

    initial = "/discs/initial"
    ids = c.dataset(f, f"{initial}/id", [None], "i4")
    n = ids.shape[0] if ids is not None else None
    radius = c.dataset(f, f"{initial}/radius", [n])
    material = c.dataset(f, f"{initial}/material", [n], "i4")
    thickness = f[initial].attrs.get("thickness") if initial in f else None
    c.expect(thickness is not None and math.isfinite(float(thickness)) and thickness > 0,
             f"{initial} thickness: {thickness!r}, expected a finite value > 0")
    materials = []
    if c.expect("discs/materials" in f, "/discs/materials: missing"):
        ds = f["discs/materials"]
        c.expect(ds.ndim == 1 and h5py.check_string_dtype(ds.dtype) is not None,
                 f"/discs/materials: {ds.shape} {ds.dtype}, expected a 1D string dataset")
        materials = list(ds.asstr()[()])
    initial_ids = set()
    if ids is not None:
        values = ids[()]
        initial_ids = set(values.tolist())
        c.expect(len(initial_ids) == len(values), f"{initial}/id: repeated ids")
    if radius is not None:
        c.expect(radius.size == 0 or np.all(radius[()] > 0), f"{initial}/radius: not all > 0")
    if material is not None and material.size:
        c.expect(material[()].min() >= 0 and material[()].max() < len(materials),
                 f"{initial}/material: index outside /discs/materials ({len(materials)})")

    time = c.dataset(f, "/disc_time", [None])
    times = time[()] if time is not None else np.empty(0)
    c.expect(time is None or time.chunks is not None,
             "/disc_time: not chunked (must be extendible)")
    c.expect(np.all(np.diff(times) >= 0), "/disc_time: not non-decreasing")
    if expected is not None:
        c.expect(len(times) == expected,
                 f"/disc_time: {len(times)} disc snapshots, expected {expected}")
    if not c.expect("disc_snapshots" in f, "/disc_snapshots: missing"):
        return []
    groups = sorted(f["disc_snapshots"], key=lambda k: int(k) if k.isdigit() else -1)
    c.expect(groups == [str(k) for k in range(len(times))],
             f"/disc_snapshots: groups {groups}, expected {len(times)} groups named 0, 1, ... "
             "(one per /disc_time entry)")
    steps = []
    for k in range(len(times)):
        g = f"/disc_snapshots/{k}"
        if g not in f:
            steps.append(None)
            continue
        c.expect(f[g].attrs.get("time") == times[k],
                 f"{g}: attribute time {f[g].attrs.get('time')!r} != /disc_time[{k}] "
                 f"{times[k]!r}")
        m = f[f"{g}/id"].shape[0] if f"{g}/id" in f and f[f"{g}/id"].ndim == 1 else None
        step = {"time": times[k]}
        for field, (columns, kind) in DISC_FIELDS.items():
            ds = c.dataset(f, f"{g}/{field}", [m] if columns is None else [m, columns], kind)
            step[field] = ds[()] if ds is not None else None
        if step["id"] is not None:
            present = step["id"].tolist()
            c.expect(len(set(present)) == len(present), f"{g}/id: repeated ids")
            c.expect(set(present) <= initial_ids, f"{g}/id: ids not in {initial}/id")
        if step["vertex"] is not None and m is not None:
            c.expect(np.array_equal(step["vertex"], np.arange(m)), f"{g}/vertex: not 0..m-1")
        if step["radius"] is not None:
            c.expect(step["radius"].size == 0 or np.all(step["radius"] > 0),
                     f"{g}/radius: not all > 0")
        steps.append(step)
    return steps


def check_discs_xdmf(c, xdmf, steps):
    if not steps:
        c.expect(not xdmf.exists(), f"{xdmf}: present, but there is no disc snapshot")
        return
    if not c.expect(xdmf.exists(), f"{xdmf}: missing"):
        return
    if any(step is None or any(v is None for v in step.values()) for step in steps):
        return  # already reported on the HDF5 side
    # Point counts per step, as the XML states them (meshio reads the points of step 0 only).
    domain = ElementTree.parse(xdmf).getroot().find("Domain")
    collections = [g for g in domain.findall("Grid") if g.get("CollectionType") == "Temporal"]
    if not c.expect(len(collections) == 1, f"{xdmf}: {len(collections)} temporal collections"):
        return
    for k, grid in enumerate(collections[0].findall("Grid")):
        topology = grid.find("Topology")
        if k >= len(steps) or topology is None:
            continue
        m = len(steps[k]["id"])
        c.expect(topology.get("TopologyType") == "Polyvertex",
                 f"{xdmf} step {k}: topology {topology.get('TopologyType')}, expected Polyvertex")
        c.expect(topology.get("NumberOfElements") == str(m),
                 f"{xdmf} step {k}: NumberOfElements {topology.get('NumberOfElements')}, "
                 f"expected {m}")
    with meshio.xdmf.TimeSeriesReader(xdmf) as reader:
        points, cells = reader.read_points_cells()
        m0 = len(steps[0]["id"])
        c.expect(points.shape == (m0, 2) and np.array_equal(points, steps[0]["position"]),
                 f"{xdmf}: points {points.shape} differ from /disc_snapshots/0/position")
        c.expect(len(cells) == 1 and cells[0].type == "vertex" and len(cells[0].data) == m0,
                 f"{xdmf}: cells {cells}, expected one vertex block of {m0}")
        c.expect(reader.num_steps == len(steps),
                 f"{xdmf}: {reader.num_steps} time steps, expected {len(steps)} (/disc_time)")
        for k in range(min(reader.num_steps, len(steps))):
            t, point_data, _ = reader.read_data(k)
            step = steps[k]
            where = f"{xdmf} step {k}"
            c.expect(t == step["time"], f"{where}: time {t} != /disc_time {step['time']}")
            for name in ("radius", "velocity", "omega", "id", "position"):
                if c.expect(name in point_data, f"{where}: point data {name} missing"):
                    got = np.asarray(point_data[name])
                    c.expect(got.shape == step[name].shape and np.array_equal(got, step[name]),
                             f"{where}: point data {name} {got.shape} differs from "
                             f"/disc_snapshots/{k}/{name} {step[name].shape}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("results", type=pathlib.Path, help="RESULTS.h5")
    parser.add_argument("--expect-snapshots", type=int, metavar="N")
    parser.add_argument("--expect-probes", metavar="a,b", help="exact probe names ('' = none)")
    parser.add_argument("--expect-sections", metavar="s", help="exact section names ('' = none)")
    parser.add_argument("--expect-modes", type=int, metavar="M", help="0 = no /modes")
    parser.add_argument("--expect-disc-snapshots", type=int, metavar="N",
                        help="0 = no disc snapshots (or no discs at all)")
    args = parser.parse_args()

    c = Checker()
    try:
        with h5py.File(args.results, "r") as f:
            mesh_info = check_h5(c, f, args)
            disc_steps = check_discs_h5(c, f, args)
        if mesh_info is not None:
            check_xdmf(c, args.results.with_suffix(".xdmf"), mesh_info)
        check_discs_xdmf(c, discs_xdmf_path(args.results), disc_steps)
    # An unreadable file is a failure to report, not a traceback; meshio.read even calls
    # sys.exit(1) when it cannot read a file, hence SystemExit.
    except (Exception, SystemExit) as error:
        c.fail(f"{type(error).__name__}: {error}")

    if c.failures:
        for failure in c.failures:
            print(f"check_results: FAIL: {args.results}: {failure}", file=sys.stderr)
        return 1
    print(f"check_results: OK: {args.results}: {mesh_info[0]} nodes, {mesh_info[1]} elements, "
          f"{len(mesh_info[3])} snapshots, {len(disc_steps)} disc snapshots (h5py {h5py.__version__}, meshio {meshio.__version__})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
