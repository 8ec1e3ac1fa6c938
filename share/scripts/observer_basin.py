#!/usr/bin/python3
"""The observer's basin (docs/observer.md, "Basin"): for which prior depths,
as a ratio of the scene's mean initial depth Z0, the `observer` (default
gains) reaches the true depth. For each scene and ratio, the share of Monte
Carlo trials (start drawn about the scene's: 1 % of Z0, 3 degrees) whose
servo keeps its features and whose final depth error, mean over the points,
is below 5 %, at 0.5 px; and the widest range of ratios around 1 where that
share is at least 95 %.

  share/scripts/observer_basin.py IBVS [--trials 20] [--alpha A]

Standard library only.
"""
import argparse
import csv
import json
import pathlib
import subprocess
import sys
import tempfile

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from consistency_study import HERE, mean_depth  # noqa: E402

SCENES = ["configs/paper/observer.json", "configs/robust/far3.5-approach-observer.json",
          "configs/rvc3/true.json", "configs/robust/far3-square-gpf.json", "configs/visp-tutorial.json"]
RATIOS = (0.2, 1 / 3, 0.5, 2 / 3, 0.8, 1.0, 1.25, 1.5, 2.0, 3.0, 5.0)
TARGET = 0.95


def shares(ibvs, cfg, z, trials, alpha, tmp):
    blocks = [dict({"type": "observer", "prior_depth": round(r * z, 4)}, **({"alpha": alpha} if alpha else {}))
              for r in RATIOS]
    subprocess.run([ibvs, "sweep", str(cfg), "--trials", str(trials), "--out", str(tmp / "s"), "--force", "-q",
                    "--set", "noise.pixel_sigma=0.5", "--set", f"monte_carlo.initial_translation_sigma={0.01 * z:.4f}",
                    "--set", "monte_carlo.initial_rotation_sigma_deg=3", "--set", "monte_carlo.image_margin_px=10",
                    "--vary", "estimator=" + ",".join(json.dumps(b) for b in blocks)],
                   check=True, stdout=subprocess.DEVNULL)
    with open(tmp / "s" / "trials.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    out, lost = [], []
    for c in range(len(RATIOS)):
        t = [r for r in rows if int(r["cell"]) == c]
        ok = sum(r["status"] in ("converged", "max_iterations") and float(r["depth_error_pct_mean"]) < 5 for r in t)
        out.append(ok / len(t))
        lost.append(sum(r["status"] in ("feature_lost", "diverged") for r in t) / len(t))
    return out, lost


def basin(share):
    """The widest run of ratios containing 1 whose shares are all >= TARGET, or None."""
    i = RATIOS.index(1.0)
    if share[i] < TARGET:
        return None
    lo = hi = i
    while lo > 0 and share[lo - 1] >= TARGET:
        lo -= 1
    while hi < len(RATIOS) - 1 and share[hi + 1] >= TARGET:
        hi += 1
    return RATIOS[lo], RATIOS[hi]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("ibvs")
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--alpha", type=float, help="observer alpha (default: the estimator's)")
    a = ap.parse_args()
    print(f"Share of {a.trials} trials with a final depth error below 5 % at 0.5 px, against the prior depth "
          f"as a ratio of the mean initial depth Z0{f' (alpha {a.alpha:g})' if a.alpha else ''}:\n")
    head = "| scene | Z0 (m) | " + " | ".join(f"{r:.2g}" for r in RATIOS) + " | basin (>= 95 %) |"
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    losses = []
    for s in SCENES:
        with tempfile.TemporaryDirectory() as t:
            z = mean_depth(a.ibvs, HERE / s, pathlib.Path(t))
            sh, lost = shares(a.ibvs, HERE / s, z, a.trials, a.alpha, pathlib.Path(t))
        losses.append((s, lost))
        b = basin(sh)
        bs = f"{b[0]:.2g}-{b[1]:.2g} x Z0" if b else "none"
        print(f"| `{s}` | {z:.3g} | " + " | ".join(f"{x:.2f}" for x in sh) + f" | {bs} |", flush=True)
    print("\nShare of those trials the servo lost (a feature left the image, or the run diverged):\n")
    head2 = "| scene | " + " | ".join(f"{r:.2g}" for r in RATIOS) + " |"
    print(head2)
    print("|" + "---|" * (head2.count("|") - 1))
    for s, lost in losses:
        print(f"| `{s}` | " + " | ".join(f"{x:.2f}" for x in lost) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
