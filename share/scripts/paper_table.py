#!/usr/bin/python3
"""Seeds sweep of the paper experiment: runs `ibvs run CONFIG --set
seed=S` for every config and seed, and prints, per config, the mean absolute
depth error (%, mean over points and seeds) at given iterations, the final
status counts and the steady feature error.

  share/scripts/paper_table.py IBVS [CONFIG...] [--seeds 20] [--set K=V]... [--out DIR] [--jobs 2]

CONFIG defaults to every configs/paper/*.json. Only the Python standard
library and numpy (Debian's python3-numpy) are used.
"""
import argparse
import csv
import json
import math
import os
import pathlib
import re
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

import numpy as np

HERE = pathlib.Path(__file__).resolve().parents[2]
ITERS = [10, 25, 50, 100]


def strip_comments(text):
    # The configs may carry // and /* */ comments (the program accepts them).
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    return re.sub(r"(^|[^:\"])//[^\n]*", r"\1", text)


def rotation(tu):
    t = np.linalg.norm(tu)
    if t < 1e-12:
        return np.eye(3)
    k = tu / t
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(t) * K + (1 - math.cos(t)) * K @ K


def pose(p):
    R = rotation(np.radians(p.get("thetau_deg", [0, 0, 0])))
    return R, np.array(p["translation"], float)


def project(R, t, P):
    X = P @ R.T + t
    return (X[:, :2] / X[:, 2:3]).ravel()


def read_trace(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    head, body = rows[0], rows[1:]
    col = {name: j for j, name in enumerate(head)}
    def num(x):
        return float(x) if x != "" else math.nan
    data = np.array([[num(x) for x in r] for r in body])
    return col, data


def analyse(cfg, trace):
    col, d = read_trace(trace)
    n = len(cfg["points"])
    z = np.stack([d[:, col[f"z_{i}"]] for i in range(n)], 1)
    zh = np.stack([d[:, col[f"zhat_{i}"]] for i in range(n)], 1)
    err = 100 * np.abs(zh - z) / z
    derr = err.mean(1)
    # True feature error from the pose columns (the measured one carries the pixel noise).
    P = np.array(cfg["points"], float)
    Rd, td = pose(cfg["desired_pose"])
    s_star = project(Rd, td, P)
    f = cfg["camera"]["fx"]
    true_px = []
    for r in d:
        R = rotation(r[[col["tux"], col["tuy"], col["tuz"]]])
        t = r[[col["tx"], col["ty"], col["tz"]]]
        true_px.append(f * np.linalg.norm(project(R, t, P) - s_star))
    true_px = np.array(true_px)
    tail = slice(max(0, len(d) - 100), len(d))
    out = {f"it{k}": derr[min(k, len(d) - 1)] for k in ITERS}
    out["final"] = derr[-1]
    out["rows"] = len(d)
    out["meas_px_tail"] = d[tail, col["error_norm_px"]].mean()
    out["true_px_tail"] = true_px[tail].mean()
    out["true_px_final"] = true_px[-1]
    if "ess_0" in col:
        out["ess_tail"] = np.nanmean(np.stack([d[tail, col[f"ess_{i}"]] for i in range(n)]))
    return out


def run_one(ibvs, cfg_path, seed, sets, out_root):
    out = out_root / pathlib.Path(cfg_path).stem / f"seed{seed}"
    args = [ibvs, "run", str(cfg_path), "--out", str(out), "--force", "--set", f"seed={seed}"]
    for s in sets:
        args += ["--set", s]
    p = subprocess.run(args, capture_output=True, text=True)
    status = "error"
    m = re.search(r": (\w+) after", p.stdout)
    if m:
        status = m.group(1)
    if p.returncode not in (0,) and not (out / "trace.csv").exists():
        sys.exit(f"{' '.join(args)} failed:\n{p.stdout}{p.stderr}")
    return status, out / "trace.csv"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("ibvs")
    ap.add_argument("configs", nargs="*")
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--set", action="append", default=[], dest="sets")
    ap.add_argument("--out", default=None, help="keep the traces here (default: a temporary folder)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--json", default=None, help="also write the table as JSON here")
    a = ap.parse_args()
    configs = a.configs or sorted(str(p) for p in (HERE / "configs/paper").glob("*.json"))
    tmp = None
    if a.out:
        root = pathlib.Path(a.out)
    else:
        tmp = tempfile.TemporaryDirectory(prefix="ibvs-paper-")
        root = pathlib.Path(tmp.name)
    jobs = [(c, s) for c in configs for s in range(1, a.seeds + 1)]
    with ThreadPoolExecutor(max_workers=a.jobs) as ex:
        done = list(ex.map(lambda cs: run_one(a.ibvs, cs[0], cs[1], a.sets, root), jobs))
    table = {}
    for (c, s), (status, trace) in zip(jobs, done):
        cfg = json.loads(strip_comments(pathlib.Path(c).read_text()))
        for kv in a.sets:  # only the keys the analysis reads
            k, v = kv.split("=", 1)
            if k.startswith(("points", "desired_pose", "camera")):
                sys.exit("--set on points/desired_pose/camera is not supported by the analysis")
        r = analyse(cfg, trace)
        r["status"] = status
        table.setdefault(pathlib.Path(c).stem, []).append(r)
    keys = [f"it{k}" for k in ITERS] + ["final"]
    print(f"| config | " + " | ".join(f"iter {k}" for k in ITERS) +
          " | final | status | feature error, last 100 rows: measured / true (px) | ESS |")
    print("|---|" + "---|" * (len(keys) + 3))
    summary = {}
    for name, rs in table.items():
        mean = {k: float(np.mean([r[k] for r in rs])) for k in keys}
        statuses = {}
        for r in rs:
            statuses[r["status"]] = statuses.get(r["status"], 0) + 1
        meas = float(np.mean([r["meas_px_tail"] for r in rs]))
        true = float(np.mean([r["true_px_tail"] for r in rs]))
        ess = [r["ess_tail"] for r in rs if "ess_tail" in r and np.isfinite(r["ess_tail"])]  # a run stopped at its first rows has none
        summary[name] = dict(mean, statuses=statuses, meas_px_tail=meas, true_px_tail=true,
                             ess_tail=float(np.mean(ess)) if ess else None, seeds=len(rs))
        st = ", ".join(f"{v} {k}" for k, v in sorted(statuses.items()))
        print(f"| `{name}` | " + " | ".join(f"{mean[k]:.3g}" for k in keys) +
              f" | {st} | {meas:.3g} / {true:.3g} | " + (f"{np.mean(ess):.0f}" if ess else "") + " |")
    if a.json:
        pathlib.Path(a.json).write_text(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
