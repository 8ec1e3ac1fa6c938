#!/usr/bin/python3
"""The measurement behind docs/robustness.md: for each factor of an imperfect
camera (configs/studies/*.json: a drawn calibration error, a measurement
delay, points hidden for stretches, a quantized detector) and each estimator, the success rate (status
converged) of 100 Monte Carlo trials per value with its 95 % Wilson interval,
and the largest value at which the servo still succeeds in 95 % of trials
(every smaller value too). Prints one Markdown table per factor and draws
success against each factor, one curve per estimator with its interval.

  share/scripts/robustness_study.py IBVS [STUDY...] [--trials 100] [--out DIR] [--figure PNG]

STUDY defaults to every configs/studies/*.json. The sweeps are written into
DIR (a temporary folder by default) by `ibvs sweep`; the figure goes to
share/figures/robustness.png unless --figure says otherwise. Standard library,
numpy and matplotlib (Debian's python3-matplotlib).
"""
import argparse
import csv
import pathlib
import subprocess
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parents[2]
TARGET = 0.95
UNITS = {
    "monte_carlo.calibration_focal_sigma": "focal-length error sigma (relative)",
    "control.measurement_delay": "measurement delay (frames of 40 ms)",
    "noise.quantization_px": "detector pitch (px), on 0.5 px noise",
    "occlusion.loss_probability": "per-frame loss probability of a point (regained with 0.25)",
}


def run_sweep(ibvs, config, trials, out):
    cmd = [ibvs, "sweep", str(config), "--trials", str(trials), "--out", str(out), "--force", "-q"]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(out / "sweep.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    factor = [k for k in rows[0] if k not in ("cell", "estimator", "estimator_type") and k in UNITS]
    if len(factor) != 1:
        sys.exit(f"{config}: expected one swept factor of {sorted(UNITS)} beside the estimator, found {factor}")
    return factor[0], rows


def curves(factor, rows):
    """estimator -> [(value, rate, lo, hi, n)] in the sweep's order."""
    out = {}
    for r in rows:
        n = int(r["done"]) - int(r["error"]) - int(r["interrupted"])
        out.setdefault(r["estimator_type"], []).append(
            (float(r[factor]), float(r["success_rate"]), float(r["success_ci95_lo"]), float(r["success_ci95_hi"]), n))
    return out


def largest_ok(points):
    """The largest value before the first one below the target (None: the first already is)."""
    best = None
    for p in points:
        if p[1] < TARGET:
            break
        best = p
    return best


def table(factor, cs):
    print(f"\n{UNITS[factor]} (`{factor}`)\n")
    print("| estimator | largest value with >= 95 % success | success there (95 % interval) | next value: success |")
    print("|---|---|---|---|")
    for est, pts in cs.items():
        ok = largest_ok(pts)
        nxt = pts[pts.index(ok) + 1] if ok and pts.index(ok) + 1 < len(pts) else (pts[0] if not ok else None)
        head = f"{ok[0]:g}" if ok else f"below {pts[0][0]:g}"
        there = f"{100 * ok[1]:.0f} % ({100 * ok[2]:.0f}-{100 * ok[3]:.0f})" if ok else "-"
        after = (f"{nxt[0]:g}: {100 * nxt[1]:.0f} % ({100 * nxt[2]:.0f}-{100 * nxt[3]:.0f})" if nxt
                 else "none swept beyond")
        print(f"| `{est}` | {head} | {there} | {after} |")


def figure(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(results), figsize=(4.2 * len(results), 3.4), constrained_layout=True, squeeze=False)
    styles = ["-o", "--s", "-.^", ":D", "-v", "--x", "-.P"]
    for ax, (factor, cs) in zip(axes[0], results):
        for i, (est, pts) in enumerate(cs.items()):
            x = [p[0] for p in pts]
            line, = ax.plot(x, [100 * p[1] for p in pts], styles[i % len(styles)], label=est, markersize=4)
            ax.fill_between(x, [100 * p[2] for p in pts], [100 * p[3] for p in pts], color=line.get_color(), alpha=0.12)
        ax.axhline(100 * TARGET, color="0.4", linewidth=0.8, linestyle=":")
        ax.set_xlabel(UNITS[factor])
        ax.set_ylabel("success rate (%)")
        ax.set_ylim(-3, 103)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8, title="estimator (bands: 95 % Wilson)", title_fontsize=8)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    print(f"\nwrote {path}")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("ibvs")
    p.add_argument("studies", nargs="*", type=pathlib.Path)
    p.add_argument("--trials", type=int, default=100)
    p.add_argument("--out", type=pathlib.Path)
    p.add_argument("--figure", type=pathlib.Path, default=HERE / "share" / "figures" / "robustness.png")
    a = p.parse_args()
    studies = a.studies or sorted((HERE / "configs" / "studies").glob("*.json"))
    with tempfile.TemporaryDirectory() as tmp:
        base = a.out or pathlib.Path(tmp)
        results = []
        for s in studies:
            factor, rows = run_sweep(a.ibvs, s, a.trials, base / s.stem)
            cs = curves(factor, rows)
            table(factor, cs)
            results.append((factor, cs))
        figure(results, a.figure)


if __name__ == "__main__":
    main()
