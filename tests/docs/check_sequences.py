#!/usr/bin/env python3
"""Runs the command sequences the docs show, one after the other, as a new
user would paste them, and expects none to be refused.

usage: check_sequences.py REPO IBVS

Every ```sh block of README.md's tour, then of the pages in PAGES, in order,
in one scratch folder holding a copy of configs/ and share/: each command
line (a trailing backslash joins the next) runs in bash with IBVS first on
the PATH as `ibvs`. Lines that cannot run as written are skipped, and the
skip is printed: placeholders in capitals (CONFIG, DIR, K/N), `--watch` (it
needs a terminal and plays in real time), and lines that are not commands of
ibvs or of its plot scripts. A block right after the line
`<!-- sequence: not run -->` is a recipe for another machine (a cluster) and
is skipped whole. Exit 0 when every command exits 0; otherwise the first
failure with its output.
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

PAGES = ["docs/usage.md", "docs/monte-carlo.md", "docs/plotting.md", "docs/results.md"]
PLACEHOLDER = re.compile(r"\b(?:[A-Z][A-Z_]{2,}|K/N|[A-Z])\b")


def sh_blocks(text, heading=None):
    """The ```sh blocks of a Markdown text (under `heading` only, when given)."""
    if heading is not None:
        at = text.find(heading)
        if at < 0:
            raise SystemExit(f"check_sequences: heading {heading!r} not found")
        rest = text[at + len(heading):]
        nxt = re.search(r"^## ", rest, re.M)
        text = rest[: nxt.start()] if nxt else rest
    blocks = re.findall(r"(<!-- sequence: not run -->\n)?^```sh\n(.*?)^```", text, re.M | re.S)
    return [body for marker, body in blocks if not marker]


def commands(block):
    pending = ""
    for raw in block.splitlines():
        line = raw.split("  #", 1)[0].strip()
        if line.startswith("#") or (not line and not pending):
            continue
        if line.endswith("\\"):
            pending += line[:-1] + " "
            continue
        yield pending + line
        pending = ""


def why_skip(line):
    words = line.split()
    runs = words[0] == "ibvs" or words[0] in ("gnuplot", "/usr/bin/python3", "python3")
    if not runs:
        return "not a command of ibvs or its plot scripts"
    if "--watch" in line:
        return "--watch needs a terminal"
    if PLACEHOLDER.search(line.replace("--set", "").split(" | ")[0]):
        return "a placeholder"
    return None


def main():
    repo, ibvs = sys.argv[1], os.path.abspath(sys.argv[2])
    sources = [("README.md", sh_blocks(open(os.path.join(repo, "README.md")).read(), "## A five-minute tour"))]
    for page in PAGES:
        sources.append((page, sh_blocks(open(os.path.join(repo, page)).read())))
    work = tempfile.mkdtemp(prefix="ibvs-sequences-")
    try:
        shutil.copytree(os.path.join(repo, "configs"), os.path.join(work, "configs"))
        shutil.copytree(os.path.join(repo, "share"), os.path.join(work, "share"))
        bindir = os.path.join(work, ".bin")
        os.makedirs(bindir)
        os.symlink(ibvs, os.path.join(bindir, "ibvs"))
        env = dict(os.environ, OMP_NUM_THREADS="2", PATH=bindir + os.pathsep + os.environ.get("PATH", ""))
        ran = 0
        for page, blocks in sources:
            for block in blocks:
                for line in commands(block):
                    reason = why_skip(line)
                    if reason:
                        print(f"skip ({reason}): {line}")
                        continue
                    cmd = re.sub(r"\|\s*(less|more)\s*$", "", line)  # no pager: the output is read here
                    t0 = time.time()
                    p = subprocess.run(["bash", "-c", "set -o pipefail; " + cmd], cwd=work, stdin=subprocess.DEVNULL,
                                       capture_output=True, text=True, timeout=600, env=env)
                    print(f"{p.returncode}  {time.time() - t0:6.2f} s  {page}: {line}")
                    ran += 1
                    if p.returncode != 0:
                        print(p.stdout[-3000:])
                        print(p.stderr[-3000:])
                        print(f"check_sequences: {page}: `{line}` exited {p.returncode} after the commands before it")
                        return 1
        if ran < 10:
            print(f"check_sequences: only {ran} commands ran; the docs' blocks were not found")
            return 1
        print(f"check_sequences: {ran} commands of the docs ran one after the other, none refused")
        return 0
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
