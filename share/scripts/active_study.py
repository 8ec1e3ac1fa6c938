#!/usr/bin/python3
"""The measurement behind docs/active-estimation.md: for each
config, the classic law, the large projection law without the active term and
with it, and the classic primary with the active term, noise-free and at 0.5 px, over the config's Monte Carlo trials (20
seeds with a small spread of the start). Prints per case:

  settle  first iteration after which the mean (over points and seeds) depth
          error stays below 1%; per-seed median in brackets
  @50 @100  mean depth error (%) at iterations 50 and 100
  conv    converged/total, and the mean iteration of convergence
  final   median final feature error of the true (noise-free) projections, px
  path    mean camera path length, m

  share/scripts/active_study.py IBVS [CONFIG...] [--trials 20] [--set K=V]... [--out DIR] [--keep]

CONFIG defaults to configs/active/*.json. Traces are written into a
temporary folder (or --out) by `ibvs mc --traces`. Standard library and numpy.
"""
import argparse
import csv
import json
import pathlib
import subprocess
import sys
import tempfile

import numpy as np

HERE = pathlib.Path(__file__).resolve().parents[2]
VARIANTS = {
    "classic": ['control.law="classic"', "control.active_estimation.enabled=false"],
    "norm law": ['control.law="large_projection"', 'control.large_projection.primary="norm"',
                 "control.active_estimation.enabled=false"],
    "active": ['control.law="large_projection"', 'control.large_projection.primary="norm"',
               "control.active_estimation.enabled=true"],
    "classic+active": ['control.law="large_projection"', 'control.large_projection.primary="classic"',
                       "control.active_estimation.enabled=true"],
}


def mean_curve(trace_dir, horizon):
    """Mean depth error (%) per iteration over the seeds; a finished trial keeps its last value."""
    curves, settles = [], []
    for path in sorted(pathlib.Path(trace_dir).glob("trial_*.csv")):
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
        head = rows[0]
        zi = [j for j, h in enumerate(head) if h.startswith("z_")]
        hi = [j for j, h in enumerate(head) if h.startswith("zhat_")]
        body = np.array([[float(x) if x else np.nan for x in r] for r in rows[1:]])
        err = (100 * np.abs(body[:, hi] - body[:, zi]) / body[:, zi]).mean(axis=1)
        c = np.full(horizon + 1, err[-1])
        c[: min(len(err), horizon + 1)] = err[: horizon + 1]
        curves.append(c)
        above = np.nonzero(err >= 1.0)[0]
        settles.append(0 if len(above) == 0 else above[-1] + 1)
    return np.mean(curves, axis=0), settles


def settle(curve, threshold=1.0):
    above = np.nonzero(curve >= threshold)[0]
    return 0 if len(above) == 0 else int(above[-1] + 1)


def run_case(ibvs, config, sets, trials, out):
    cmd = [ibvs, "mc", str(config), "--trials", str(trials), "--traces", "--out", str(out), "-q", "--force",
           "--threads", "2"]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, check=False, stdout=subprocess.DEVNULL)
    with open(out / "trials.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    horizon = json.loads((out / "manifest.json").read_text())["resolved_config"]["control"]["max_iterations"]
    curve, seeds = mean_curve(out / "traces", horizon)
    conv = [r for r in rows if r["status"] == "converged"]
    return {
        "settle": settle(curve),
        "settle_median": float(np.median(seeds)),
        "at50": curve[50],
        "at100": curve[100],
        "converged": len(conv),
        "n": len(rows),
        "conv_iter": np.mean([int(r["iterations"]) for r in conv]) if conv else float("nan"),
        "statuses": sorted({r["status"] for r in rows}),
        "path": np.mean([float(r["path_length"]) for r in rows]),
        "final_px": float(np.median([float(r["final_true_error_norm_px"]) for r in rows])),
        "curve": curve,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("ibvs")
    ap.add_argument("configs", nargs="*")
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--noise", default="0,0.5")
    ap.add_argument("--out")
    ap.add_argument("--variants", default=",".join(VARIANTS), help="comma-separated subset of: " + ", ".join(VARIANTS))
    ap.add_argument("--curves", help="write the mean curves as JSON here (for share/plot/active.py)")
    a = ap.parse_args()
    configs = a.configs or sorted(str(p) for p in (HERE / "configs/active").glob("*.json") if "sweep" not in p.name)
    root = pathlib.Path(a.out) if a.out else pathlib.Path(tempfile.mkdtemp(prefix="active-study-"))
    curves = {}
    print("| config | px | law | settle <1% (median seed) | @50 % | @100 % | converged | conv. iter | final true px | path m |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for cfg in configs:
        for px in a.noise.split(","):
            for name in a.variants.split(","):
                sets = VARIANTS[name]
                tag = f"{pathlib.Path(cfg).stem}-{px}-{name.replace(' ', '_')}" + "".join("-" + x for x in a.set)
                r = run_case(a.ibvs, cfg, sets + [f"noise.pixel_sigma={px}"] + a.set, a.trials, root / tag)
                curves[tag] = r["curve"].tolist()
                print(f"| {pathlib.Path(cfg).stem} | {px} | {name} | {r['settle']} ({r['settle_median']:.0f}) | "
                      f"{r['at50']:.3g} | {r['at100']:.3g} | {r['converged']}/{r['n']} {','.join(r['statuses'])} | "
                      f"{r['conv_iter']:.0f} | {r['final_px']:.2g} | {r['path']:.3f} |", flush=True)
    if a.curves:
        pathlib.Path(a.curves).write_text(json.dumps(curves))
    if not a.out:
        print(f"(traces in {root})", file=sys.stderr)


if __name__ == "__main__":
    main()
