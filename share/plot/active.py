#!/usr/bin/python3
"""Figure of the active-estimation study (docs/active-estimation.md; matplotlib from Debian).

  active.py CURVES.json [--out FILE] [--configs approach-ekf,approach-observer,approach-gpf]

CURVES.json is what `share/scripts/active_study.py IBVS ... --curves CURVES.json`
writes: per config, pixel noise and law, the mean depth error (%) over the
seeds at each iteration. One panel per config (rows) and noise (columns), one
line per law, the 1 % line dashed, log scale.
"""
import argparse
import json
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LAWS = [("classic", "classic law", "tab:gray"), ("norm_law", "norm law, z = 0", "tab:blue"),
        ("active", "norm law + active term", "tab:red"), ("classic+active", "classic primary + active term", "tab:green")]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("curves")
    ap.add_argument("--out", default="active.png")
    ap.add_argument("--configs", default="approach-ekf,approach-observer,approach-gpf")
    ap.add_argument("--horizon", type=int, default=400)
    a = ap.parse_args()
    curves = json.loads(pathlib.Path(a.curves).read_text())
    configs = a.configs.split(",")
    noises = sorted({k.split("-")[-2] for k in curves}, key=float)
    fig, axes = plt.subplots(len(configs), len(noises), figsize=(4.2 * len(noises), 2.8 * len(configs)),
                             sharex=True, squeeze=False)
    for r, cfg in enumerate(configs):
        for c, px in enumerate(noises):
            ax = axes[r][c]
            for key, label, colour in LAWS:
                y = curves.get(f"{cfg}-{px}-{key}")
                if y is None:
                    continue
                ax.semilogy(range(min(len(y), a.horizon + 1)), y[: a.horizon + 1], color=colour, label=label)
            ax.axhline(1.0, color="black", linestyle="--", linewidth=0.8)
            ax.set_title(f"{cfg}, {px} px", fontsize=9)
            ax.grid(True, which="both", alpha=0.3)
            if c == 0:
                ax.set_ylabel("mean depth error, %")
            if r == len(configs) - 1:
                ax.set_xlabel("iteration")
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print(a.out)


if __name__ == "__main__":
    main()
