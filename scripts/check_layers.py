#!/usr/bin/env python3
"""Fails when an include runs back up the project's layers (docs/design.md, "Layers").

Every quoted #include "folder/..." of the project's own code (core, meshing, standards,
workflows, reports, app) is checked against the layer map below: a file may include its own
folder and the folders of lower layers, never a higher layer or a sibling of its own layer.
Inside core the same holds between its folders. Tests and benchmarks may include anything.
The CMake links are checked the same way: a target links only the targets of lower layers,
and no folder links into a target another folder defines.

Usage: check_layers.py [SOURCE_DIR]   (exit 0 clean, 1 with one line per offending include)
"""
import os
import re
import sys

# Each entry: a folder (the longest matching prefix of a path names it) and its layer. Folders
# of one layer are siblings: they may not include each other.
LAYERS = [
    # core: the engine's vocabulary first, then the scene, the files, the drivers, the records
    ("core/error.h", 0), ("core/parallel", 1), ("core/state_stream", 1),
    ("core/fem", 2), ("core/time", 2), ("core/modal", 2), ("core/contact", 2),
    ("core/dem", 3), ("core/stability", 3), ("core/coupling", 4),
    ("core/scene", 5),
    ("core/io", 6),
    ("core/sim", 7),
    ("core/results", 8),
    # above core
    ("meshing", 10), ("standards", 10),
    ("workflows", 11),
    ("reports", 12),
    ("app/cli", 13), ("app/gui", 13),
]

INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')


def folder_of(path):
    best = None
    for prefix, layer in LAYERS:
        if path.startswith(prefix):
            if best is None or len(prefix) > len(best[0]):
                best = (prefix, layer)
    return best


# The libraries and programs each folder's CMakeLists.txt defines, with the layer they sit on.
TARGETS = {"iw_core": ("core", 8), "iw_meshing": ("meshing", 10),
           "iw_standards": ("standards", 10), "iw_workflows": ("workflows", 11),
           "iw_reports": ("reports", 12), "impactwall": ("app/cli", 13),
           "iw_gui": ("app/gui", 13), "impactwall-gui": ("app/gui", 13)}
LINK = re.compile(r"target_link_libraries\(\s*([\w-]+)([^)]*)\)", re.S)


def check_cmake_links(root):
    """A target may link only targets of lower layers, and only its own folder may link it."""
    problems = []
    for folder in ("core", "meshing", "standards", "workflows", "reports", "app/cli", "app/gui"):
        path = os.path.join(root, folder, "CMakeLists.txt")
        if not os.path.exists(path):
            continue
        text = open(path, encoding="utf-8").read()
        for m in LINK.finditer(text):
            target, links = m.group(1), m.group(2).split()
            if target not in TARGETS:
                continue
            home, layer = TARGETS[target]
            if home != folder:
                problems.append(f"{folder}/CMakeLists.txt: links into {target}, which {home}/ "
                                f"defines")
            for lib in links:
                if lib in TARGETS and TARGETS[lib][0] != home and TARGETS[lib][1] >= layer:
                    problems.append(f"{folder}/CMakeLists.txt: {target} links {lib}, a layer "
                                    f"not below its own")
    return problems


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else
                           os.path.join(os.path.dirname(__file__), ".."))
    problems, files = [], 0
    for top in ("core", "meshing", "standards", "workflows", "reports", "app"):
        for dirpath, _, names in os.walk(os.path.join(root, top)):
            for name in sorted(names):
                if not name.endswith((".h", ".cpp")):
                    continue
                path = os.path.relpath(os.path.join(dirpath, name), root)
                own = folder_of(path)
                if own is None:
                    problems.append(f"{path}: not in the layer map (scripts/check_layers.py)")
                    continue
                files += 1
                with open(os.path.join(root, path), encoding="utf-8") as f:
                    for number, line in enumerate(f, 1):
                        m = INCLUDE.match(line)
                        if not m or "/" not in m.group(1):
                            continue
                        target = folder_of(m.group(1))
                        if target is None or target[0] == own[0]:
                            continue
                        if target[1] > own[1]:
                            problems.append(f"{path}:{number}: includes {m.group(1)}, a higher "
                                            f"layer ({own[0]} is {own[1]}, {target[0]} is "
                                            f"{target[1]})")
                        elif target[1] == own[1]:
                            problems.append(f"{path}:{number}: includes {m.group(1)}, a sibling "
                                            f"of its own layer ({own[0]} and {target[0]})")
    problems += check_cmake_links(root)
    for p in problems:
        print(p)
    print(f"check_layers: {files} files, {len(problems)} includes against the layers")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
