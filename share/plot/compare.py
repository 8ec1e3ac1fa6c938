#!/usr/bin/python3
"""Figure of an estimator comparison sweep (configs/compare/*.json; matplotlib from Debian).

  compare.py DIR [DIR...] [--out FILE] [--format png|pdf|svg] [--success-px PX]

Each DIR is an `ibvs sweep` folder whose axes are `estimator` (whole objects,
each with its own prior_depth) and `noise.pixel_sigma`. Draws, per folder, two
panels: the servo success rate (95 % Wilson interval) and the median iteration
at which the mean depth error settled below 1 % (trials that never settled are
counted above the bars), one bar per estimator and prior, one colour per noise.

Success: the trial did not diverge, lose a feature or fail, and its final
feature error *without* pixel noise (final_true_error_norm_px) is below
--success-px (default 1 px). With noise `converged` is the wrong verdict: the
measured error cannot fall below the noise.
"""
import argparse
import collections
import csv
import json
import math
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def wilson(k, n, z=1.959963984540054):
    if n == 0:
        return 0.0, 1.0
    p = k / n
    c = (p + z * z / (2 * n)) / (1 + z * z / n)
    h = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return max(0.0, c - h), min(1.0, c + h)


def label(est):
    e = json.loads(est) if est.startswith("{") else {"type": est}
    return e["type"] + (f"\n{e['prior_depth']:g} m" if "prior_depth" in e else "")


def panel_data(d, success_px):
    cells = {r["cell"]: r for r in read_csv(d / "sweep.csv")}
    groups = collections.defaultdict(list)
    for t in read_csv(d / "trials.csv"):
        groups[t["cell"]].append(t)
    out = collections.OrderedDict()  # (label, noise) -> stats
    for cell, rows in sorted(groups.items(), key=lambda kv: int(kv[0])):
        c = cells[cell]
        key = (label(c["estimator"]), number(c["noise.pixel_sigma"]))
        decided = [r for r in rows if r["status"] != "interrupted"]
        ok = [r for r in decided if r["status"] in ("converged", "max_iterations")
              and number(r["final_true_error_norm_px"]) < success_px]
        settle = sorted(number(r["depth_settle_1pct"]) for r in decided if r["depth_settle_1pct"] != "")
        med = settle[len(settle) // 2] if len(settle) % 2 else (
            0.5 * (settle[len(settle) // 2 - 1] + settle[len(settle) // 2]) if settle else math.nan)
        out[key] = dict(k=len(ok), n=len(decided), settle=med, never=len(decided) - len(settle))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dirs", nargs="+", type=pathlib.Path)
    ap.add_argument("--out", type=pathlib.Path)
    ap.add_argument("--format", default="png", choices=["png", "pdf", "svg"])
    ap.add_argument("--success-px", type=float, default=1.0)
    a = ap.parse_args()
    for d in a.dirs:
        if not (d / "sweep.csv").is_file() or not (d / "trials.csv").is_file():
            sys.exit(f"compare.py: {d}: not a sweep folder (expected sweep.csv and trials.csv)")

    plt.rcParams.update({"font.size": 8})
    fig, axes = plt.subplots(2, len(a.dirs), figsize=(6.5 * len(a.dirs), 6), squeeze=False)
    hatches = ["", "//", "..", "xx"]
    for col, d in enumerate(a.dirs):
        data = panel_data(d, a.success_px)
        labels = list(dict.fromkeys(k[0] for k in data))
        noises = sorted(set(k[1] for k in data))
        w = 0.8 / len(noises)
        for j, nz in enumerate(noises):
            xs = [i + (j - (len(noises) - 1) / 2) * w for i in range(len(labels))]
            st = [data.get((lb, nz)) for lb in labels]
            rate = [100 * s["k"] / s["n"] if s and s["n"] else math.nan for s in st]
            ci = [wilson(s["k"], s["n"]) if s else (0, 0) for s in st]
            err = [[r - 100 * lo for r, (lo, _) in zip(rate, ci)], [100 * hi - r for r, (_, hi) in zip(rate, ci)]]
            shade = str(0.25 + 0.5 * j / max(1, len(noises) - 1))
            axes[0][col].bar(xs, rate, w, yerr=err, color=shade, edgecolor="black", hatch=hatches[j % 4],
                             capsize=2, label=f"{nz:g} px noise")
            settle = [s["settle"] if s else math.nan for s in st]
            axes[1][col].bar(xs, settle, w, color=shade, edgecolor="black", hatch=hatches[j % 4])
            for x, s, y in zip(xs, st, settle):
                if s and s["never"]:
                    axes[1][col].text(x, (0 if math.isnan(y) else y) + 1, f"{s['never']}✗", ha="center",
                                      va="bottom", fontsize=6)
        for r in (0, 1):
            axes[r][col].set_xticks(range(len(labels)))
            axes[r][col].set_xticklabels(labels, rotation=45, ha="right")
        axes[0][col].set_ylim(0, 105)
        axes[0][col].set_ylabel(f"success % (true error < {a.success_px:g} px)")
        axes[0][col].set_title(d.name)
        axes[0][col].legend(loc="lower right")
        axes[1][col].set_ylabel("median iteration: depth error < 1 % for good")
        axes[1][col].set_xlabel("estimator, prior depth (n✗: trials that never settled)")
    fig.tight_layout()
    out = a.out or a.dirs[0] / f"compare.{a.format}"
    fig.savefig(out, dpi=130)
    print(out)


if __name__ == "__main__":
    main()
