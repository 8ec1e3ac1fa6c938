#!/usr/bin/python3
"""The measurement behind docs/consistency.md: is the sigma that gpf and ekf
report honest? For each scene, each filter variant and a prior depth 1/3, 1
and 3 times the scene's mean initial depth (sigma half the prior), the mean
over trials of nees_mean (the mean over rows and points of
((zhat - z) / zstd)^2: 1 for a consistent sigma of one depth) at 0.5 px.

  share/scripts/consistency_study.py IBVS [--trials 50] [--unseen 8] [--seed 2026]
                                     [--shipped-only | --unseen-only] [--variants A,B] [--out DIR] [--check]
                                     [--figure PNG]

Scenes: the shipped ones (SHIPPED below) and UNSEEN scenes drawn from --seed
(random points, camera, start and goal; written to DIR/scenes/ so they can be
rerun), which no default was chosen on. Every scene runs with a Monte Carlo
start (a few cm and degrees about its initial pose).

--check exits 1 when a default variant (gpf, ekf) has a cell whose mean NEES
is outside [0.5, 2] (the bound: a factor 2 of the one degree of freedom).
Trials whose features leave the image within 5 iterations are the servo's
failure (a prior 3 times too far makes the first steps 3 times too long) and
have no part in the NEES; a cell with fewer than MIN_TRIALS trials left is
reported, not judged. Standard library only; --figure needs Debian's
python3-matplotlib.
"""
import argparse
import collections
import csv
import json
import math
import pathlib
import random
import subprocess
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parents[2]
SHIPPED = ["configs/paper/gpf.json", "configs/rvc3/gpf.json", "configs/robust/far3-square-gpf.json",
           "configs/robust/far4-six-gpf.json", "configs/robust/far5-approach-gpf.json",
           "configs/robust/near-third-gpf.json", "configs/six-points.json", "configs/visp-tutorial.json"]
# name -> estimator block (without the prior, which the study sets)
VARIANTS = {
    "gpf": {"type": "gpf"},
    "ekf": {"type": "ekf"},
    "gpf paper (iid, floor)": {"type": "gpf", "sampling": "iid", "min_process_noise": [0.0005, 0.025]},
    "ekf with floor": {"type": "ekf", "min_process_noise": [0.0005, 0.025]},
    "gpf cartesian": {"type": "gpf", "parametrization": "cartesian"},
}
DEFAULTS = ("gpf", "ekf")
FACTORS = (1 / 3, 1.0, 3.0)
BOUND = (0.5, 2.0)
# One cell's result: NEES mean and median over the trials that reached the filter (n of them),
# the trials lost by the servo, all trials, and the median final depth error % (mean over the points).
Cell = collections.namedtuple("Cell", "mean median n lost total error")
MIN_TRIALS = 10  # a cell with fewer trials that reach the filter is reported, not judged


def thetau_matrix(tu_deg):
    """Rotation of a theta-u vector in degrees (Rodrigues)."""
    t = [math.radians(a) for a in tu_deg]
    th = math.sqrt(sum(a * a for a in t))
    if th < 1e-12:
        return [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    k = [a / th for a in t]
    c, s, v = math.cos(th), math.sin(th), 1 - math.cos(th)
    x, y, z = k
    return [[c + x * x * v, x * y * v - z * s, x * z * v + y * s],
            [y * x * v + z * s, c + y * y * v, y * z * v - x * s],
            [z * x * v - y * s, z * y * v + x * s, c + z * z * v]]


def project(cam, pose, pts):
    """Pixels and depths of object points for cMo = (translation, thetau_deg)."""
    R, t = thetau_matrix(pose["thetau_deg"]), pose["translation"]
    out = []
    for p in pts:
        X = [sum(R[i][j] * p[j] for j in range(3)) + t[i] for i in range(3)]
        if X[2] <= 0:
            return None
        out.append((cam["fx"] * X[0] / X[2] + cam["cx"], cam["fy"] * X[1] / X[2] + cam["cy"], X[2]))
    return out


def inside(cam, proj, margin):
    return proj is not None and all(margin <= u <= cam["width"] - margin and margin <= v <= cam["height"] - margin
                                    for u, v, _ in proj)


def unseen_scene(rng, k):
    """One random scene: 4-8 points (planar or not), a camera, a goal 0.5-1.5 m away and a start
    1.3-3 times farther, turned up to 60 degrees about the optical axis and 15 about the others."""
    while True:
        fx = rng.uniform(500, 1200)
        cam = {"fx": round(fx, 1), "fy": round(fx * rng.uniform(0.98, 1.02), 1), "cx": round(rng.uniform(300, 340), 1),
               "cy": round(rng.uniform(220, 260), 1), "width": 640, "height": 480}
        n = rng.choice([4, 5, 6, 8])
        half = rng.uniform(0.05, 0.3)
        planar = rng.random() < 0.5
        pts = [[round(rng.uniform(-half, half), 4), round(rng.uniform(-half, half), 4),
                0.0 if planar else round(rng.uniform(-half / 2, half / 2), 4)] for _ in range(n)]
        zd = half * cam["fx"] / rng.uniform(120, 220)  # the object's half-width spans 120-220 px at the goal
        goal = {"translation": [round(rng.uniform(-0.1, 0.1) * zd, 4), round(rng.uniform(-0.1, 0.1) * zd, 4), round(zd, 4)],
                "thetau_deg": [round(rng.uniform(-5, 5), 2), round(rng.uniform(-5, 5), 2), round(rng.uniform(-5, 5), 2)]}
        zi = zd * rng.uniform(1.3, 3.0)
        start = {"translation": [round(rng.uniform(-0.15, 0.15) * zi, 4), round(rng.uniform(-0.1, 0.1) * zi, 4), round(zi, 4)],
                 "thetau_deg": [round(rng.uniform(-15, 15), 2), round(rng.uniform(-15, 15), 2), round(rng.uniform(-60, 60), 2)]}
        pg, ps = project(cam, goal, pts), project(cam, start, pts)
        if not (inside(cam, pg, 40) and inside(cam, ps, 40)):
            continue
        spread = min(math.dist(a[:2], b[:2]) for i, a in enumerate(pg) for b in pg[i + 1:])
        if spread < 25:  # points that nearly coincide at the goal: an ill-posed task, draw again
            continue
        return {"name": f"unseen-{k}", "camera": cam, "points": pts, "initial_pose": start, "desired_pose": goal,
                "control": {"gain": round(rng.uniform(0.3, 1.0), 2), "dt": 0.04, "interaction": "current",
                            "max_iterations": 400, "tolerance": 1e-4},
                "estimator": {"type": "true"}, "noise": {"pixel_sigma": 0.5},
                "monte_carlo": {"initial_translation_sigma": round(0.01 * zi, 4), "initial_rotation_sigma_deg": 3,
                                "image_margin_px": 10},
                "seed": 1}


def converges_with_true_depth(ibvs, path, tmp):
    p = subprocess.run([ibvs, "run", str(path), "--out", str(tmp / "probe"), "--force", "-q", "--set", "noise.pixel_sigma=0"],
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    if p.returncode != 0:
        return False
    return json.loads((tmp / "probe" / "run.json").read_text())["status"] == "converged"


def mean_depth(ibvs, cfg, tmp):
    """Mean true depth of the points at the start (row 0 of a one-row trace)."""
    subprocess.run([ibvs, "run", str(cfg), "--out", str(tmp / "z"), "--force", "-q", "--set", 'estimator={"type":"true"}',
                    "--set", "control.max_iterations=1"], check=True, stdout=subprocess.DEVNULL)
    with open(tmp / "z" / "trace.csv", newline="") as f:
        row = next(csv.DictReader(f))
    z = [float(v) for k, v in row.items() if k.startswith("z_")]
    return sum(z) / len(z)


def study(ibvs, cfg, trials, tmp, mc_start):
    """(Z0, {(variant, factor): Cell}); a trial whose features leave the image within 5 iterations
    is lost (the servo's failure: the filter has seen at most the prior) and has no part in the NEES."""
    z = mean_depth(ibvs, cfg, tmp)
    blocks, keys = [], []
    for name, block in VARIANTS.items():
        for f in FACTORS:
            b = dict(block, prior_depth=round(f * z, 4), prior_depth_sigma=round(f * z / 2, 4))
            blocks.append(b)
            keys.append((name, f))
    cmd = [ibvs, "sweep", str(cfg), "--trials", str(trials), "--out", str(tmp / "s"), "--force", "-q",
           "--set", "noise.pixel_sigma=0.5", "--vary", "estimator=" + ",".join(json.dumps(b) for b in blocks)]
    if mc_start:  # shipped scenes without a Monte Carlo block: perturb the start as the unseen ones do
        cmd += ["--set", f"monte_carlo.initial_translation_sigma={0.01 * z:.4f}",
                "--set", "monte_carlo.initial_rotation_sigma_deg=3", "--set", "monte_carlo.image_margin_px=10"]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(tmp / "s" / "trials.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    out = {}
    for c, key in enumerate(keys):
        t = [r for r in rows if int(r["cell"]) == c]
        early = [r["status"] == "feature_lost" and int(r["iterations"]) < 5 for r in t]  # the servo's failure
        lost = sum(early)
        v = sorted(float(r["nees_mean"]) for r, e in zip(t, early) if not e and r["nees_mean"] not in ("", "nan"))
        mean = sum(v) / len(v) if v else float("nan")
        med = v[len(v) // 2] if v else float("nan")
        err = sorted(float(r["depth_error_pct_mean"]) for r, e in zip(t, early) if not e)
        out[key] = Cell(mean, med, len(v), lost, len(t), err[len(err) // 2] if err else float("nan"))
    return z, out


def cell(r):
    if r.lost == r.total:
        return "lost"
    s = f"{r.mean:.3g}" if r.mean < 1e4 else f"{r.mean:.1e}"
    flag = "" if BOUND[0] <= r.mean <= BOUND[1] or r.n < MIN_TRIALS else "!"
    return s + flag + (f" ({r.lost} lost)" if r.lost else "")


TOP = 2000  # the figure's top: larger means are drawn there, with their value


def figure(errors, path):
    """Mean NEES per scene, one panel per prior factor, a marker per variant; the bound shaded."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    labels = [lab.replace("configs/", "").replace(".json", "") for lab, _ in errors]
    fig, axes = plt.subplots(1, len(FACTORS), figsize=(4.4 * len(FACTORS), 4.2), sharey=True,
                             constrained_layout=True)
    marks = ["o", "s", "^", "v", "D", "x"]
    for ax, f in zip(axes, FACTORS):
        ax.axhspan(*BOUND, color="tab:green", alpha=0.12, label=f"bound [{BOUND[0]:g}, {BOUND[1]:g}]")
        ax.axhline(1, color="0.4", linewidth=0.8, linestyle=":")
        for i, v in enumerate(VARIANTS):
            y = [res[(v, f)].mean if res[(v, f)].n >= MIN_TRIALS else float("nan") for _, res in errors]
            line, = ax.plot(range(len(y)), [min(x, TOP) for x in y], marks[i % len(marks)], label=v,
                            markersize=5, alpha=0.85)
            for j, x in enumerate(y):
                if x > TOP:  # off the scale: drawn at its top edge, with its value
                    ax.annotate(f"{x:.0e}", (j, TOP), textcoords="offset points", xytext=(4, -3), fontsize=6,
                                color=line.get_color())
        ax.set_yscale("log")
        ax.set_ylim(0.05, TOP * 1.6)
        ax.set_title(f"prior depth x {f:.2g}", fontsize=10)
        ax.set_xticks(range(len(labels)))
        ax.set_xticklabels(labels, rotation=70, ha="right", fontsize=7)
        ax.grid(alpha=0.3, axis="y")
    axes[0].set_ylabel("mean NEES (1: consistent)")
    handles, names = axes[0].get_legend_handles_labels()
    fig.legend(handles, names, loc="upper center", bbox_to_anchor=(0.5, 0), ncol=len(names), fontsize=8)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130, bbox_inches="tight")
    print(f"\nwrote {path}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("ibvs")
    ap.add_argument("--trials", type=int, default=50)
    ap.add_argument("--unseen", type=int, default=8, help="number of drawn scenes")
    ap.add_argument("--seed", type=int, default=2026, help="seed of the drawn scenes")
    ap.add_argument("--shipped-only", action="store_true")
    ap.add_argument("--unseen-only", action="store_true")
    ap.add_argument("--out", type=pathlib.Path, help="keep the drawn scenes and sweeps here")
    ap.add_argument("--variants", help=f"comma-separated subset of: {', '.join(VARIANTS)}")
    ap.add_argument("--check", action="store_true", help="exit 1 if a default variant leaves [0.5, 2]")
    ap.add_argument("--figure", type=pathlib.Path,
                    help="draw the mean NEES per scene here (matplotlib; share/figures/consistency.png in the docs)")
    a = ap.parse_args()
    if a.variants:
        keep = [v.strip() for v in a.variants.split(",")]
        unknown = [v for v in keep if v not in VARIANTS]
        if unknown:
            ap.error(f"--variants: unknown {unknown}; expected some of {list(VARIANTS)}")
        for v in list(VARIANTS):
            if v not in keep:
                del VARIANTS[v]
    tmpdir = None if a.out else tempfile.TemporaryDirectory()
    out = a.out or pathlib.Path(tmpdir.name)
    (out / "scenes").mkdir(parents=True, exist_ok=True)
    scenes = []  # (label, path, perturb the start)
    if not a.unseen_only:
        scenes += [(s, HERE / s, True) for s in SHIPPED]
    if not a.shipped_only:
        rng, k = random.Random(a.seed), 0
        while sum(1 for s in scenes if s[0].startswith("unseen")) < a.unseen:
            sc = unseen_scene(rng, k)
            k += 1
            path = out / "scenes" / f"{sc['name']}.json"
            path.write_text(json.dumps(sc, indent=1) + "\n")
            if converges_with_true_depth(a.ibvs, path, out):
                scenes.append((sc["name"], path, False))
    bad, seen = [], []
    print(f"Mean NEES over {a.trials} trials at 0.5 px, for a prior depth 1/3, 1 and 3 times the scene's "
          f"mean initial depth Z0 (sigma half the prior); 1 is consistent, ! marks a mean outside "
          f"[{BOUND[0]}, {BOUND[1]}], (k lost): trials whose features left the image within 5 iterations "
          f"(a cell with fewer than {MIN_TRIALS} others is not judged).\n")
    head = "| scene | Z0 (m) | " + " | ".join(VARIANTS) + " |"
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    errors = []
    for label, path, perturb in scenes:
        with tempfile.TemporaryDirectory() as t:
            z, res = study(a.ibvs, path, a.trials, pathlib.Path(t), perturb)
        errors.append((label, res))
        print(f"| `{label}` | {z:.3g} | " + " | ".join(" / ".join(cell(res[(v, f)]) for f in FACTORS) for v in VARIANTS)
              + " |", flush=True)
        for (v, f), r in res.items():
            if v not in DEFAULTS or r.n < MIN_TRIALS:
                continue
            seen.append(r.mean)
            if not BOUND[0] <= r.mean <= BOUND[1]:
                bad.append(f"{label} {v} prior x{f:.3g}: {r.mean:.3g}")
    print("\nMedian over the trials of the final depth error (mean over the points), %, same cells:\n")
    head2 = "| scene | " + " | ".join(VARIANTS) + " |"
    print(head2)
    print("|" + "---|" * (head2.count("|") - 1))
    for label, res in errors:
        print(f"| `{label}` | " + " | ".join(" / ".join(f"{res[(v, f)].error:.3g}" for f in FACTORS) for v in VARIANTS)
              + " |")
    print()
    if seen:
        print(f"defaults ({', '.join(DEFAULTS)}): mean NEES from {min(seen):.3g} to {max(seen):.3g} over the "
              f"{len(seen)} judged cells")
    if not seen:
        print(f"no cell judged: every one has fewer than {MIN_TRIALS} trials that reached the filter")
    elif bad:
        print("outside the bound (defaults): " + "; ".join(bad))
    else:
        print(f"defaults: every judged cell within [{BOUND[0]}, {BOUND[1]}]")
    if a.figure:
        figure(errors, a.figure)
    return 1 if a.check and (bad or not seen) else 0


if __name__ == "__main__":
    sys.exit(main())
