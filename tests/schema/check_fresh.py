#!/usr/bin/python3
"""A generated file in the tree equals what the program generates now.

  check_fresh.py FILE -- COMMAND...

Fails with a diff and the command that regenerates FILE when they differ (a key
table changed without regenerating), and checks on a changed copy that it can fail.
"""
import difflib
import pathlib
import subprocess
import sys
import tempfile


def compare(path, generated):
    committed = pathlib.Path(path).read_text()
    if committed == generated:
        return []
    return list(difflib.unified_diff(committed.splitlines(), generated.splitlines(), path, "generated", lineterm="", n=1))


def main():
    sep = sys.argv.index("--")
    path, command = sys.argv[1], sys.argv[sep + 1:]
    generated = subprocess.run(command, check=True, capture_output=True, text=True).stdout
    diff = compare(path, generated)
    if diff:
        print("\n".join(diff[:60]))
        print(f"{path} is stale: regenerate it with\n  {' '.join(command)} > {path}")
        sys.exit(1)
    # The check can fail: a copy with one line changed is reported.
    with tempfile.NamedTemporaryFile("w", suffix=pathlib.Path(path).suffix, delete=False) as f:
        lines = generated.splitlines(keepends=True)
        lines[len(lines) // 2] = "changed by hand\n"
        f.write("".join(lines))
    if not compare(f.name, generated):
        print("the freshness check misses an edited copy")
        sys.exit(1)
    pathlib.Path(f.name).unlink()
    print(f"{path}: fresh ({len(generated.splitlines())} lines)")


main()
