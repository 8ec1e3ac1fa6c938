#!/usr/bin/python3
"""share/scripts/include_graph.py finds a cycle when there is one and only then:
it is run on small temporary trees whose graphs are known by construction.

  check_include_graph.py SCRIPT
"""
import atexit
import pathlib
import shutil
import subprocess
import sys
import tempfile

script = sys.argv[1]
problems = []


def tree(files):
    """A temporary source tree holding {relative path: text}."""
    root = pathlib.Path(tempfile.mkdtemp(prefix="include_graph_"))
    atexit.register(shutil.rmtree, root, True)
    for rel, text in files.items():
        f = root / rel
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_text(text)
    return root


def run(root, *args):
    return subprocess.run([sys.executable, script, str(root), *args], capture_output=True, text=True)


def expect(cond, what, r):
    if not cond:
        problems.append(f"{what}\n  exit {r.returncode}\n  stdout: {r.stdout}\n  stderr: {r.stderr}")


# a -> b -> c -> a through a header, a source file and the app: a cycle of three.
cyclic = tree({
    "lib/include/ibvs/a/x.hpp": '#include "ibvs/b/y.hpp"\n',
    "lib/src/b/y.cpp": '#include "ibvs/b/y.hpp"\n#include "ibvs/c/z.hpp"\n',
    "lib/include/ibvs/b/y.hpp": "",
    "lib/include/ibvs/c/z.hpp": '#include "ibvs/types.hpp"\n  #  include "ibvs/a/x.hpp"\n',
    "lib/include/ibvs/types.hpp": "",
    "app/main.cpp": '#include "ibvs/a/x.hpp"\n',
})
r = run(cyclic)
expect(r.returncode == 1, "a tree with the cycle a -> b -> c -> a must exit 1", r)
expect("cycle a -> b -> c -> a" in r.stderr, "the message must name the cycle a -> b -> c -> a", r)
expect("lib/include/ibvs/c/z.hpp:2" in r.stderr, "the message must name the include line closing it", r)
r = run(cyclic, "--dot")
expect(r.returncode == 1 and r.stdout.startswith("digraph"), "--dot prints the graph and still fails on a cycle", r)

# The same tree with c no longer including a: acyclic, 5 edges, counts as written.
acyclic = tree({
    "lib/include/ibvs/a/x.hpp": '#include "ibvs/b/y.hpp"\n#include "ibvs/b/y.hpp"\n',
    "lib/src/b/y.cpp": '#include "ibvs/b/y.hpp"\n#include "ibvs/c/z.hpp"\n',
    "lib/include/ibvs/b/y.hpp": "",
    "lib/include/ibvs/c/z.hpp": '#include "ibvs/types.hpp"\n// #include "ibvs/a/x.hpp"\n',
    "lib/include/ibvs/types.hpp": "",
    "app/main.cpp": '#include "ibvs/a/x.hpp"\n#include "local.hpp"\n',
})
r = run(acyclic)
expect(r.returncode == 0, "an acyclic tree must exit 0", r)
for edge in ["app -> a  1", "a -> b  2", "b -> c  1", "c -> types  1"]:
    expect(f"  {edge}\n" in r.stdout, f"expected the edge line '{edge}'", r)
expect("5 modules, 4 edges" in r.stdout, "expected 5 modules and 4 edges (the self-include and the comment do not count)", r)
expect("  0: types\n  1: c\n  2: b\n  3: a\n  4: app\n" in r.stdout, "expected the layers types < c < b < a < app", r)

# Inside one module: m/p -> m/q -> m/p is invisible as m, a cycle with --split m.
inner = tree({
    "lib/include/ibvs/m/p/u.hpp": '#include "ibvs/m/q/v.hpp"\n',
    "lib/src/m/q/v.cpp": '#include "ibvs/m/p/u.hpp"\n',
    "lib/include/ibvs/m/q/v.hpp": "",
})
r = run(inner)
expect(r.returncode == 0, "a cycle inside one module is not a cycle between modules", r)
r = run(inner, "--split", "m")
expect(r.returncode == 1 and "cycle m/p -> m/q -> m/p" in r.stderr, "--split m must find m/p -> m/q -> m/p", r)

if problems:
    print("\n".join(problems))
    sys.exit(1)
print("include_graph.py: every check passed")
