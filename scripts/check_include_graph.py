#!/usr/bin/env python3
"""Checks that the areas of lib/ include each other without a cycle.

Every lib/<area>/ is an area; an edge A -> B is a file of A that includes "curesim/B/...". The
graph must be a DAG (the build enforces the same through per-area include paths: see
lib/CMakeLists.txt). Prints the areas bottom to top, with what each includes, and exits 1 naming
the cycle and the files that make it when there is one.

Usage: scripts/check_include_graph.py [LIB_DIR]
"""
import pathlib
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]curesim/([A-Za-z0-9_]+)/', re.MULTILINE)


def include_graph(lib):
    areas = sorted(p.name for p in lib.iterdir() if p.is_dir())
    edges = {a: {} for a in areas}  # area -> {included area: [files]}
    for area in areas:
        for path in sorted((lib / area).rglob("*")):
            if path.suffix not in (".hpp", ".cpp", ".in"):
                continue
            for target in INCLUDE.findall(path.read_text(encoding="utf-8")):
                if target != area and target in edges:
                    edges[area].setdefault(target, []).append(str(path.relative_to(lib)))
    return areas, edges


def find_cycle(areas, edges):
    state = {a: 0 for a in areas}  # 0 new, 1 on the stack, 2 done
    stack = []

    def visit(a):
        state[a] = 1
        stack.append(a)
        for b in sorted(edges[a]):
            if state[b] == 1:
                return stack[stack.index(b):] + [b]
            if state[b] == 0:
                found = visit(b)
                if found:
                    return found
        stack.pop()
        state[a] = 2
        return None

    for a in areas:
        if state[a] == 0:
            found = visit(a)
            if found:
                return found
    return None


def layers(areas, edges):
    depth = {}

    def d(a):
        if a not in depth:
            depth[a] = 1 + max((d(b) for b in edges[a]), default=-1)
        return depth[a]

    return sorted(areas, key=lambda a: (d(a), a)), depth


def main():
    lib = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else
                       pathlib.Path(__file__).resolve().parent.parent / "lib")
    areas, edges = include_graph(lib)
    cycle = find_cycle(areas, edges)
    if cycle:
        print("include cycle between areas: " + " -> ".join(cycle), file=sys.stderr)
        for a, b in zip(cycle, cycle[1:]):
            print(f"  {a} -> {b}: " + ", ".join(edges[a][b]), file=sys.stderr)
        return 1
    order, depth = layers(areas, edges)
    for a in order:
        below = ", ".join(sorted(edges[a])) or "-"
        print(f"layer {depth[a]}: {a:<11} includes {below}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
