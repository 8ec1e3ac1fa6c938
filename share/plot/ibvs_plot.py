#!/usr/bin/python3
"""The figures of ibvs result folders, whatever their kind (what `ibvs plot` runs).

  ibvs_plot.py DIR... [--format png|pdf|svg] [--out FIGDIR] [--x KEY]
               [--style default|paper] [--size WxH] [--title | --no-title]

The kind is read from the files in DIR (docs/plotting.md):
  run    trace.csv (and run.json when present)
  mc     trials.csv (summary.json when present)
  sweep  sweep.csv (+ trials.csv, summary.json)
  batch  no result of its own, subfolders that are: each into FIGDIR/<subfolder>/,
         and the comparison of its members into FIGDIR/
Several DIRs: their runs overlaid, their studies compared, into FIGDIR (default
the figures/ folder of their nearest common parent folder).
Figures go to FIGDIR (default DIR/figures); the files written are printed one a line.
Exit status: 0 done; 1 a figure failed (or the list of files could not be
printed); 2 nothing drawn (not a result folder, files that are not ibvs's, a
figures folder that cannot be made, bad arguments, matplotlib missing). Needs
Debian's python3-matplotlib.
"""
import argparse
import csv
import json
import math
import os
import pathlib
import re
import sys
import textwrap

try:
    import numpy as np
    import matplotlib

    matplotlib.use("Agg")  # files only, no display
    import matplotlib.pyplot as plt
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator, NullFormatter, ScalarFormatter
except ImportError as e:  # noqa: BLE001
    try:
        sys.stderr.write(f"ibvs plot: matplotlib is missing ({e}); install Debian's python3-matplotlib "
                         "(apt install python3-matplotlib)\n")
        sys.stderr.flush()
    except OSError:
        pass
    os._exit(2)  # not sys.exit: a failed flush of stderr at exit would make the status 120

PROG = "ibvs plot"
MAX_POINTS = 8  # per-point figures draw the first points only (one panel or line each)
STATUSES = ["converged", "max_iterations", "feature_lost", "diverged", "error", "interrupted"]
DECIDED = {"converged", "max_iterations", "feature_lost", "diverged"}  # the Wilson interval's n


class NotAResult(Exception):
    """DIR holds nothing ibvs plot can draw (exit 2)."""


class NotIbvsFile(Exception):
    """A file of DIR is not what ibvs writes: binary, not UTF-8, not CSV, other columns.
    Nothing is drawn from it (exit 2 when nothing at all was drawn)."""


def say(text):
    """A line on stderr; a stderr that is closed or full is ignored (the exit status says it)."""
    try:
        sys.stderr.write(text + "\n")
        sys.stderr.flush()
    except (OSError, ValueError):
        silence(sys.stderr)


def silence(stream):
    """Points a failed stream at /dev/null, so that Python's flush at exit does not fail
    again (it would turn the exit status into 120)."""
    try:
        fd = os.open(os.devnull, os.O_WRONLY)
        os.dup2(fd, stream.fileno())
        os.close(fd)
    except (OSError, ValueError):
        pass


def os_error_text(e):
    """'PATH: No space left on device' rather than '[Errno 28] No space left on device: PATH'."""
    if e.filename is not None and e.strerror:
        return f"{e.filename}: {e.strerror}"
    return e.strerror or str(e)


# ---------------------------------------------------------------- style

# Okabe-Ito colours (distinct for colour-blind readers), each paired with its
# own line style and marker so that the series stay apart in greyscale.
COLORS = ["#000000", "#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#999999"]
LINESTYLES = ["-", "--", "-.", ":", (0, (5, 1)), (0, (3, 1, 1, 1, 1, 1)), (0, (1, 1)), (0, (8, 2, 2, 2))]
MARKERS = ["o", "s", "^", "D", "v", "x", "P", "*"]
HATCHES = ["", "//", "xx", "..", "\\\\", "++", "oo", "--"]


# What the command line chose: paper style, titles on or off, one size for every figure.
OPTS = {"paper": False, "titles": True, "size": None}


def apply_style(paper=False):
    """The one style of every figure; `paper`: fonts and lines for a one-column width (3.5 in)."""
    plt.rcParams.update({
        "figure.dpi": 110,
        "figure.constrained_layout.use": True,  # titles and labels never overlap
        "savefig.dpi": 150,
        "font.size": 9,
        "axes.titlesize": 9,
        "axes.labelsize": 9,
        "legend.fontsize": 7.5,
        "legend.framealpha": 0.85,
        "axes.grid": True,
        "grid.alpha": 0.3,
        "grid.linestyle": ":",
        "lines.linewidth": 1.3,
        "lines.markersize": 4.5,
        "axes.spines.top": False,
        "axes.spines.right": False,
        "mathtext.fontset": "dejavusans",
        "svg.fonttype": "none",  # text stays text in SVG
        "pdf.fonttype": 42,
    })
    if paper:
        plt.rcParams.update({
            "savefig.dpi": 300,
            "font.size": 8,
            "axes.titlesize": 8,
            "axes.labelsize": 8,
            "xtick.labelsize": 7,
            "ytick.labelsize": 7,
            "legend.fontsize": 6.5,
            "legend.handlelength": 2.4,
            "legend.borderpad": 0.3,
            "legend.labelspacing": 0.3,
            "axes.linewidth": 0.6,
            "grid.linewidth": 0.5,
            "xtick.major.width": 0.6,
            "ytick.major.width": 0.6,
            "lines.linewidth": 1.0,
            "lines.markersize": 2.8,
            "patch.linewidth": 0.6,
            "figure.constrained_layout.h_pad": 0.02,
            "figure.constrained_layout.w_pad": 0.02,
        })


def figsize(default, paper=None):
    """--size when given, else the style's size: `paper` (one column, 3.5 in wide) or `default`."""
    if OPTS["size"]:
        return OPTS["size"]
    if OPTS["paper"]:
        return paper or (3.5, max(2.0, round(3.5 * default[1] / default[0], 2)))
    return default


def subplots(default, paper=None, **kw):
    return plt.subplots(figsize=figsize(default, paper), **kw)


def title(target, text):
    """The title of the figure of `target` (a Figure or one of its axes); none with --no-title
    or --style paper. Panel labels ("point 2") use panel() and stay."""
    if not OPTS["titles"] or not text:
        return
    fig = target if isinstance(target, Figure) else target.figure
    size = plt.rcParams["axes.titlesize"]
    size = size if isinstance(size, (int, float)) else 9
    # Centred on the figure and wrapped to its width (DejaVu Sans averages under 0.62 em a
    # character), so that no title is clipped, whatever the axes beside it.
    chars = max(20, int(fig.get_size_inches()[0] * 72 / (0.62 * size)))
    fig.suptitle("\n".join(textwrap.wrap(text, chars)), fontsize=size)


def panel(ax, text):
    """A panel's label (which point, which quantity): kept in every style."""
    ax.set_title(text, fontsize=plt.rcParams["legend.fontsize"] + 0.5 if OPTS["paper"] else None)


def series(i, n=None):
    """Line style i: colour, dash pattern and marker (sparse markers on n samples). Past the
    eighth, the dash pattern and marker shift against the colour, so no two styles repeat."""
    k = i // len(COLORS)
    s = {"color": COLORS[i % len(COLORS)], "linestyle": LINESTYLES[(i + k) % len(LINESTYLES)],
         "marker": MARKERS[(i + 3 * k) % len(MARKERS)]}
    if n is not None:
        s["markevery"] = max(1, n // 10)
    return s


def save(fig, out, name, fmt, written):
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{name}.{fmt}"
    fig.savefig(path)
    plt.close(fig)
    written.append(path)


# ---------------------------------------------------------------- reading

def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def not_ibvs_csv(path, why):
    return NotIbvsFile(f"{path} is not an ibvs CSV file: {why}")


def read_table(path, keep=None):
    """A CSV file as (header, {column: list of text}); quoted fields allowed.
    keep(name) -> bool: only those columns are kept (a trace of many points is wide).
    A file that is not CSV text raises NotIbvsFile naming it."""
    try:
        with open(path, newline="", encoding="utf-8") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            if header is None:
                raise not_ibvs_csv(path, "it is empty, expected a header row")
            idx = [j for j, h in enumerate(header) if keep is None or keep(h)]
            cols = {header[j]: [] for j in idx}
            lists = [cols[header[j]] for j in idx]
            for k, r in enumerate(reader, start=2):
                if len(r) != len(header):
                    raise not_ibvs_csv(path, f"line {k} has {len(r)} fields, the header {len(header)}")
                for j, lst in zip(idx, lists):
                    lst.append(r[j])
    except UnicodeDecodeError as e:
        raise not_ibvs_csv(path, f"it is not UTF-8 text (a byte 0x{e.object[e.start]:02x} cannot be read as "
                                 "text); expected the CSV text that ibvs writes") from None
    except csv.Error as e:  # a NUL byte, a field over the size limit
        raise not_ibvs_csv(path, f"{e}") from None
    return header, cols


def require_columns(path, cols, need, what):
    missing = [c for c in need if c not in cols]
    if missing:
        raise not_ibvs_csv(path, f"expected {what} with the columns {', '.join(need)}; "
                                 f"no column {', '.join(missing)}")


def floats(texts):
    return np.array([number(t) if t != "" else math.nan for t in texts], dtype=float)


def read_json(path):
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


# ---------------------------------------------------------------- geometry

def rot_thetau(tu):
    """R = exp([theta u]x) (Rodrigues)."""
    tu = np.asarray(tu, dtype=float)
    th = np.linalg.norm(tu)
    if th < 1e-12:
        return np.eye(3)
    k = tu / th
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(th) * K + (1 - math.cos(th)) * K @ K


def camera_position(t, tu):
    """The camera centre in the object frame for cMo = (R(theta u), t): X_c = R X_o + t = 0."""
    return -rot_thetau(tu).T @ np.asarray(t, dtype=float)


def rot_of_pose(pose):
    """R of a config pose: thetau_deg, rpy_deg (R = Rz Ry Rx) or quaternion [w, x, y, z]."""
    if "thetau_deg" in pose:
        return rot_thetau(np.radians(pose["thetau_deg"]))
    if "rpy_deg" in pose:
        r, p, y = np.radians(pose["rpy_deg"])
        Rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
        Ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
        Rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
        return Rz @ Ry @ Rx
    if "quaternion" in pose:
        w, x, y, z = np.asarray(pose["quaternion"], dtype=float) / np.linalg.norm(pose["quaternion"])
        return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                         [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                         [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    return None


def desired_pixels(record):
    """Desired image (u, v) per point from run.json's resolved config, or None when it cannot
    say (no record, a Monte Carlo trial's drawn setup, generated points, an unknown pose form)."""
    if not record or record.get("trial") is not None:
        return None
    cfg = record.get("resolved_config") or {}
    pts, pose, cam = cfg.get("points"), cfg.get("desired_pose"), cfg.get("camera")
    if not (isinstance(pts, list) and isinstance(pose, dict) and isinstance(cam, dict)):
        return None
    try:
        P = np.asarray(pts, dtype=float).reshape(-1, 3)
        R = rot_of_pose(pose)
        if R is None:
            return None
        X = P @ R.T + np.asarray(pose["translation"], dtype=float)
        return (cam["fx"] * X[:, 0] / X[:, 2] + cam["cx"], cam["fy"] * X[:, 1] / X[:, 2] + cam["cy"])
    except (KeyError, TypeError, ValueError):
        return None


# ---------------------------------------------------------------- run

PER_POINT = re.compile(r"^(.+)_(\d+)$")
SPEC_PER_POINT = {"u", "v", "z", "zhat", "zstd"}


# Labels of the estimators' extra per-point columns (docs/file-formats.md); others by name.
FAMILY_LABELS = {"nis": "NIS", "stages": "progressive stages", "flow_px": "image flow (px)",
                 "update": "update applied", "excitation": r"excitation $\Vert \Omega_i(v)\Vert^2$ (m²/s²)"}


GPF_DEFAULT_PARTICLES = 200  # estimator.particles of gpf when not given (`ibvs estimators gpf`)


def chi2_cdf(x, dof):
    """P(X <= x) for X chi-square with `dof` degrees of freedom: the regularized lower incomplete
    gamma function P(dof/2, x/2) by its power series (no scipy needed)."""
    if x <= 0:
        return 0.0
    a, h = dof / 2, x / 2
    term = total = 1 / a
    n = 0
    while term > 1e-16 * total and n < 10000:
        n += 1
        term *= h / (a + n)
        total += term
    return min(1.0, math.exp(-h + a * math.log(h) - math.lgamma(a)) * total)


def chi2_band(dof, level=0.95):
    """The central `level` interval of the chi-square law of `dof` degrees of freedom (bisection)."""
    def quantile(p):
        lo, hi = 0.0, dof + 40 * math.sqrt(2 * dof) + 40
        for _ in range(200):
            mid = (lo + hi) / 2
            lo, hi = (mid, hi) if chi2_cdf(mid, dof) < p else (lo, mid)
        return (lo + hi) / 2
    return quantile((1 - level) / 2), quantile((1 + level) / 2)


def run_head(record, d):
    """'name (status)' of a run, for its titles."""
    name = (record.get("name") if record else None) or d.name
    status = record.get("status") if record else None
    return f"{name} ({status.replace('_', ' ')})" if status else name


def depth_error_rows(cols, n_points):
    """Per row, the mean over the points of 100 |zhat - z| / z (%), as trials.csv's depth errors."""
    z = np.stack([floats(cols[f"z_{i}"]) for i in range(n_points)], axis=1)
    zh = np.stack([floats(cols[f"zhat_{i}"]) for i in range(n_points)], axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.nanmean(100 * np.abs(zh - z) / z, axis=1) if n_points else np.full(len(z), np.nan)


def plot_run(d, out, fmt, written):
    def shown_column(name):  # per-point columns of the first MAX_POINTS points only
        m = PER_POINT.match(name)
        return not m or int(m.group(2)) < MAX_POINTS

    header, cols = read_table(d / "trace.csv", keep=shown_column)
    require_columns(d / "trace.csv", cols, ["time", "error_norm", "error_norm_px", "vx", "tx", "tux", "u_0"],
                    "a trace of ibvs run")
    rows = len(cols["time"])
    if rows == 0:
        raise ValueError(f"{d / 'trace.csv'}: no rows after the header")
    record = read_json(d / "run.json") if (d / "run.json").exists() else None
    col = lambda name: floats(cols[name])  # noqa: E731
    t = col("time")
    n_points = sum(1 for h in header if PER_POINT.match(h) and PER_POINT.match(h).group(1) == "u")
    shown = min(n_points, MAX_POINTS)
    status = record.get("status") if record else None
    head = run_head(record, d)
    more = f" (first {shown} of {n_points} points)" if shown < n_points else ""
    resolved = (record or {}).get("resolved_config") or {}

    # Image plane: v grows downwards as on the sensor.
    fig, ax = subplots((5.6, 4.4), (3.5, 2.9))
    cam = resolved.get("camera")
    if isinstance(cam, dict) and "width" in cam and "height" in cam:
        ax.add_patch(plt.Rectangle((0, 0), cam["width"] - 1, cam["height"] - 1, fill=False, color="0.5", lw=0.8))
    desired = desired_pixels(record)
    for i in range(shown):
        u, v = col(f"u_{i}"), col(f"v_{i}")
        st = series(i, len(u))
        ax.plot(u, v, color=st["color"], linestyle=st["linestyle"], label=f"point {i}")
        ax.plot(u[0], v[0], marker="o", color=st["color"], mfc="white", ls="none")
        ax.plot(u[-1], v[-1], marker="s", color=st["color"], ls="none")
    if desired is not None:
        ax.plot(desired[0][:shown], desired[1][:shown], "x", color="0.1", ms=9 if not OPTS["paper"] else 6,
                mew=1.8 if not OPTS["paper"] else 1.2, ls="none", label="desired (from run.json)")
    if desired is not None:
        last = "last row"
    elif status == "converged":
        last = "last row = desired (converged)"
    elif status:
        last = f"last row ({status})"
    else:  # no run.json: the trace alone does not say whether it converged
        last = "last row (= desired if converged)"
    handles = [plt.Line2D([], [], marker="o", mfc="white", color="0.2", ls="none", label="start"),
               plt.Line2D([], [], marker="s", color="0.2", ls="none", label=last)]
    ax.legend(handles=ax.get_legend_handles_labels()[0] + handles, fontsize=7 if not OPTS["paper"] else 6,
              loc="best")
    ax.set_xlabel("u (px)")
    ax.set_ylabel("v (px)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.invert_yaxis()
    title(ax, f"Image-plane trajectories{more}: {head}")
    save(fig, out, "image_plane", fmt, written)

    # Feature error, log scale.
    fig, (a1, a2) = subplots((8.4, 3.3), (3.5, 1.9), ncols=2)
    a1.semilogy(t, col("error_norm"), **series(0, rows))
    a1.set_ylabel(r"$\Vert e\Vert$ (normalized)")
    a2.semilogy(t, col("error_norm_px"), **series(1, rows), label="measured")
    if "true_error_norm_px" in cols:
        a2.semilogy(t, col("true_error_norm_px"), **series(2, rows), label="true (no pixel noise)")
    a2.set_ylabel(r"$\Vert e\Vert$ (px)")
    a2.legend()
    for a in (a1, a2):
        a.set_xlabel("time (s)")
    title(fig, f"Feature error: {head}")
    save(fig, out, "error", fmt, written)

    # Velocities.
    fig, (a1, a2) = subplots((8.4, 3.3), (3.5, 1.9), ncols=2, sharex=True)
    for j, (c, lab) in enumerate([("vx", "$v_x$"), ("vy", "$v_y$"), ("vz", "$v_z$")]):
        a1.plot(t, col(c), **series(j, rows), label=lab)
    for j, (c, lab) in enumerate([("wx", r"$\omega_x$"), ("wy", r"$\omega_y$"), ("wz", r"$\omega_z$")]):
        a2.plot(t, col(c), **series(j, rows), label=lab)
    a1.set_ylabel("translation (m/s)")
    a2.set_ylabel("rotation (rad/s)")
    for a in (a1, a2):
        a.set_xlabel("time (s)")
        a.legend()
    title(fig, f"Camera velocity, camera frame: {head}")
    save(fig, out, "velocity", fmt, written)

    # Camera path in the object frame: oMc = cMo^-1, position -R^T t.
    T = np.stack([col("tx"), col("ty"), col("tz")], axis=1)
    TU = np.stack([col("tux"), col("tuy"), col("tuz")], axis=1)
    pos = np.array([camera_position(tt, tu) for tt, tu in zip(T, TU)])
    fig = plt.figure(figsize=figsize((5.4, 4.6), (3.5, 3.2)))
    ax = fig.add_subplot(projection="3d")
    ax.plot(pos[:, 0], pos[:, 1], pos[:, 2], color=COLORS[1], label="camera")
    ax.scatter(*pos[0], marker="o", color=COLORS[1], facecolors="white", s=30, label="start")
    ax.scatter(*pos[-1], marker="s", color=COLORS[1], s=30, label="last row")
    pts = resolved.get("points")
    try:
        P = np.asarray(pts, dtype=float).reshape(-1, 3) if isinstance(pts, list) else None
    except (TypeError, ValueError):
        P = None
    if P is not None:
        ax.scatter(P[:, 0], P[:, 1], P[:, 2], marker="x", color="0.1", s=30, label="object points")
    else:
        P = np.zeros((1, 3))
        ax.scatter([0], [0], [0], marker="+", color="0.1", s=40, label="object origin")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.legend(fontsize=7 if not OPTS["paper"] else 6)
    title(ax, f"Camera position in the object frame: {head}")
    save(fig, out, "camera_path", fmt, written)

    # Depths: true, estimated and its +-2 sigma band, one panel per point.
    ncol = min(shown, 4 if not OPTS["paper"] else 2)
    nrow = math.ceil(shown / ncol)
    fig, axs = subplots((2.6 * ncol + 0.6, 2.3 * nrow + 0.5), (3.5, 1.35 * nrow + 0.3), nrows=nrow, ncols=ncol,
                        sharex=True, squeeze=False)
    for i in range(shown):
        a = axs[i // ncol][i % ncol]
        z, zh, zs = col(f"z_{i}"), col(f"zhat_{i}"), col(f"zstd_{i}")
        a.plot(t, z, **series(0, rows), label="true z")
        a.plot(t, zh, **series(2, rows), label="estimated")
        # The limits follow the depths; a wide early band (a vague prior) is cut, not followed.
        lo_, hi_ = np.nanmin(np.concatenate([z, zh])), np.nanmax(np.concatenate([z, zh]))
        pad = max(hi_ - lo_, 0.02 * abs(hi_), 1e-9)
        a.set_ylim(lo_ - 0.3 * pad, hi_ + 0.3 * pad)
        if np.isfinite(zs).any():
            a.fill_between(t, zh - 2 * zs, zh + 2 * zs, color=COLORS[2], alpha=0.18, hatch="///",
                           edgecolor=COLORS[2], linewidth=0, label="±2σ")
        panel(a, f"point {i}")
        if i % ncol == 0:
            a.set_ylabel("depth (m)")
        if i // ncol == nrow - 1:
            a.set_xlabel("time (s)")
    for k in range(shown, nrow * ncol):
        axs[k // ncol][k % ncol].set_visible(False)
    axs[0][0].legend()
    title(fig, f"Depth{more}: {head}")
    save(fig, out, "depth", fmt, written)

    # Condition number of the L_hat the law used (a trace without cond_L gets none).
    if "cond_L" in cols:
        c = col("cond_L")
        fig, ax = subplots((5.6, 3.3), (3.5, 2.2))
        ax.semilogy(t, np.where(np.isfinite(c), c, np.nan), **series(1, rows))
        if np.isinf(c).any():
            ax.plot(t[np.isinf(c)], np.full(np.isinf(c).sum(), np.nanmax(c[np.isfinite(c)], initial=1)), "v",
                    color=COLORS[2], label="rank-deficient (inf)")
            ax.legend()
        ax.set_xlabel("time (s)")
        ax.set_ylabel(r"cond$(\hat L) = \sigma_{\max} / \sigma_{\min}$")
        title(ax, f"Condition number of the interaction matrix: {head}")
        save(fig, out, "condition", fmt, written)

    # The active-estimation columns of the trial.
    if "excitation" in cols:
        ex = col("excitation")
        nv = col("null_velocity_norm") if "null_velocity_norm" in cols else None
        two = nv is not None and np.nanmax(np.abs(nv), initial=0) > 0
        fig, axs = subplots((8.4 if two else 5.6, 3.3), (3.5, 1.9 if two else 2.2), ncols=2 if two else 1,
                            squeeze=False)
        a = axs[0][0]
        pos_ex = ex > 0
        if pos_ex.any():
            a.semilogy(t[pos_ex], ex[pos_ex], **series(0, int(pos_ex.sum())))
        a.set_xlabel("time (s)")
        a.set_ylabel(r"$\mathrm{min}_i\,\Vert \Omega_i(v)\Vert^2$ (m²/s²)")
        if two:
            panel(a, "depth excitation")
            axs[0][1].plot(t, nv, **series(1, rows))
            axs[0][1].set_xlabel("time (s)")
            axs[0][1].set_ylabel(r"$\Vert z\Vert$ (m/s)")
            panel(axs[0][1], "active null-space twist")
        title(fig, f"Depth excitation of the commanded twist: {head}")
        save(fig, out, "excitation", fmt, written)

    # The estimator's extra per-point columns (ess_i, nis_i, excitation_i, flow_px_i, ...).
    families = []
    for h in header:
        m = PER_POINT.match(h)
        if m and m.group(1) not in SPEC_PER_POINT and m.group(1) not in families:
            families.append(m.group(1))
    est = resolved.get("estimator") if isinstance(resolved.get("estimator"), dict) else {}
    # One panel per point, as for the depths: these series are noisy and would hide each other.
    for fam in families:
        vals = [col(f"{fam}_{i}") for i in range(shown) if f"{fam}_{i}" in cols]
        if not vals:
            continue
        ylabel = FAMILY_LABELS.get(fam, fam)
        band = None
        if fam == "ess":
            # run.json's resolved config holds the keys as written: a gpf without "particles" has the default.
            particles = est.get("particles", GPF_DEFAULT_PARTICLES if est.get("type") == "gpf" else None)
            if isinstance(particles, (int, float)) and particles > 0:  # the fraction of M the update kept
                vals = [v / particles for v in vals]
                ylabel = f"ESS / M (M = {int(particles)})"
            else:
                ylabel = "ESS (particles)"
        if fam == "nis":  # per point, of a 2-D pixel innovation: chi-square with 2 dof
            band = chi2_band(2)
            ylabel = "NIS (2 dof)"
        finite = np.concatenate([v[np.isfinite(v)] for v in vals])
        wide = finite.size > 0 and (finite > 0).all() and finite.max() > 100 * finite.min()
        nc = min(len(vals), 4 if not OPTS["paper"] else 2)
        nr = math.ceil(len(vals) / nc)
        fig, axs = subplots((2.6 * nc + 0.6, 2.1 * nr + 0.5), (3.5, 1.3 * nr + 0.3), nrows=nr, ncols=nc,
                            sharex=True, sharey=True, squeeze=False)
        for i, v in enumerate(vals):
            a = axs[i // nc][i % nc]
            a.plot(t, v, color=COLORS[1], linewidth=0.8)
            if band:
                a.axhspan(*band, color=COLORS[3], alpha=0.15, linewidth=0,
                          label=f"95 % χ²(2): [{band[0]:.2g}, {band[1]:.3g}]")
                for y in band:
                    a.axhline(y, color=COLORS[3], linestyle="--", linewidth=0.7)
                fv = v[np.isfinite(v)]
                if fv.size:
                    inside = np.mean((fv >= band[0]) & (fv <= band[1]))
                    a.text(0.98, 0.97, f"{100 * inside:.0f} % inside", transform=a.transAxes, ha="right",
                           va="top", fontsize=plt.rcParams["legend.fontsize"],
                           bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.85))
                a.set_yscale("log")  # a chi-square variable spans decades below its mean
            elif wide:
                a.set_yscale("log")
            panel(a, f"point {i}")
            if i % nc == 0:
                a.set_ylabel(ylabel)
            if i // nc == nr - 1:
                a.set_xlabel("time (s)")
        if band:
            axs[0][0].legend(loc="lower left")
        for k in range(len(vals), nr * nc):
            axs[k // nc][k % nc].set_visible(False)
        title(fig, f"Estimator column {fam}_i{more}: {head}")
        save(fig, out, f"estimator_{safe(fam)}", fmt, written)


def safe(name):
    return re.sub(r"[^A-Za-z0-9_.-]", "_", name)


# ---------------------------------------------------------------- mc

def wilson(k, n, z=1.959963984540054):
    """95 % Wilson score interval of k successes in n (as experiment/records/stats.cpp)."""
    if n == 0:
        return math.nan, math.nan
    p = k / n
    den = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return max(0.0, centre - half), min(1.0, centre + half)


def hist_bins(values, n=30):
    """Linear bins, or log-spaced ones when the positive values span more than two decades.
    Returns (bins, log)."""
    v = np.asarray([x for x in values if np.isfinite(x)], dtype=float)
    if v.size == 0:
        return 1, False
    lo, hi = v.min(), v.max()
    pos = v[v > 0]
    if pos.size and pos.max() > 100 * pos.min():
        return np.geomspace(pos.min(), pos.max() * 1.0001, n + 1), True
    if hi == lo:
        return np.array([lo - 0.5, hi + 0.5]), False
    # Integers (iterations) get whole-number bins so no bin falls between two values.
    if np.all(v == np.round(v)) and hi - lo < 4 * n:
        return np.arange(lo - 0.5, hi + 1.5), False
    return np.linspace(lo, hi, n + 1), False


def histogram(ax, groups, xlabel):
    """Histograms of [(label, values)] with shared bins, stepped and hatched so they overlap readably."""
    allv = [x for _, v in groups for x in v]
    bins, log = hist_bins(allv)
    zeros = sum(1 for x in allv if x == 0) if log else 0
    for i, (label, v) in enumerate(groups):
        vals = [x for x in v if np.isfinite(x) and (not log or x > 0)]
        if not vals:
            continue
        st = series(i)
        ax.hist(vals, bins=bins, histtype="stepfilled" if len(groups) == 1 else "step", color=st["color"],
                alpha=0.35 if len(groups) == 1 else 1, linestyle=st["linestyle"], linewidth=1.4,
                hatch=HATCHES[i % len(HATCHES)] if len(groups) == 1 else None, edgecolor=st["color"], label=label)
    if log:
        ax.set_xscale("log")
    ax.set_xlabel(xlabel + (" (log bins)" if log else ""))
    ax.set_ylabel("trials")
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    if not any(np.isfinite(x) for x in allv):
        ax.text(0.5, 0.5, "no trials to show", transform=ax.transAxes, ha="center", va="center")
    if zeros:
        ax.text(0.98, 0.95, f"{zeros} trials at exactly 0 (not shown)", transform=ax.transAxes, ha="right",
                va="top", fontsize=7)
    if len(groups) > 1:
        ax.legend()


def trial_order(path):
    """The trial number of traces/trial_NNNNN.csv or traces/cell_CCC_trial_NNNNN.csv."""
    return int(path.stem.rsplit("_", 1)[1])


class Category:
    """The trials of one category of a comparison (an mc, a sweep cell, a batch member):
    what its box plots, success point and trace band are drawn from."""

    def __init__(self, label, cols, idx=None, traces=()):
        pick = (lambda c: [cols[c][j] for j in idx]) if idx is not None else (lambda c: cols[c])  # noqa: E731
        self.label = label
        self.status = pick("status")
        decided = np.array([s in DECIDED for s in self.status], dtype=bool)
        conv = np.array([s == "converged" for s in self.status], dtype=bool)
        it = floats(pick("iterations"))
        de = floats(pick("depth_error_pct_mean"))
        self.iterations = it[conv & np.isfinite(it)]
        self.depth_error = de[decided & np.isfinite(de)]  # as summary.json's final_depth_error_pct
        st = floats(pick("depth_settle_5pct")) if "depth_settle_5pct" in cols else np.array([])
        self.settle = st[decided & np.isfinite(st)] if st.size else st
        self.k = int(conv.sum())
        self.n = int(decided.sum())
        self.lo, self.hi = wilson(self.k, self.n)
        self.traces = list(traces)


def mc_category(d, label):
    _, cols = read_table(d / "trials.csv")
    require_columns(d / "trials.csv", cols, ["status", "iterations", "depth_error_pct_mean"],
                    "the trials of ibvs mc")
    traces = sorted((d / "traces").glob("trial_*.csv"), key=trial_order) if (d / "traces").is_dir() else []
    return Category(label, cols, traces=traces)


def plot_mc(d, out, fmt, written):
    _, cols = read_table(d / "trials.csv")
    require_columns(d / "trials.csv", cols, ["status", "iterations", "depth_error_pct_mean"],
                    "the trials of ibvs mc")
    summary = read_json(d / "summary.json") or {}
    name = summary.get("name") or d.name
    status = cols["status"]
    counts = {s: status.count(s) for s in STATUSES}
    for s in set(status) - set(STATUSES):
        counts[s] = status.count(s)
    n = sum(counts[s] for s in DECIDED)
    k = counts["converged"]
    lo, hi = wilson(k, n)
    ci = summary.get("success_rate_ci95")
    if isinstance(ci, list) and len(ci) == 2 and summary.get("trials_decided") == n and summary.get("successes") == k:
        lo, hi = ci  # the program's own figures (the same formula)

    # Outcome counts, then the success rate as one bar with its interval (a lone dot says little).
    fig, (a1, a2) = subplots((8.4, 3.3), (3.5, 2.2), ncols=2, gridspec_kw={"width_ratios": [2.4, 1]})
    shown = [s for s in counts if counts[s] > 0] or ["converged"]
    for i, s in enumerate(shown):
        a1.bar(i, counts[s], color=COLORS[i % len(COLORS)], alpha=0.55, hatch=HATCHES[i % len(HATCHES)],
               edgecolor="black", linewidth=0.8)
        a1.text(i, counts[s], str(counts[s]), ha="center", va="bottom", fontsize=plt.rcParams["legend.fontsize"])
    a1.set_xticks(range(len(shown)))
    a1.set_xticklabels([s.replace("_", " ") for s in shown], rotation=20, ha="right",
                       fontsize=plt.rcParams["legend.fontsize"])
    a1.set_ylabel("trials")
    panel(a1, f"outcomes of {len(status)} trials")
    if n:
        p = 100 * k / n
        a2.bar(0, p, width=0.6, color=COLORS[3], alpha=0.45, hatch="//", edgecolor="black", linewidth=0.8)
        a2.errorbar([0], [p], yerr=[[max(0.0, p - 100 * lo)], [max(0.0, 100 * hi - p)]], color="black", capsize=6, linewidth=1.2)
        a2.text(0, 4, f"{p:.1f} %\n[{100 * lo:.1f}, {100 * hi:.1f}]", ha="center", va="bottom",
                fontsize=plt.rcParams["legend.fontsize"],
                bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="none", alpha=0.8))
    else:
        a2.text(0, 50, "no decided\ntrial", ha="center", va="center")
    a2.set_xlim(-0.6, 0.6)
    a2.set_xticks([0])
    a2.set_xticklabels([f"{k} of {n}"], fontsize=plt.rcParams["legend.fontsize"])
    a2.set_ylim(0, 103)
    a2.set_ylabel("success rate (%)")
    panel(a2, "95 % Wilson interval")
    title(fig, f"Outcomes and success rate: {name}, {len(status)} trials")
    save(fig, out, "success_rate", fmt, written)

    it = floats(cols["iterations"])
    conv = np.array([s == "converged" for s in status])
    fig, ax = subplots((5.6, 3.4), (3.5, 2.3))
    histogram(ax, [("converged", list(it[conv]))], "iterations to converge")
    title(ax, f"Iterations to converge, {int(conv.sum())} converged trials: {name}")
    save(fig, out, "iterations", fmt, written)

    de = floats(cols["depth_error_pct_mean"])
    fig, ax = subplots((5.6, 3.4), (3.5, 2.3))
    histogram(ax, [("all trials", list(de[np.isfinite(de)]))], "final depth error, mean over the points (%)")
    title(ax, f"Final depth error, {int(np.isfinite(de).sum())} trials: {name}")
    save(fig, out, "depth_error", fmt, written)

    if (d / "traces").is_dir():
        plot_traces(d, out, fmt, written, name)
        cat = mc_category(d, name)
        if cat.traces:
            plot_trace_bands([cat], out, fmt, written, name)


MAX_TRACES = 200  # the traces figures read this many per category at most (the first ones)


def plot_traces(d, out, fmt, written, name):
    """mc --traces: the pixel error of every trial's trace, one thin line each (status by style)."""
    files = sorted((d / "traces").glob("trial_*.csv"), key=trial_order)
    if not files:
        return
    _, tcols = read_table(d / "trials.csv")
    status = dict(zip(tcols.get("trial", []), tcols.get("status", [])))
    fig, ax = subplots((6.4, 3.8), (3.5, 2.4))
    styles = {}
    for f in files[:MAX_TRACES]:
        _, c = read_table(f, keep=lambda h: h in ("time", "error_norm_px"))
        if not c.get("time"):
            continue
        st = status.get(str(trial_order(f)), "unknown")
        if st not in styles:
            styles[st] = series(len(styles))
        ax.semilogy(floats(c["time"]), floats(c["error_norm_px"]), color=styles[st]["color"],
                    linestyle=styles[st]["linestyle"], linewidth=0.7, alpha=0.6)
    ax.legend(handles=[plt.Line2D([], [], color=v["color"], linestyle=v["linestyle"], label=k.replace("_", " "))
                       for k, v in styles.items()])
    ax.set_xlabel("time (s)")
    ax.set_ylabel(r"$\Vert e\Vert$ (px)")
    more = f" (first {MAX_TRACES} of {len(files)})" if len(files) > MAX_TRACES else ""
    title(ax, f"Feature error of each trial's trace{more}: {name}")
    save(fig, out, "traces_error", fmt, written)


def trace_curves(files):
    """(depth error %, feature error px) per iteration of each trace, each as an array; a trace
    that stopped early holds its last row's value to the longest one's end."""
    keep = lambda h: h in ("error_norm_px",) or (PER_POINT.match(h) and PER_POINT.match(h).group(1) in ("z", "zhat"))  # noqa: E731
    depth, feat = [], []
    for f in files[:MAX_TRACES]:
        header, c = read_table(f, keep=keep)
        if not c.get("error_norm_px"):
            continue
        n = sum(1 for h in header if h.startswith("z_") and h[2:].isdigit())
        depth.append(depth_error_rows(c, n))
        feat.append(floats(c["error_norm_px"]))
    if not feat:
        return None

    def stack(curves):
        length = max(len(v) for v in curves)
        return np.stack([np.concatenate([v, np.full(length - len(v), v[-1])]) for v in curves])

    return stack(depth), stack(feat)


def plot_trace_bands(cats, out, fmt, written, head, legend_title=None, styles=None):
    """The median and the 10-90 % band over the trials of each category, against iteration:
    depth error and feature error, one curve per category (a sweep cell, an mc, a member)."""
    styles = styles or [None] * len(cats)
    curves = [(c, trace_curves(c.traces), st) for c, st in zip(cats, styles) if c.traces]
    curves = [(c, v, st) for c, v, st in curves if v is not None]
    if not curves:
        return
    below = len(curves) > 3  # a long legend goes below the panels, where it hides no curve
    ncol = 2 if len(curves) < 9 or OPTS["paper"] else 3
    if below:
        rows = math.ceil(len(curves) / ncol) + 1
        w, h = figsize((8.4, 3.5), (3.5, 2.0))
        per_row = 0.16 if OPTS["paper"] else 0.19
        fig, m = plt.subplot_mosaic([["a", "b"], ["l", "l"]], figsize=(w, h + per_row * rows),
                                    gridspec_kw={"height_ratios": [h, per_row * rows]})
        a1, a2, lax = m["a"], m["b"], m["l"]
        lax.axis("off")
    else:
        fig, (a1, a2) = subplots((8.4, 3.5), (3.5, 2.0), ncols=2)
    bands = len(curves) <= 8  # more shaded bands would hide each other: medians only
    for i, (c, (depth, feat), style) in enumerate(curves):
        st = {**(style or series(i)), "markevery": max(1, depth.shape[1] // 10)}
        for ax, m in ((a1, depth), (a2, feat)):
            k = np.arange(m.shape[1])
            with np.errstate(invalid="ignore"), warnings_off():
                q10, q50, q90 = np.nanpercentile(m, [10, 50, 90], axis=0)
            ax.plot(k, q50, **st, label=f"{c.label} ({m.shape[0]})" if ax is a1 else None)
            if bands:
                ax.fill_between(k, q10, q90, color=st["color"], alpha=0.15, linewidth=0)
    for ax, lab in ((a1, "depth error (%)"), (a2, r"$\Vert e\Vert$ (px)")):
        ax.set_xlabel("iteration")
        ax.set_ylabel(lab)
        v = np.concatenate([ln.get_ydata() for ln in ax.get_lines()]) if ax.get_lines() else np.array([])
        v = v[np.isfinite(v) & (v > 0)]
        if v.size and v.max() > 100 * v.min():
            ax.set_yscale("log")
    small = plt.rcParams["legend.fontsize"]
    legend_title = f"{legend_title} (trials)" if legend_title else "(trials)"
    if below:
        lax.legend(handles=a1.get_lines(), title=legend_title, title_fontsize=small, loc="center", ncol=ncol,
                   fontsize=small - 0.5, frameon=False)
    else:
        a1.legend(title=legend_title, title_fontsize=small)
    panel(a1, "median" + (", 10-90 % band" if bands else ""))
    panel(a2, "median" + (", 10-90 % band" if bands else ""))
    title(fig, f"Depth and feature error over the trials' traces: {head}")
    save(fig, out, "traces_band", fmt, written)


class warnings_off:
    """All-NaN columns (no trace reached that row) are expected: no RuntimeWarning on stderr."""

    def __enter__(self):
        import warnings
        self._c = warnings.catch_warnings()
        self._c.__enter__()
        warnings.simplefilter("ignore", RuntimeWarning)

    def __exit__(self, *exc):
        return self._c.__exit__(*exc)


# ---------------------------------------------------------------- comparisons

def box_positions(n_hues):
    """x of the box of hue h in category c, and the boxes' width."""
    width = 0.8 / n_hues
    return lambda c, h: c + (h - (n_hues - 1) / 2) * width, width * 0.82


def plot_compare(cells, cat_labels, hue_labels, xlabel, hue_title, out, fmt, written, head):
    """Box plots of final depth error, iterations to converge and depth settling, and the success
    rate with its Wilson interval as points, per category on x (one box per hue in each).
    cells: [(category index, hue index, Category)]."""
    H = max(1, len(hue_labels))
    pos, width = box_positions(H)
    colour_of = (lambda c, h: h) if H > 1 else (lambda c, h: c)  # noqa: E731
    small = plt.rcParams["legend.fontsize"]
    long_labels = sum(len(t) for t in cat_labels) > 40 or len(cat_labels) > 6

    def axis(ax, ylabel):
        ax.set_xticks(range(len(cat_labels)))
        ax.set_xticklabels(cat_labels, rotation=25 if long_labels else 0, ha="right" if long_labels else "center")
        ax.set_xlim(-0.6, len(cat_labels) - 0.4)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.grid(axis="x", visible=False)
        if H > 1:
            ax.legend(handles=[plt.Rectangle((0, 0), 1, 1, facecolor=COLORS[h % len(COLORS)], alpha=0.45,
                                             hatch=HATCHES[h % len(HATCHES)], edgecolor="black", linewidth=0.6,
                                             label=lab) for h, lab in enumerate(hue_labels)],
                      title=hue_title, title_fontsize=small)

    def boxes(name, attr, ylabel, what):
        data = [(c, h, getattr(cat, attr)) for c, h, cat in cells]
        allv = np.concatenate([v for _, _, v in data]) if data else np.array([])
        if attr == "settle" and allv.size == 0:
            return  # no trial settled anywhere (or a trials.csv without the column): no figure
        pos_v = allv[allv > 0]
        log = pos_v.size > 0 and pos_v.max() > 100 * pos_v.min()
        fig, ax = subplots((min(8.4, max(5.6, 0.55 * len(cells) + 2)), 3.6), (3.5, 2.4))
        for c, h, v in data:
            x = pos(c, h)
            shown = v[v > 0] if log else v
            k = colour_of(c, h)
            if shown.size:
                b = ax.boxplot([shown], positions=[x], widths=width, patch_artist=True, manage_ticks=False,
                               medianprops=dict(color="black", linewidth=1.2),
                               flierprops=dict(marker="o", markersize=2.5, markerfacecolor="none",
                                               markeredgecolor="0.3", alpha=0.7),
                               boxprops=dict(linewidth=0.8), whiskerprops=dict(linewidth=0.8),
                               capprops=dict(linewidth=0.8))
                for patch in b["boxes"]:
                    patch.set_facecolor(COLORS[k % len(COLORS)])
                    patch.set_alpha(0.5)
                    patch.set_hatch(HATCHES[k % len(HATCHES)])
            note = []
            if log and v.size > shown.size:
                note.append(f"{v.size - shown.size} at 0")
            if not v.size:
                note.append("none")
            if note:
                ax.text(x, 0.01, "\n".join(note), transform=ax.get_xaxis_transform(), ha="center", va="bottom",
                        fontsize=small - 1, rotation=90 if H > 3 else 0)
        if log:
            ax.set_yscale("log")
        elif allv.size and allv.min() >= 0:  # counts and errors are never negative: no axis below 0
            lo, hi = ax.get_ylim()
            top = hi if allv.max() > 0 else 1.0
            ax.set_ylim(max(lo, -0.03 * top), top)
        axis(ax, ylabel)
        title(ax, f"{what}: {head}")
        save(fig, out, name, fmt, written)

    # Success rate: points with their Wilson interval, nothing joining the categories.
    fig, ax = subplots((min(8.4, max(5.6, 0.55 * len(cells) + 2)), 3.6), (3.5, 2.4))
    for c, h, cat in cells:
        if not cat.n:
            ax.text(pos(c, h), 50, "no decided trial", ha="center", va="center", rotation=90, fontsize=small)
            continue
        p = 100 * cat.k / cat.n
        st = series(colour_of(c, h))
        ax.errorbar([pos(c, h)], [p], yerr=[[max(0.0, p - 100 * cat.lo)], [max(0.0, 100 * cat.hi - p)]], color=st["color"],
                    marker=st["marker"], linestyle="none", capsize=3, markersize=plt.rcParams["lines.markersize"] + 1)
        if len(cells) <= 8:
            ax.annotate(f"{p:.0f} %", (pos(c, h), p), xytext=(4, 0), textcoords="offset points", va="center",
                        fontsize=small - 0.5)
    ax.set_ylim(-3, 103)
    axis(ax, "success rate (%)")
    ax.text(0.01, 0.01, "bars: 95 % Wilson interval", transform=ax.transAxes, fontsize=small - 0.5, va="bottom")
    if H > 1:  # markers too, as the points have no boxes
        ax.legend(handles=[plt.Line2D([], [], **{**series(h), "linestyle": "none"}, label=lab)
                           for h, lab in enumerate(hue_labels)], title=hue_title, title_fontsize=small)
    title(ax, f"Success rate: {head}")
    save(fig, out, "compare_success_rate", fmt, written)

    boxes("compare_iterations", "iterations", "iterations to converge", "Iterations to converge (converged trials)")
    boxes("compare_depth_error", "depth_error", "final depth error (%)",
          "Final depth error, mean over the points (decided trials)")
    boxes("compare_depth_settle", "settle", "iterations until the depth\nerror stays below 5 %",
          "Depth settling (trials that settled)")


# ---------------------------------------------------------------- sweep

def short_value(key, text):
    """A legend-sized form of a swept value (an estimator object becomes its type and keys)."""
    try:
        v = json.loads(text)
    except ValueError:
        return text
    if isinstance(v, dict):
        extra = ", ".join(f"{a}={b}" for a, b in v.items() if a != "type")
        return str(v.get("type", text)) + (f" ({extra})" if extra else "")
    return v if isinstance(v, str) else text


# Axis labels of the keys swept most; other keys get their name and the unit their
# description in the config schema ends with (share/schema/config.schema.json).
KEY_LABELS = {
    "estimator": "estimator",
    "estimator.type": "estimator",
    "estimator.particles": "particles M",
    "noise.pixel_sigma": "pixel noise σ (px)",
    "noise.outlier_probability": "outlier probability",
    "monte_carlo.initial_rotation_sigma_deg": "initial rotation spread σ (deg)",
    "monte_carlo.initial_translation_sigma": "initial translation spread σ (m)",
    "control.gain": "gain λ",
    "control.dt": "control period (s)",
}
UNIT = re.compile(r",\s*(m|px|s|deg|m/s|deg/s|rad|rad/s|m\^2/s\^2|1/m\^2|metres|degrees)(?:[.;,)]|$)")
UNIT_TEXT = {"metres": "m", "degrees": "deg", "m^2/s^2": "m²/s²", "1/m^2": "1/m²"}
_SCHEMA = {}


def schema_descriptions():
    """{key path: description} from the config schema beside this script (empty when absent)."""
    if "d" in _SCHEMA:
        return _SCHEMA["d"]
    out = {}

    def walk(node, path):
        if not isinstance(node, dict):
            return
        if path and "description" in node:
            out.setdefault(path, node["description"])
        for k, v in (node.get("properties") or {}).items():
            walk(v, f"{path}.{k}" if path else k)
        for k in ("allOf", "oneOf", "anyOf"):
            for v in node.get(k) or []:
                walk(v, path)
        for k in ("if", "then", "else"):
            walk(node.get(k), path)

    here = pathlib.Path(__file__).resolve().parent
    walk(read_json(here.parent / "schema" / "config.schema.json") or {}, "")
    _SCHEMA["d"] = out
    return out


def key_label(key):
    """'initial rotation spread σ (deg)' for monte_carlo.initial_rotation_sigma_deg: words and unit."""
    if key in KEY_LABELS:
        return KEY_LABELS[key]
    name, unit = key.rsplit(".", 1)[-1], None
    for suffix, u in (("_deg", "deg"), ("_px", "px"), ("_rel", None)):
        if name.endswith(suffix):
            name, unit = name[:-len(suffix)], u
    if unit is None:
        m = UNIT.search(schema_descriptions().get(key, ""))
        if m:
            unit = UNIT_TEXT.get(m.group(1), m.group(1))
    words = " ".join("σ" if w == "sigma" else w for w in name.split("_"))
    return f"{words} ({unit})" if unit else words


def value_text(key, text):
    return short_value(key, text)


def spans_decades(values):
    v = np.asarray(values, dtype=float)
    return v.size > 1 and (v > 0).all() and v.max() >= 10 * v.min()


def plot_sweep(d, out, fmt, written, x=None):
    header, cols = read_table(d / "sweep.csv")
    summary = read_json(d / "summary.json") or {}
    require_columns(d / "sweep.csv", cols, ["cell", "estimator_type"], "the cells of ibvs sweep")
    axes = [a.get("key") for a in summary.get("axes", []) if isinstance(a, dict) and a.get("key") in cols]
    if not axes:  # the columns between cell and estimator_type
        axes = header[header.index("cell") + 1:header.index("estimator_type")]
    if not axes:
        raise ValueError(f"{d / 'sweep.csv'}: no swept axis")
    numeric = [a for a in axes if all(np.isfinite(number(v)) for v in cols[a])]
    categorical = [a for a in axes if a not in numeric]
    if x is not None and x not in axes:
        raise NotAResult(f"--x {x} is not an axis of this sweep ({', '.join(axes)})")
    name = summary.get("name") or d.name
    per_cell = cols["trials"][0] if "trials" in cols and len(set(cols["trials"])) == 1 else None
    head = f"{name}, {per_cell} trials per cell" if per_cell else name
    ncell = len(cols["cell"])

    def cell_label(c, keys):  # the values only: the legend's title names the keys
        return ", ".join(value_text(a, cols[a][c]) for a in keys)

    # Numeric axes: lines against the axis (x: --x when numeric, else the first), one per
    # combination of the other axes.
    if numeric:
        lx = x if x in numeric else numeric[0]
        others = [a for a in axes if a != lx]
        plot_sweep_lines(cols, lx, others, out, fmt, written, head)

    # Categorical axes (estimators): box plots per category of the trials themselves.
    trials_path = d / "trials.csv"
    tcols = None
    if trials_path.is_file():
        _, tcols = read_table(trials_path)
        require_columns(trials_path, tcols, ["cell", "status", "iterations", "depth_error_pct_mean"],
                        "the trials of ibvs sweep")
    by_cell = {}
    if tcols is not None:
        for j, c in enumerate(tcols["cell"]):
            by_cell.setdefault(c, []).append(j)
    traces = {}
    if (d / "traces").is_dir():
        for f in sorted((d / "traces").glob("cell_*_trial_*.csv"), key=trial_order):
            traces.setdefault(str(int(f.stem.split("_")[1])), []).append(f)
    cats = [Category(cell_label(c, axes), tcols, by_cell.get(cols["cell"][c], []),
                     traces.get(str(int(number(cols["cell"][c]))), [])) if tcols is not None else None
            for c in range(ncell)]
    styles = None
    if categorical and tcols is not None:
        cx = x if x in categorical else categorical[0]
        rest = [a for a in axes if a != cx]
        cat_values = list(dict.fromkeys(cols[cx]))
        hue_values = list(dict.fromkeys(tuple(cols[a][c] for a in rest) for c in range(ncell)))
        cells = [(cat_values.index(cols[cx][c]), hue_values.index(tuple(cols[a][c] for a in rest)), cats[c])
                 for c in range(ncell)]
        hue_labels = [", ".join(value_text(a, v) for a, v in zip(rest, hv)) for hv in hue_values] if rest else []
        plot_compare(cells, [value_text(cx, v) for v in cat_values], hue_labels, key_label(cx),
                     ", ".join(key_label(a) for a in rest), out, fmt, written, head)
        # The trace curves of a cell: the colour of its category, the dash pattern of its hue.
        styles = [{"color": COLORS[c % len(COLORS)], "linestyle": LINESTYLES[h % len(LINESTYLES)],
                   "marker": MARKERS[h % len(MARKERS)]} for c, h, _ in cells]
    if tcols is not None and any(c.traces for c in cats):
        plot_trace_bands(cats, out, fmt, written, head, legend_title=", ".join(key_label(a) for a in axes),
                         styles=styles)


def plot_sweep_lines(cols, x, others, out, fmt, written, head):
    """success_rate, iterations, depth_error of each cell against the numeric axis x."""
    ncell = len(cols["cell"])
    xs = [number(v) for v in cols[x]]
    def line_label(c):  # "gpf, pixel noise σ = 0.5 px": the legend needs no title beside median / p90
        parts = []
        for a in others:
            if not all(np.isfinite(number(v)) for v in cols[a]):  # a category: its value says it
                parts.append(value_text(a, cols[a][c]))
                continue
            m = re.fullmatch(r"(.*?) \((.*)\)", key_label(a))
            parts.append(f"{m.group(1)} = {cols[a][c]} {m.group(2)}" if m else f"{key_label(a)} = {cols[a][c]}")
        return ", ".join(parts)

    lines = {}
    for c in range(ncell):
        lines.setdefault(line_label(c) if others else "", []).append(c)
    logx = spans_decades(sorted(set(xs)))
    # Interval bars of the lines at one x are set apart by a little (a factor on a log axis).
    distinct = sorted(set(xs))
    if logx:
        step = min((math.log(b / a) for a, b in zip(distinct, distinct[1:])), default=1.0)
    else:
        step = min((b - a for a, b in zip(distinct, distinct[1:])), default=1.0)
    dodge = 0.06 * step if len(lines) > 1 else 0.0

    def draw(ax, value, lo=None, hi=None, scale=1.0, dashed=None):
        for i, (label, cs) in enumerate(lines.items()):
            cs = sorted(cs, key=lambda c: xs[c])
            shift = (i - (len(lines) - 1) / 2) * dodge if lo else 0.0
            px = [xs[c] * math.exp(shift) if logx else xs[c] + shift for c in cs]
            py = [scale * number(cols[value][c]) for c in cs]
            st = series(i)
            kw = dict(color=st["color"], linestyle=st["linestyle"], marker=st["marker"], label=label or None)
            if lo:
                el = [max(0.0, y - scale * number(cols[lo][c])) for y, c in zip(py, cs)]
                eh = [max(0.0, scale * number(cols[hi][c]) - y) for y, c in zip(py, cs)]
                ax.errorbar(px, py, yerr=[el, eh], capsize=3, **kw)
            else:
                ax.plot(px, py, **kw)
            if dashed:
                ax.plot(px, [scale * number(cols[dashed][c]) for c in cs], color=st["color"], linestyle=":",
                        marker=st["marker"], mfc="white", alpha=0.8)
        ax.set_xlabel(key_label(x))
        if logx:
            ax.set_xscale("log")
            ax.set_xticks(distinct)  # the swept values themselves, not powers of ten only
            ax.xaxis.set_major_formatter(ScalarFormatter())
            ax.xaxis.set_minor_formatter(NullFormatter())
        handles = ax.get_legend_handles_labels()[0] if any(lines) else []
        if dashed:  # what the two line kinds are, beside which line is which
            handles = handles + [plt.Line2D([], [], color="0.3", marker="o", label="median"),
                                 plt.Line2D([], [], color="0.3", linestyle=":", marker="o", mfc="white",
                                            label="p90")]
        if handles:
            ax.legend(handles=handles)

    fig, ax = subplots((6.4, 4.0), (3.5, 2.5))
    draw(ax, "success_rate", "success_ci95_lo", "success_ci95_hi", scale=100)
    ax.set_ylim(-3, 103)
    ax.set_ylabel("success rate (%)")
    title(ax, f"Success rate with its 95 % Wilson interval: {head}")
    save(fig, out, "success_rate", fmt, written)

    fig, ax = subplots((6.4, 4.0), (3.5, 2.5))
    draw(ax, "iterations_median", dashed="iterations_p90")
    ax.set_ylabel("iterations to converge")
    title(ax, f"Iterations to converge (converged trials): {head}")
    save(fig, out, "iterations", fmt, written)

    fig, ax = subplots((6.4, 4.0), (3.5, 2.5))
    draw(ax, "depth_error_pct_median", dashed="depth_error_pct_p90")
    v = floats(cols["depth_error_pct_median"] + cols["depth_error_pct_p90"])
    v = v[np.isfinite(v)]
    if v.size and (v > 0).all() and v.max() > 100 * v.min():
        ax.set_yscale("log")
    ax.set_ylabel("final depth error (%)")
    title(ax, f"Final depth error, mean over the points: {head}")
    save(fig, out, "depth_error", fmt, written)


# ---------------------------------------------------------------- overlays of several results

def unique_labels(paths):
    """The folder names, with as many parent folders as it takes to tell them apart."""
    parts = [pathlib.Path(os.path.normpath(p)).parts for p in paths]
    for k in range(1, max(len(p) for p in parts) + 1):
        labels = ["/".join(p[-k:]) for p in parts]
        if len(set(labels)) == len(labels):
            return labels
    return [str(p) for p in paths]


def overlay_runs(items, out, fmt, written, head):
    """Several runs: the feature error and the depth error against time, one curve per run."""
    wide = len(items) > 5
    fig, ax = subplots((8.0 if wide else 6.4, 3.8), (3.5, 2.3))
    fig2, ax2 = subplots((8.0 if wide else 6.4, 3.8), (3.5, 2.3))
    for i, (label, d) in enumerate(items):
        header, c = read_table(d / "trace.csv", keep=lambda h: h in ("time", "error_norm_px") or (
            PER_POINT.match(h) and PER_POINT.match(h).group(1) in ("z", "zhat")))
        require_columns(d / "trace.csv", c, ["time", "error_norm_px", "z_0", "zhat_0"], "a trace of ibvs run")
        t = floats(c["time"])
        st = series(i, len(t))
        ax.semilogy(t, floats(c["error_norm_px"]), **st, label=label)
        n = sum(1 for h in header if h.startswith("z_") and h[2:].isdigit())
        de = depth_error_rows(c, n)
        ax2.plot(t, de, **st, label=label)
    for a, lab in ((ax, r"$\Vert e\Vert$ (px)"), (ax2, "depth error, mean over the points (%)")):
        a.set_xlabel("time (s)")
        a.set_ylabel(lab)
        if len(items) > 5:  # beside the axes, where it hides no curve
            a.legend(loc="upper left", bbox_to_anchor=(1.01, 1), ncol=1 if len(items) <= 16 else 2,
                     fontsize=plt.rcParams["legend.fontsize"] - 0.5)
        else:
            a.legend()
    v = np.concatenate([ln.get_ydata() for ln in ax2.get_lines()])
    v = v[np.isfinite(v) & (v > 0)]
    if v.size and v.max() > 100 * v.min():
        ax2.set_yscale("log")
    title(ax, f"Feature error: {head}")
    title(ax2, f"Depth error: {head}")
    save(fig, out, "error", fmt, written)
    save(fig2, out, "depth_error", fmt, written)


def study_categories(label, d):
    """An mc: one category; a sweep: one per cell."""
    if kind_of(d) == "mc":
        return [mc_category(d, label)]
    _, cols = read_table(d / "sweep.csv")
    _, tcols = read_table(d / "trials.csv")
    require_columns(d / "trials.csv", tcols, ["cell", "status", "iterations", "depth_error_pct_mean"],
                    "the trials of ibvs sweep")
    header = list(cols)
    axes = header[header.index("cell") + 1:header.index("estimator_type")] if "estimator_type" in cols else []
    out = []
    for c, cell in enumerate(cols["cell"]):
        idx = [j for j, v in enumerate(tcols["cell"]) if v == cell]
        traces = sorted((d / "traces").glob(f"cell_{int(number(cell)):03d}_trial_*.csv"), key=trial_order)
        values = ", ".join(value_text(a, cols[a][c]) for a in axes)
        out.append(Category(f"{label}: {values}" if values else f"{label}: cell {cell}", tcols, idx, traces))
    return out


def resolved_config(d):
    rec = read_json(d / ("run.json" if kind_of(d) == "run" else "manifest.json")) or {}
    return rec.get("resolved_config") if isinstance(rec.get("resolved_config"), dict) else None


def differing_keys(dirs):
    """The config keys (dotted) whose values differ between the folders' resolved configs."""
    def flat(v, p=""):
        if isinstance(v, dict) and not (p == "estimator"):  # an estimator is one value: its type and keys
            return {k2: v2 for k, x in v.items() for k2, v2 in flat(x, f"{p}.{k}" if p else k).items()}
        return {p: json.dumps(v, sort_keys=True)}
    cfgs = [resolved_config(d) for d in dirs]
    if any(c is None for c in cfgs):
        return []
    flats = [flat(c) for c in cfgs]
    keys = sorted(set().union(*flats))
    return [k for k in keys if k not in ("name", "sweep") and len({f.get(k) for f in flats}) > 1]


def compare_results(items, out, fmt, written, head):
    """Runs overlaid, studies compared: items [(label, folder)]; a folder of another kind is left out."""
    runs = [(lab, d) for lab, d in items if kind_of(d) == "run"]
    studies = [(lab, d) for lab, d in items if kind_of(d) in ("mc", "sweep")]
    if runs:
        overlay_runs(runs, out, fmt, written, head)
    if studies:
        cats = [c for lab, d in studies for c in study_categories(lab, d)]
        keys = differing_keys([d for _, d in studies])
        xlabel = ("folder, differing in " + ", ".join(keys[:3]) + (", ..." if len(keys) > 3 else "")) if keys else "folder"
        plot_compare([(i, 0, c) for i, c in enumerate(cats)], [c.label for c in cats], [], xlabel, None, out, fmt,
                     written, head)
        if any(c.traces for c in cats):
            plot_trace_bands(cats, out, fmt, written, head)


# ---------------------------------------------------------------- dispatch

def kind_of(d):
    if (d / "sweep.csv").is_file():
        return "sweep"
    if (d / "trials.csv").is_file():
        return "mc"
    if (d / "trace.csv").is_file():
        return "run"
    return None


def batch_members(d):
    """The subfolders of d that are results of their own (one level down only)."""
    return sorted(p for p in d.iterdir() if p.is_dir() and p.name != "figures" and kind_of(p))


MAIN_FILE = {"run": "trace.csv", "mc": "trials.csv", "sweep": "sweep.csv"}


def plot_one(d, kind, out, fmt, x, written):
    try:
        if kind == "run":
            plot_run(d, out, fmt, written)
        elif kind == "mc":
            plot_mc(d, out, fmt, written)
        else:
            plot_sweep(d, out, fmt, written, x=x)
    except KeyError as e:  # a column the figures need, past the first check
        raise not_ibvs_csv(d / MAIN_FILE[kind], f"no column {e.args[0]}") from None


def failure(where, e):
    """(message, whether the input is at fault) for an exception raised drawing `where`."""
    if isinstance(e, NotIbvsFile):
        return str(e), True  # it names the file
    if isinstance(e, OSError):
        return os_error_text(e), False
    return f"{where}: {e}", False


def plot_dir(d, out, fmt, x, written, failures):
    """Draws d, a result or a batch of them; failures gets (message, input at fault) pairs."""
    kind = kind_of(d)
    if kind:
        plot_one(d, kind, out, fmt, x, written)
        return kind
    members = []
    for s in batch_members(d):
        try:
            plot_one(s, kind_of(s), out / s.name, fmt, x, written)
            members.append(s)
        except NotAResult:
            raise
        except Exception as e:  # noqa: BLE001 - one bad subfolder does not stop the batch
            failures.append(failure(s, e))
    # The members drawn, side by side: two runs or more overlaid, two studies or more compared.
    runs = [s for s in members if kind_of(s) == "run"]
    studies = [s for s in members if kind_of(s) in ("mc", "sweep")]
    chosen = (runs if len(runs) > 1 else []) + (studies if len(studies) > 1 else [])
    if chosen:
        try:
            compare_results([(s.name, s) for s in chosen], out, fmt, written, d.name)
        except Exception as e:  # noqa: BLE001 - the members' own figures stay
            failures.append(failure(d, e))
    return "batch"


def plot_several(dirs, out, fmt, written, failures):
    """Several folders: their runs overlaid, their studies compared (a batch gives its members)."""
    items = []
    for d in dirs:
        if kind_of(d):
            items.append(d)
        else:
            items.extend(batch_members(d))
    names = unique_labels(dirs)
    compare_results(list(zip(unique_labels(items), items)), out, fmt, written,
                    ", ".join(names) if len(names) <= 3 else f"{len(names)} folders")


def parse_size(text):
    """'3.5x2.4' -> (3.5, 2.4) inches; None when it is not that."""
    m = re.fullmatch(r"\s*([0-9]*\.?[0-9]+)\s*[xX×]\s*([0-9]*\.?[0-9]+)\s*", text or "")
    if not m:
        return None
    w, h = float(m.group(1)), float(m.group(2))
    return (w, h) if 0.5 <= w <= 50 and 0.5 <= h <= 50 else None


def common_parent(dirs):
    """The nearest folder that holds every one of dirs."""
    try:
        return pathlib.Path(os.path.commonpath([str(d) for d in dirs]) or ".")
    except ValueError:  # relative and absolute mixed
        return pathlib.Path(os.path.commonpath([str(d.resolve()) for d in dirs]))


def prepare_out(out):
    """Creates the figures folder; a message when it cannot be (exit 2: nothing was drawn), else None."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        return f"cannot put the figures in {out}: it is a file, not a folder (choose another with --out)"
    except NotADirectoryError:
        return f"cannot create the figures folder {out}: a part of that path is a file, not a folder"
    except OSError as e:
        return f"cannot create the figures folder {out}: {e.strerror or e}"
    return None


def main():
    p = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dir", type=pathlib.Path, nargs="+", help="result folder of ibvs run, mc, sweep or batch")
    p.add_argument("--format", choices=["png", "pdf", "svg"], help="default png; pdf with --style paper")
    p.add_argument("--out", type=pathlib.Path, help="folder of the figures (default: DIR/figures)")
    p.add_argument("--x", help="sweep axis on the x axis (default: the first numeric axis)")
    p.add_argument("--style", choices=["default", "paper"], default="default",
                   help="paper: one-column sizes (3.5 in wide) and fonts, no titles, PDF")
    p.add_argument("--size", help="every figure WxH inches (3.5x2.4)")
    t = p.add_mutually_exclusive_group()
    t.add_argument("--title", dest="title", action="store_true", default=None, help="titles (default but in paper style)")
    t.add_argument("--no-title", dest="title", action="store_false", help="no titles")
    p.set_defaults(title=None)
    a = p.parse_args()
    size = None
    if a.size is not None:
        size = parse_size(a.size)
        if size is None:
            say(f"{PROG}: --size {a.size}: expected WIDTHxHEIGHT in inches, each from 0.5 to 50 (3.5x2.4)")
            return 2
    OPTS.update(paper=a.style == "paper", size=size,
                titles=a.title if a.title is not None else a.style != "paper")
    fmt = a.format or ("pdf" if a.style == "paper" else "png")
    for d in a.dir:
        if not d.is_dir():
            what = "a file, not a folder" if d.exists() else "no such folder"
            say(f"{PROG}: {d}: {what} (expected a result folder of ibvs run, mc, sweep or batch)")
            return 2
        try:
            drawable = kind_of(d) or batch_members(d)
        except OSError as e:
            say(f"{PROG}: cannot read {os_error_text(e)}")
            return 2
        if not drawable:
            say(f"{PROG}: {d} holds no ibvs result (no trace.csv, trials.csv or sweep.csv, "
                "nor subfolders with one: a batch)")
            return 2
    several = len(a.dir) > 1
    if a.out is not None:
        out = a.out
    else:
        out = (common_parent(a.dir) if several else a.dir[0]) / "figures"
    existed = out.is_dir()
    problem = prepare_out(out)
    if problem:
        say(f"{PROG}: {problem}")
        return 2
    def drew_nothing():  # leave no empty folder behind
        if not existed:
            try:
                out.rmdir()
            except OSError:
                pass
        return 2

    apply_style(OPTS["paper"])
    written, failures = [], []
    try:
        if several:
            plot_several(a.dir, out, fmt, written, failures)
        else:
            plot_dir(a.dir[0], out, fmt, a.x, written, failures)
    except NotAResult as e:
        say(f"{PROG}: {e}")
        return drew_nothing()
    except Exception as e:  # noqa: BLE001 - reported with the folder
        failures.append(failure(a.dir[0] if not several else ", ".join(map(str, a.dir)), e))
    stdout_failed = False
    try:
        for f in written:
            print(f, flush=True)
    except BrokenPipeError:  # `ibvs plot DIR | head`: the figures are written all the same
        silence(sys.stdout)
    except OSError as e:  # a full disk, a closed stdout: the list is lost, exit 1
        silence(sys.stdout)
        say(f"{PROG}: cannot write to standard output: {e.strerror or e}")
        stdout_failed = True
    for text, _ in failures:
        say(f"{PROG}: {text}")
    if not written and failures and all(bad for _, bad in failures):
        return drew_nothing()  # the input is not ibvs's
    return 1 if failures or stdout_failed else 0


if __name__ == "__main__":
    try:
        status = main()
    except Exception as e:  # noqa: BLE001 - a message, not a traceback
        say(f"{PROG}: {e}")
        status = 1
    sys.exit(status)
