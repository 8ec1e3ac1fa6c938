#!/usr/bin/python3
"""`cmake --install` gives a working tool: the binary, its man page, the
shipped configs, the plot scripts and the schema, and the installed binary
runs a shipped config from there (so does the Python module, when built).

  check_install.py BUILD_DIR
"""
import pathlib
import subprocess
import sys
import tempfile

build = sys.argv[1]
with tempfile.TemporaryDirectory() as tmp:
    prefix = pathlib.Path(tmp) / "prefix"
    subprocess.run(["cmake", "--install", build, "--prefix", str(prefix)], check=True, capture_output=True)
    want = ["bin/ibvs", "share/man/man1/ibvs.1", "share/ibvs/configs/visp-tutorial.json",
            "share/ibvs/schema/config.schema.json", "share/ibvs/plot/mc_hist.gp",
            "share/bash-completion/completions/ibvs"]
    missing = [w for w in want if not (prefix / w).exists()]
    for m in missing:
        print(f"not installed: {m}")
    out = pathlib.Path(tmp) / "run"
    r = subprocess.run([str(prefix / "bin/ibvs"), "run", str(prefix / "share/ibvs/configs/visp-tutorial.json"),
                        "--out", str(out), "-q"], capture_output=True, text=True)
    if r.returncode != 0 or not (out / "trace.csv").exists():
        print(f"the installed ibvs run failed ({r.returncode}): {r.stdout}{r.stderr}")
        missing.append("run")
    # The Python module, when the build has it: under lib/python3.X/dist-packages, importable from there.
    if "IBVS_BUILD_PYTHON:BOOL=ON" in (pathlib.Path(build) / "CMakeCache.txt").read_text():
        want.append("ibvs")
        pkg = sorted(prefix.glob("lib/python3*/dist-packages/ibvs/_ibvs*.so"))
        r = subprocess.run([sys.executable, "-c", "import ibvs, sys; print(ibvs.run(sys.argv[1]).status)",
                            str(prefix / "share/ibvs/configs/visp-tutorial.json")], capture_output=True, text=True,
                           cwd=tmp, env={"PYTHONPATH": str(pkg[0].parent.parent) if pkg else ""})
        if not pkg or r.returncode != 0 or r.stdout.strip() != "converged":
            print(f"the installed Python module is missing or failed: {pkg} {r.stdout}{r.stderr}")
            missing.append("python")
    print(f"{len(want)} installed files checked, {len(missing)} problem(s)")
    sys.exit(1 if missing else 0)
