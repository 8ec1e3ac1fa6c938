#!/usr/bin/python3
"""The man page ibvs(1) says what --help says: every subcommand that `ibvs
--help` lists has its section, and every option that `ibvs SUB --help` lists
is in that section; groff reads it without a warning.

  check_man.py IBVS
"""
import re
import shutil
import subprocess
import sys

ibvs = sys.argv[1]
page = subprocess.run([ibvs, "man"], check=True, capture_output=True, text=True).stdout
problems = []
if not page.startswith(".TH IBVS 1"):
    problems.append("the page does not start with .TH IBVS 1")
top = subprocess.run([ibvs, "--help"], capture_output=True, text=True).stdout
listed = re.search(r"Subcommands:\n((?:  .*\n?)+)", top)
subs = re.findall(r"^  (\w[\w-]*)", listed[1], re.M) if listed else []
if len(subs) < 5:
    problems.append(f"ibvs --help lists {len(subs)} subcommands")
sections = dict(re.findall(r'^\.SS "ibvs ([\w-]+)"\n(.*?)(?=^\.SS |^\.SH |\Z)', page, re.M | re.S))
for sub in subs:
    if sub not in sections:
        problems.append(f"ibvs {sub}: no section in the man page")
        continue
    help_text = subprocess.run([ibvs, sub, "--help"], capture_output=True, text=True).stdout
    for opt in sorted(set(re.findall(r"(?<![\w-])--([a-z][\w-]*)", help_text.split("Options:")[-1].split("\n\n")[0]))):
        if "\\-\\-" + opt.replace("-", "\\-") not in sections[sub]:
            problems.append(f"ibvs {sub}: --{opt} is in --help but not in the man page")
if "man" in sections:
    problems.append("the hidden subcommand man has a section")
if shutil.which("groff"):
    r = subprocess.run(["groff", "-man", "-Tutf8", "-ww", "-z"], input=page, capture_output=True, text=True)
    if r.returncode or r.stderr.strip():
        problems.append("groff: " + r.stderr.strip()[:500])
for p in problems:
    print(p)
print(f"man page: {len(sections)} sections for {len(subs)} subcommands, {len(problems)} problem(s)")
sys.exit(1 if problems else 0)
