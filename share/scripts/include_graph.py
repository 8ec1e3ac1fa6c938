#!/usr/bin/python3
"""The include graph between ibvs's modules, and whether it has a cycle.

A module is a folder under lib/include/ibvs/ and lib/src/ (a header directly
in lib/include/ibvs/, such as types.hpp, is a module of its own, named by its
stem), plus app/. An edge A -> B counts the lines `#include "ibvs/B/..."` in
the files of A. Prints the edges with their counts and the layers (each module
includes only modules of lower layers), or the graph in Graphviz DOT. Exits 1
naming a cycle, with one include line per edge of it, when there is one.

  include_graph.py [ROOT] [--dot] [--split MODULE]...

ROOT defaults to the repository holding this script. --split MODULE counts
the subfolders of MODULE (experiment/planning, ...) as modules of their own,
so the layering inside a module is checked too. Standard library only.
"""
import argparse
import pathlib
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s*"ibvs/([^"]+)"')
SOURCES = (".hpp", ".cpp", ".h", ".cc")


def module_of(rel, split):
    """Module of a path relative to the folder that holds the modules ('a/b.hpp' -> 'a')."""
    parts = rel.split("/")
    if len(parts) == 1:
        return pathlib.PurePosixPath(parts[0]).stem
    if parts[0] in split and len(parts) > 2:
        return f"{parts[0]}/{parts[1]}"
    return parts[0]


def collect(root, split):
    """{(from, to): [(file, line), ...]} over the library and the app."""
    edges = {}
    nodes = set()
    trees = [(root / "lib" / "include" / "ibvs", None), (root / "lib" / "src", None), (root / "app", "app")]
    for base, fixed in trees:
        if not base.is_dir():
            continue
        for f in sorted(base.rglob("*")):
            if f.suffix not in SOURCES or not f.is_file():
                continue
            src = fixed or module_of(f.relative_to(base).as_posix(), split)
            nodes.add(src)
            for n, line in enumerate(f.read_text(errors="replace").splitlines(), 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                dst = module_of(m.group(1), split)
                nodes.add(dst)
                if dst != src:
                    edges.setdefault((src, dst), []).append((f.relative_to(root).as_posix(), n))
    return nodes, edges


def find_cycle(nodes, edges):
    """One cycle as a list of modules [a, b, ..., a], or None (iterative DFS)."""
    out = {n: sorted(b for (a, b) in edges if a == n) for n in nodes}
    state = {n: 0 for n in nodes}  # 0 unseen, 1 on the stack, 2 done
    for start in sorted(nodes):
        if state[start]:
            continue
        stack = [(start, iter(out[start]))]
        path = [start]
        state[start] = 1
        while stack:
            node, it = stack[-1]
            nxt = next(it, None)
            if nxt is None:
                state[node] = 2
                stack.pop()
                path.pop()
            elif state[nxt] == 1:
                return path[path.index(nxt):] + [nxt]
            elif state[nxt] == 0:
                state[nxt] = 1
                stack.append((nxt, iter(out[nxt])))
                path.append(nxt)
    return None


def layers(nodes, edges):
    """Layer of each module of an acyclic graph: 0 includes nothing, else 1 + the highest it includes."""
    out = {n: [b for (a, b) in edges if a == n] for n in nodes}
    level = {}

    def depth(n):
        if n not in level:
            level[n] = 1 + max((depth(m) for m in out[n]), default=-1)
        return level[n]

    for n in nodes:
        depth(n)
    return level


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("root", nargs="?", default=pathlib.Path(__file__).resolve().parents[2], type=pathlib.Path)
    p.add_argument("--dot", action="store_true", help="print the graph in Graphviz DOT")
    p.add_argument("--split", action="append", default=[], metavar="MODULE",
                   help="count the subfolders of MODULE as modules")
    a = p.parse_args(argv)
    if not (a.root / "lib").is_dir():
        print(f"include_graph.py: expected a source tree with lib/ at {a.root}", file=sys.stderr)
        return 2
    nodes, edges = collect(a.root, set(a.split))
    cycle = find_cycle(nodes, edges)

    if a.dot:
        print("digraph ibvs_modules {\n  rankdir=BT;\n  node [shape=box];")
        for (s, d), where in sorted(edges.items()):
            print(f'  "{s}" -> "{d}" [label="{len(where)}"];')
        print("}")
    else:
        print(f"{len(nodes)} modules, {len(edges)} edges (A -> B: includes of ibvs/B/ in A)")
        for (s, d), where in sorted(edges.items()):
            print(f"  {s} -> {d}  {len(where)}")
        if not cycle:
            level = layers(nodes, edges)
            print("layers (each module includes only modules of lower layers):")
            for k in range(max(level.values(), default=-1) + 1):
                print(f"  {k}: {' '.join(sorted(n for n in nodes if level[n] == k))}")

    if cycle:
        print(f"include_graph.py: cycle {' -> '.join(cycle)}", file=sys.stderr)
        for s, d in zip(cycle, cycle[1:]):
            f, n = edges[(s, d)][0]
            more = len(edges[(s, d)]) - 1
            print(f"  {s} -> {d}: {f}:{n}" + (f" (and {more} more)" if more else ""), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
