#!/usr/bin/python3
"""Figure 2 of the seed paper through the Python module, notebook style.

  paper_fig2.py [OUT.png]        (default: paper_fig2.png in the current folder)

The feature error norm ||s - s*|| (px) against time for every case of
configs/paper/: true depth, coarse and bad depth guesses, the gpf variants
and the ekf; 0.5 px of pixel noise. The same figure as
share/scripts/paper.sh draws (share/plot/paper_figures.py), from the same
runs, without files in between. Each `# %%` cell runs on its own in Jupyter
or VS Code. Needs the module (docs/python.md) and Debian's python3-matplotlib.
"""
# %% Find the configs: beside the source tree (share/examples/) or the installed one (share/ibvs/examples/).
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")  # a file, no window (drop this line in a notebook)
import matplotlib.pyplot as plt  # noqa: E402

import ibvs  # noqa: E402

here = pathlib.Path(__file__).resolve().parent if "__file__" in globals() else pathlib.Path.cwd()
candidates = [here.parent.parent / "configs/paper", here.parent / "configs/paper"]
paper = next((p for p in candidates if p.is_dir()), None)
if paper is None:
    sys.exit(f"no configs/paper/ in {' or '.join(map(str, candidates))}")

# %% The cases, in the order and style of the paper's figure: those of share/plot/paper_figures.py.
sys.path.insert(0, str(here.parent / "plot"))
from paper_figures import CASES  # noqa: E402

# %% One trial per case, as `ibvs run configs/paper/CASE.json` runs it: the trace comes back as numpy arrays.
runs = {}
for case, *_ in CASES:
    path = paper / f"{case}.json"
    if path.exists():
        runs[case] = ibvs.run(path)
        s = runs[case].summary
        print(f"{case:20s} {s['status']:15s} {s['iterations']:4d} iterations, "
              f"final error {s['final_error_norm_px']:.3g} px, depth error {s['depth_error_pct_mean']:.3g} %")

# %% The figure: error norm against time, log scale.
fig, ax = plt.subplots(figsize=(8, 5))
for case, label, color, ls in CASES:
    if case in runs:
        t = runs[case].trace
        ax.semilogy(t["time"], t["error_norm_px"], color=color, ls=ls, lw=1.2, label=label)
ax.set_xlabel("time (s)")
ax.set_ylabel("||s - s*|| (px), measured")
ax.set_title("Figure 2: feature error norm (0.5 px pixel noise)")
ax.grid(True, which="both", alpha=0.3)
ax.legend(fontsize=7, ncol=2)
fig.tight_layout()

# %% Save it.
out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 and not sys.argv[1].startswith("-") else "paper_fig2.png")
fig.savefig(out, dpi=110)
print(f"wrote {out}")
