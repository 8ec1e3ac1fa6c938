#!/usr/bin/python3
"""The figures of an ibvs result folder, whatever its kind (what `ibvs plot` runs).

  ibvs_plot.py DIR [--format png|pdf|svg] [--out FIGDIR] [--x KEY]

The kind is read from the files in DIR (docs/plotting.md):
  run    trace.csv (and run.json when present)
  mc     trials.csv (summary.json when present)
  sweep  sweep.csv (+ trials.csv, summary.json)
  batch  no result of its own, subfolders that are: each into FIGDIR/<subfolder>/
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

try:
    import numpy as np
    import matplotlib

    matplotlib.use("Agg")  # files only, no display
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator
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


def apply_style():
    """The one style of every figure."""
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
        "svg.fonttype": "none",  # text stays text in SVG
        "pdf.fonttype": 42,
    })


def series(i, n=None):
    """Line style i: colour, dash pattern and marker (sparse markers on n samples)."""
    s = {"color": COLORS[i % len(COLORS)], "linestyle": LINESTYLES[i % len(LINESTYLES)],
         "marker": MARKERS[i % len(MARKERS)]}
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


def plot_run(d, out, fmt, written, title=None):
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
    name = title or (record.get("name") if record else None) or d.name
    more = f" (first {shown} of {n_points} points)" if shown < n_points else ""
    head = f"{name}: {status}" if status else name

    # Image plane: v grows downwards as on the sensor.
    fig, ax = plt.subplots(figsize=(5.6, 4.4))
    cam = ((record or {}).get("resolved_config") or {}).get("camera")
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
        ax.plot(desired[0][:shown], desired[1][:shown], "x", color="0.1", ms=9, mew=1.8, ls="none",
                label="desired (from run.json)")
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
    ax.legend(handles=ax.get_legend_handles_labels()[0] + handles, fontsize=7, loc="best")
    ax.set_xlabel("u (px)")
    ax.set_ylabel("v (px)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.invert_yaxis()
    ax.set_title(f"{head}: image-plane trajectories{more}")
    save(fig, out, "image_plane", fmt, written)

    # Feature error, log scale.
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(8.4, 3.3))
    a1.semilogy(t, col("error_norm"), **series(0, rows), label="||e||")
    a1.set_ylabel("||e|| (normalized)")
    a2.semilogy(t, col("error_norm_px"), **series(1, rows), label="measured")
    if "true_error_norm_px" in cols:
        a2.semilogy(t, col("true_error_norm_px"), **series(2, rows), label="true (no pixel noise)")
    a2.set_ylabel("||e|| (px)")
    a2.legend()
    for a in (a1, a2):
        a.set_xlabel("time (s)")
    fig.suptitle(f"{head}: feature error", fontsize=9)
    save(fig, out, "error", fmt, written)

    # Velocities.
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(8.4, 3.3), sharex=True)
    for j, c in enumerate(["vx", "vy", "vz"]):
        a1.plot(t, col(c), **series(j, rows), label=c)
    for j, c in enumerate(["wx", "wy", "wz"]):
        a2.plot(t, col(c), **series(j, rows), label=c)
    a1.set_ylabel("translation (m/s)")
    a2.set_ylabel("rotation (rad/s)")
    for a in (a1, a2):
        a.set_xlabel("time (s)")
        a.legend()
    fig.suptitle(f"{head}: camera velocity (camera frame)", fontsize=9)
    save(fig, out, "velocity", fmt, written)

    # Camera path in the object frame: oMc = cMo^-1, position -R^T t.
    T = np.stack([col("tx"), col("ty"), col("tz")], axis=1)
    TU = np.stack([col("tux"), col("tuy"), col("tuz")], axis=1)
    pos = np.array([camera_position(tt, tu) for tt, tu in zip(T, TU)])
    fig = plt.figure(figsize=(5.4, 4.6))
    ax = fig.add_subplot(projection="3d")
    ax.plot(pos[:, 0], pos[:, 1], pos[:, 2], color=COLORS[1], label="camera")
    ax.scatter(*pos[0], marker="o", color=COLORS[1], facecolors="white", s=30, label="start")
    ax.scatter(*pos[-1], marker="s", color=COLORS[1], s=30, label="last row")
    pts = ((record or {}).get("resolved_config") or {}).get("points")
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
    ax.legend(fontsize=7)
    ax.set_title(f"{head}: camera position in the object frame")
    save(fig, out, "camera_path", fmt, written)

    # Depths: true, estimated and its +-2 sigma band, one panel per point.
    ncol = min(shown, 4)
    nrow = math.ceil(shown / ncol)
    fig, axs = plt.subplots(nrow, ncol, figsize=(2.6 * ncol + 0.6, 2.3 * nrow + 0.5), sharex=True, squeeze=False)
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
        a.set_title(f"point {i}")
        if i % ncol == 0:
            a.set_ylabel("depth (m)")
        if i // ncol == nrow - 1:
            a.set_xlabel("time (s)")
    for k in range(shown, nrow * ncol):
        axs[k // ncol][k % ncol].set_visible(False)
    axs[0][0].legend()
    fig.suptitle(f"{head}: depth{more}", fontsize=9)
    save(fig, out, "depth", fmt, written)

    # Condition number of the L_hat the law used (traces of ibvs 0.1 before cond_L have none).
    if "cond_L" in cols:
        c = col("cond_L")
        fig, ax = plt.subplots(figsize=(5.6, 3.3))
        ax.semilogy(t, np.where(np.isfinite(c), c, np.nan), **series(1, rows))
        if np.isinf(c).any():
            ax.plot(t[np.isinf(c)], np.full(np.isinf(c).sum(), np.nanmax(c[np.isfinite(c)], initial=1)), "v",
                    color=COLORS[2], label="rank-deficient (inf)")
            ax.legend()
        ax.set_xlabel("time (s)")
        ax.set_ylabel("cond(L̂) = σmax / σmin")
        ax.set_title(f"{head}: condition number of the interaction matrix")
        save(fig, out, "condition", fmt, written)

    # The active-estimation columns of the trial.
    if "excitation" in cols:
        ex = col("excitation")
        nv = col("null_velocity_norm") if "null_velocity_norm" in cols else None
        two = nv is not None and np.nanmax(np.abs(nv), initial=0) > 0
        fig, axs = plt.subplots(1, 2 if two else 1, figsize=(8.4 if two else 5.6, 3.3), squeeze=False)
        a = axs[0][0]
        pos_ex = ex > 0
        if pos_ex.any():
            a.semilogy(t[pos_ex], ex[pos_ex], **series(0, int(pos_ex.sum())))
        a.set_xlabel("time (s)")
        a.set_ylabel("min_i |Ω_i(v)|² (m²/s²)")
        a.set_title("depth excitation of the commanded twist")
        if two:
            axs[0][1].plot(t, nv, **series(1, rows))
            axs[0][1].set_xlabel("time (s)")
            axs[0][1].set_ylabel("|z| (null-space twist)")
            axs[0][1].set_title("active estimation")
        fig.suptitle(head, fontsize=9)
        save(fig, out, "excitation", fmt, written)

    # The estimator's extra per-point columns (ess_i, nis_i, excitation_i, flow_px_i, ...).
    families = []
    for h in header:
        m = PER_POINT.match(h)
        if m and m.group(1) not in SPEC_PER_POINT and m.group(1) not in families:
            families.append(m.group(1))
    # One panel per point, as for the depths: these series are noisy and would hide each other.
    for fam in families:
        vals = [col(f"{fam}_{i}") for i in range(shown) if f"{fam}_{i}" in cols]
        if not vals:
            continue
        finite = np.concatenate([v[np.isfinite(v)] for v in vals])
        wide = finite.size > 0 and (finite > 0).all() and finite.max() > 100 * finite.min()
        nc = min(len(vals), 4)
        nr = math.ceil(len(vals) / nc)
        fig, axs = plt.subplots(nr, nc, figsize=(2.6 * nc + 0.6, 2.1 * nr + 0.5), sharex=True, sharey=True,
                                squeeze=False)
        for i, v in enumerate(vals):
            a = axs[i // nc][i % nc]
            a.plot(t, v, color=COLORS[1], linewidth=0.8)
            if wide:
                a.set_yscale("log")
            a.set_title(f"point {i}")
            if i % nc == 0:
                a.set_ylabel(fam)
            if i // nc == nr - 1:
                a.set_xlabel("time (s)")
        for k in range(len(vals), nr * nc):
            axs[k // nc][k % nc].set_visible(False)
        fig.suptitle(f"{head}: estimator column {fam}_i{more}", fontsize=9)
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


def plot_mc(d, out, fmt, written, title=None):
    _, cols = read_table(d / "trials.csv")
    require_columns(d / "trials.csv", cols, ["status", "iterations", "depth_error_pct_mean"],
                    "the trials of ibvs mc")
    summary = read_json(d / "summary.json") or {}
    name = title or summary.get("name") or d.name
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

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(8.4, 3.3), gridspec_kw={"width_ratios": [2.2, 1]})
    shown = [s for s in counts if counts[s] > 0] or ["converged"]
    for i, s in enumerate(shown):
        a1.bar(i, counts[s], color=COLORS[i % len(COLORS)], alpha=0.55, hatch=HATCHES[i % len(HATCHES)],
               edgecolor="black", linewidth=0.8)
        a1.text(i, counts[s], str(counts[s]), ha="center", va="bottom", fontsize=7)
    a1.set_xticks(range(len(shown)))
    a1.set_xticklabels(shown, rotation=20, fontsize=7.5)
    a1.set_ylabel("trials")
    a1.set_title("outcomes")
    if n:
        a2.errorbar([0], [100 * k / n], yerr=[[100 * (k / n - lo)], [100 * (hi - k / n)]], marker="o",
                    color="black", capsize=6, ms=6)
        a2.text(0.08, 100 * k / n, f"{100 * k / n:.1f} %\n[{100 * lo:.1f}, {100 * hi:.1f}]", va="center",
                fontsize=7.5)
    a2.set_xlim(-0.5, 0.7)
    a2.set_xticks([])
    a2.set_ylim(-3, 103)
    a2.set_ylabel("success rate (%), 95 % Wilson interval")
    a2.set_title(f"converged {k} of {n} decided")
    fig.suptitle(f"{name}: {len(status)} trials", fontsize=9)
    save(fig, out, "success_rate", fmt, written)

    it = floats(cols["iterations"])
    conv = np.array([s == "converged" for s in status])
    fig, ax = plt.subplots(figsize=(5.6, 3.4))
    histogram(ax, [("converged", list(it[conv]))], "iterations to converge")
    ax.set_title(f"{name}: iterations to converge ({int(conv.sum())} converged trials)")
    save(fig, out, "iterations", fmt, written)

    de = floats(cols["depth_error_pct_mean"])
    fig, ax = plt.subplots(figsize=(5.6, 3.4))
    histogram(ax, [("all trials", list(de[np.isfinite(de)]))], "final depth error, mean over the points (%)")
    ax.set_title(f"{name}: final depth error ({int(np.isfinite(de).sum())} trials)")
    save(fig, out, "depth_error", fmt, written)

    if (d / "traces").is_dir():
        plot_traces(d, out, fmt, written, name)


MAX_TRACES = 200  # the traces figure draws this many at most (the first ones)


def plot_traces(d, out, fmt, written, name):
    """mc --traces: the pixel error of every trial's trace, one thin line each (status by style)."""
    files = sorted((d / "traces").glob("trial_*.csv"))
    if not files:
        return
    _, tcols = read_table(d / "trials.csv")
    status = dict(zip(tcols.get("trial", []), tcols.get("status", [])))
    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    styles = {}
    for f in files[:MAX_TRACES]:
        _, c = read_table(f, keep=lambda h: h in ("time", "error_norm_px"))
        if not c.get("time"):
            continue
        st = status.get(str(int(f.stem.split("_")[1])), "unknown")
        if st not in styles:
            styles[st] = series(len(styles))
        ax.semilogy(floats(c["time"]), floats(c["error_norm_px"]), color=styles[st]["color"],
                    linestyle=styles[st]["linestyle"], linewidth=0.7, alpha=0.6)
    ax.legend(handles=[plt.Line2D([], [], color=v["color"], linestyle=v["linestyle"], label=k)
                       for k, v in styles.items()])
    ax.set_xlabel("time (s)")
    ax.set_ylabel("||e|| (px)")
    more = f" (first {MAX_TRACES} of {len(files)})" if len(files) > MAX_TRACES else ""
    ax.set_title(f"{name}: feature error of each trial's trace{more}")
    save(fig, out, "traces_error", fmt, written)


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
    return text


def plot_sweep(d, out, fmt, written, x=None, title=None):
    header, cols = read_table(d / "sweep.csv")
    summary = read_json(d / "summary.json") or {}
    require_columns(d / "sweep.csv", cols, ["cell", "estimator_type"], "the cells of ibvs sweep")
    axes = [a.get("key") for a in summary.get("axes", []) if isinstance(a, dict) and a.get("key") in cols]
    if not axes:  # the columns between cell and estimator_type
        axes = header[header.index("cell") + 1:header.index("estimator_type")]
    if not axes:
        raise ValueError(f"{d / 'sweep.csv'}: no swept axis")
    numeric = [a for a in axes if all(np.isfinite(number(v)) for v in cols[a])]
    if x is None:
        x = numeric[0] if numeric else axes[0]
    elif x not in axes:
        raise NotAResult(f"--x {x} is not an axis of this sweep ({', '.join(axes)})")
    others = [a for a in axes if a != x]
    ncell = len(cols["cell"])
    if x in numeric:
        xs = [number(v) for v in cols[x]]
        ticks = None
    else:  # categories, in the order of the cells
        cats = list(dict.fromkeys(cols[x]))
        xs = [cats.index(v) for v in cols[x]]
        ticks = [short_value(x, c) for c in cats]
    lines = {}
    for c in range(ncell):
        label = ", ".join(short_value(a, cols[a][c]) if a.startswith("estimator") else f"{a} = {cols[a][c]}"
                          for a in others)
        lines.setdefault(label, []).append(c)
    name = title or summary.get("name") or d.name
    per_cell = cols["trials"][0] if "trials" in cols and len(set(cols["trials"])) == 1 else None
    head = f"{name}: {per_cell} trials per cell" if per_cell else name

    # Interval bars of the lines at one x are set apart by a little.
    distinct = sorted(set(xs))
    step = min((b - a for a, b in zip(distinct, distinct[1:])), default=1.0)
    dodge = 0.06 * step if len(lines) > 1 else 0.0

    def draw(ax, value, lo=None, hi=None, scale=1.0, dashed=None):
        for i, (label, cs) in enumerate(lines.items()):
            cs = sorted(cs, key=lambda c: xs[c])
            shift = (i - (len(lines) - 1) / 2) * dodge if lo else 0.0
            px = [xs[c] + shift for c in cs]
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
        ax.set_xlabel(x)
        if ticks:
            ax.set_xticks(range(len(ticks)))
            ax.set_xticklabels(ticks, rotation=20, fontsize=7)
        if any(lines):
            ax.legend()

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    draw(ax, "success_rate", "success_ci95_lo", "success_ci95_hi", scale=100)
    ax.set_ylim(-3, 103)
    ax.set_ylabel("success rate (%), 95 % Wilson interval")
    ax.set_title(head)
    save(fig, out, "success_rate", fmt, written)

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    draw(ax, "iterations_median", dashed="iterations_p90")
    ax.set_ylabel("iterations to converge: median (p90 dotted, open)")
    ax.set_title(head)
    save(fig, out, "iterations", fmt, written)

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    draw(ax, "depth_error_pct_median", dashed="depth_error_pct_p90")
    v = floats(cols["depth_error_pct_median"] + cols["depth_error_pct_p90"])
    v = v[np.isfinite(v)]
    if v.size and (v > 0).all() and v.max() > 100 * v.min():
        ax.set_yscale("log")
    ax.set_ylabel("final depth error (%): median (p90 dotted, open)")
    ax.set_title(head)
    save(fig, out, "depth_error", fmt, written)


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
    for s in batch_members(d):
        try:
            plot_one(s, kind_of(s), out / s.name, fmt, x, written)
        except NotAResult:
            raise
        except Exception as e:  # noqa: BLE001 - one bad subfolder does not stop the batch
            failures.append(failure(s, e))
    return "batch"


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
    p.add_argument("dir", type=pathlib.Path, help="result folder of ibvs run, mc, sweep or batch")
    p.add_argument("--format", default="png", choices=["png", "pdf", "svg"])
    p.add_argument("--out", type=pathlib.Path, help="folder of the figures (default: DIR/figures)")
    p.add_argument("--x", help="sweep axis on the x axis (default: the first numeric axis)")
    a = p.parse_args()
    if not a.dir.is_dir():
        what = "a file, not a folder" if a.dir.exists() else "no such folder"
        say(f"{PROG}: {a.dir}: {what} (expected a result folder of ibvs run, mc, sweep or batch)")
        return 2
    try:
        drawable = kind_of(a.dir) or batch_members(a.dir)
    except OSError as e:
        say(f"{PROG}: cannot read {os_error_text(e)}")
        return 2
    if not drawable:
        say(f"{PROG}: {a.dir} holds no ibvs result (no trace.csv, trials.csv or sweep.csv, "
            "nor subfolders with one: a batch)")
        return 2
    out = a.out if a.out is not None else a.dir / "figures"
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

    apply_style()
    written, failures = [], []
    try:
        plot_dir(a.dir, out, a.format, a.x, written, failures)
    except NotAResult as e:
        say(f"{PROG}: {e}")
        return drew_nothing()
    except Exception as e:  # noqa: BLE001 - reported with the folder
        failures.append(failure(a.dir, e))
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
