#!/usr/bin/python3
"""Every file path that the README, docs/ and `--help` name exists.

  check_paths.py SOURCE_DIR IBVS

Checks Markdown links (relative to the file that holds them, with their
#anchor against the target's headings) and every repository path written in
the text (configs/..., share/..., docs/..., tests/..., lib/..., app/...,
bench/...), relative to the source tree. Words with placeholders (NAME, DIR,
<case>, *) are patterns, not paths, and are skipped. Then checks that it can
fail, on a text naming a file that does not exist.
"""
import pathlib
import re
import subprocess
import sys

ROOTS = ("configs", "share", "docs", "tests", "lib", "app", "bench", ".ci")
PATH = re.compile(r"(?<![\w./~$-])((?:%s)/[\w./+*{}<>,-]*[\w/*}>])" % "|".join(re.escape(r) for r in ROOTS))
LINK = re.compile(r"\]\(([^)\s]+)\)")
PLACEHOLDER = re.compile(r"[*<>{}]|\b[A-Z]{1,}[A-Z_0-9]*\b|\.\.\.")
# Where `cmake --install` puts share/: a path under the prefix, not in the tree.
INSTALLED = ("share/ibvs", "share/man", "share/bash-completion")


def slug(heading):
    s = heading.strip().lower()
    s = re.sub(r"[^\w\- ]", "", s)
    return s.replace(" ", "-")


def anchors(md):
    out, fence = set(), False
    for line in md.read_text().splitlines():
        if line.startswith("```"):
            fence = not fence
        elif not fence and line.startswith("#"):
            out.add(slug(line.lstrip("#")))
    return out


def problems_in(text, where, root, base):
    found = []
    for m in LINK.finditer(text):
        target = m[1]
        if re.match(r"[a-z]+:", target) or target.startswith("mailto"):
            continue
        file, _, anchor = target.partition("#")
        path = (base / file) if file else where_path(where)
        if file and not path.exists():
            found.append(f"{where}: link to {target}: no such file")
        elif anchor and path.suffix == ".md" and path.exists() and anchor not in anchors(path):
            found.append(f"{where}: link to {target}: no heading #{anchor} in {path.name}")
    for m in PATH.finditer(text):
        p = m[1].rstrip(".")
        if PLACEHOLDER.search(p) or p.startswith(INSTALLED):
            continue
        if not (root / p).exists():
            found.append(f"{where}: names {p}, which does not exist")
    return found


_where = {}


def where_path(where):
    return _where[where]


def main():
    root, ibvs = pathlib.Path(sys.argv[1]).resolve(), sys.argv[2]
    problems, checked = [], 0
    for md in [root / "README.md", *sorted((root / "docs").glob("*.md"))]:
        name = str(md.relative_to(root))
        _where[name] = md
        problems += problems_in(md.read_text(), name, root, md.parent)
        checked += 1
    helps = [[]]
    top = subprocess.run([ibvs, "--help"], capture_output=True, text=True).stdout
    sub = re.search(r"SUBCOMMANDS?:\n((?:  .*\n?)+)", top, re.I)
    names = re.findall(r"^  (\w[\w-]*)", sub[1], re.M) if sub else []
    if not names:
        problems.append("ibvs --help lists no subcommands")
    helps += [[n] for n in names]
    for h in helps:
        text = subprocess.run([ibvs, *h, "--help"], capture_output=True, text=True).stdout
        where = "ibvs " + " ".join(h + ["--help"])
        _where[where] = root / "README.md"
        problems += problems_in(text, where, root, root)
        checked += 1
    for p in problems:
        print(p)
    # The check can fail.
    missed = not problems_in("see docs/no-such-file.md and [x](docs/none.md)", "self-test", root, root)
    missed |= not problems_in("[x](README.md#no-such-heading)", "self-test", root, root)
    if missed:
        print("the check misses a path that does not exist")
    print(f"{checked} texts checked: {len(problems)} missing path(s)")
    sys.exit(1 if problems or missed else 0)


main()
