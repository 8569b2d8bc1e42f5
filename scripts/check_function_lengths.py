#!/usr/bin/env python3
"""Lists the production functions longer than a limit, and fails on new ones.

A function is a definition that starts at column 0 of a .cpp file under core, meshing,
standards, workflows, reports or app, from its first line to its closing brace. Those longer
than LIMIT lines must be in scripts/function_lengths_allowed.txt (path, length, first line),
the ones still to be split (docs/design.md, "Layers"), and may not grow past the length listed
there. So the list only shrinks: split a function and remove its line.

Usage: check_function_lengths.py [SOURCE_DIR] [--list]   (exit 0 clean, 1 with one line per
function too long; --list prints every function above the limit as the allowed file writes it)
"""
import os
import sys

LIMIT = 100
FOLDERS = ("core", "meshing", "standards", "workflows", "reports", "app")
NOT_FUNCTIONS = ("namespace", "}", "#", "//", "struct", "class", "enum", "using", "template",
                 "static_assert", "constexpr", "extern")


def functions(root):
    for top in FOLDERS:
        for dirpath, _, names in sorted(os.walk(os.path.join(root, top))):
            for name in sorted(names):
                if not name.endswith(".cpp"):
                    continue
                path = os.path.relpath(os.path.join(dirpath, name), root)
                lines = open(os.path.join(root, path), encoding="utf-8").read().split("\n")
                i = 0
                while i < len(lines):
                    line = lines[i]
                    if line and not line[0].isspace() and not line.startswith(NOT_FUNCTIONS) \
                            and "(" in line:
                        j = i
                        while j < len(lines) and "{" not in lines[j] and \
                                not lines[j].rstrip().endswith(";"):
                            j += 1
                        if j < len(lines) and "{" in lines[j]:
                            depth, k = 0, j
                            while k < len(lines):
                                depth += lines[k].count("{") - lines[k].count("}")
                                if depth <= 0:
                                    break
                                k += 1
                            yield path, k - i + 1, line.strip()
                            i = k
                    i += 1


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    root = os.path.abspath(args[0] if args else os.path.join(os.path.dirname(__file__), ".."))
    long_ones = [(p, n, first) for p, n, first in functions(root) if n > LIMIT]
    if "--list" in sys.argv:
        for p, n, first in sorted(long_ones, key=lambda x: -x[1]):
            print(f"{p}\t{n}\t{first}")
        return 0
    allowed = {}
    listed = os.path.join(root, "scripts", "function_lengths_allowed.txt")
    for row in open(listed, encoding="utf-8"):
        if row.strip() and not row.startswith("#"):
            p, n, first = row.rstrip("\n").split("\t", 2)
            allowed[(p, first)] = int(n)
    problems = []
    for p, n, first in long_ones:
        if (p, first) not in allowed:
            problems.append(f"{p}: {n} lines, over {LIMIT}: {first}")
        elif n > allowed[(p, first)]:
            problems.append(f"{p}: {n} lines, grown past the {allowed[(p, first)]} allowed: "
                            f"{first}")
    for q in problems:
        print(q)
    print(f"check_function_lengths: {len(long_ones)} functions over {LIMIT} lines, "
          f"{len(allowed)} allowed until split, {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
