#!/usr/bin/python3
"""ctest plot.figures_of_every_kind: `ibvs plot` on real folders of each kind.

  check_plot.py IBVS_BINARY [SOURCE_DIR]

Makes a run (ekf: a depth band and an extra column), an mc (20 trials), a sweep
and a batch with the real binary, runs `ibvs plot` on each and checks the files
it writes: the set of names per kind, that each is a real, non-empty figure
(a PNG not of one colour, a PDF with a page, an SVG with paths), the list it
prints, --format svg and --out; the comparisons (a sweep over estimators,
several folders, a batch of studies), --style paper, --size and --no-title;
its exit codes and messages (not a folder, no result,
a broken or binary CSV, a figures folder that cannot be made, a full stdout or
stderr, python3 or matplotlib missing); then the gnuplot scripts' exit codes.
Exits 77 (ctest SKIP_RETURN_CODE) when matplotlib is missing.
"""
import json
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile

try:
    import matplotlib  # noqa: F401 - only whether it is there
except ImportError:
    print("SKIP: matplotlib is missing (apt install python3-matplotlib); ibvs plot cannot be tested")
    sys.exit(77)

IBVS = pathlib.Path(sys.argv[1])
SRC = pathlib.Path(sys.argv[2]) if len(sys.argv) > 2 else pathlib.Path(__file__).resolve().parents[2]
FAILURES = []
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
RUN_FIGURES = {"image_plane", "error", "velocity", "camera_path", "depth", "condition", "excitation"}
STUDY_FIGURES = {"success_rate", "iterations", "depth_error"}
COMPARE_FIGURES = {"compare_success_rate", "compare_iterations", "compare_depth_error"}
MAYBE = {"compare_depth_settle"}  # drawn when some trial's depth error settled below 5 %


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        FAILURES.append(what)


def ibvs(*args, env=None):
    e = dict(os.environ, OMP_NUM_THREADS="2")
    e.update(env or {})
    return subprocess.run([str(IBVS), *map(str, args)], capture_output=True, text=True, env=e, timeout=300)


def must(*args):
    r = ibvs(*args)
    if r.returncode != 0:
        sys.exit(f"ibvs {' '.join(map(str, args))} failed ({r.returncode}):\n{r.stdout}{r.stderr}")
    return r


def png_drawn(path):
    """Whether a PNG decodes to an image with something drawn: not one colour, and more than a
    few pixels away from the background (axes alone are about 1 %)."""
    import matplotlib.image
    import numpy as np
    img = matplotlib.image.imread(str(path))[..., :3]
    flat = img.reshape(-1, 3)
    inked = np.any(np.abs(flat - flat[0]) > 0.05, axis=1).mean()
    return len(np.unique(flat[:: max(1, len(flat) // 20000)], axis=0)) > 1 and inked > 0.015, img.shape


def check_figures(label, figdir, names, fmt, printed, maybe=()):
    """figdir holds exactly names.fmt (and any of maybe.fmt), each a real, non-empty figure of
    that format, and ibvs plot printed them."""
    files = sorted(p.name for p in figdir.iterdir() if p.is_file()) if figdir.is_dir() else []
    extra = {f for f in files if f.rsplit(".", 1)[0] in maybe}
    check(sorted(set(files) - extra) == sorted(f"{n}.{fmt}" for n in names),
          f"{label}: figures {files} are {sorted(names)} .{fmt}" + (f" (and maybe {sorted(maybe)})" if maybe else ""))
    for n in sorted(set(names) | {f.rsplit(".", 1)[0] for f in extra}):
        p = figdir / f"{n}.{fmt}"
        if not p.is_file():
            continue
        data = p.read_bytes()
        if fmt == "png":
            drawn = data.startswith(PNG_MAGIC) and png_drawn(p)[0]
            check(drawn and p.stat().st_size > 2000, f"{label}: {p.name} is a PNG with something drawn")
        elif fmt == "svg":
            check(b"<svg" in data[:400] and b"<path" in data and p.stat().st_size > 2000, f"{label}: {p.name} is an SVG")
        elif fmt == "pdf":
            pages = len(re.findall(rb"/Type\s*/Page\b", data))
            check(data.startswith(b"%PDF") and pages >= 1 and p.stat().st_size > 3000,
                  f"{label}: {p.name} is a PDF with a page ({pages})")
        check(str(p) in printed, f"{label}: {p.name} is in the printed list")


def pdf_width_in(path):
    """The width of a PDF's first page, inches (its MediaBox, in points)."""
    m = re.search(rb"/MediaBox\s*\[\s*0\s+0\s+([0-9.]+)\s+([0-9.]+)", path.read_bytes())
    return float(m.group(1)) / 72 if m else None


def estimator_families(trace):
    """Per-point columns of trace.csv beyond the spec's (ekf: nis_i): each gets a figure."""
    header = trace.read_text().split("\n", 1)[0].split(",")
    spec = {"u", "v", "z", "zhat", "zstd"}
    fams = []
    for h in header:
        base, _, idx = h.rpartition("_")
        if idx.isdigit() and base not in spec and base not in fams:
            fams.append(base)
    return fams


def main():
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="ibvs-plot-test-"))
    try:
        run_tests(tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if FAILURES:
        print(f"{len(FAILURES)} checks failed")
        return 1
    print("all checks passed")
    return 0


def run_tests(tmp):
    tutorial = SRC / "configs/visp-tutorial.json"
    mc_cfg = SRC / "configs/mc/four-points-mc.json"
    sweep_cfg = SRC / "configs/mc/estimator-sweep.json"

    # A run: ekf has a standard deviation (the +-2 sigma band) and the extra column nis_i.
    run = tmp / "run"
    must("run", tutorial, "--out", run, "-q", "--set", 'estimator.type="ekf"')
    fams = estimator_families(run / "trace.csv")
    check(fams == ["nis"], f"the ekf trace's estimator columns are nis_i ({fams})")
    check(open(run / "trace.csv").readline().rstrip("\n").endswith(",cond_L"), "the trace's last column is cond_L")
    r = ibvs("plot", run)
    check(r.returncode == 0, f"plot run: exit 0 ({r.returncode}: {r.stderr.strip()})")
    check_figures("run", run / "figures", RUN_FIGURES | {"estimator_nis"}, "png", r.stdout)
    check(len(r.stdout.split()) == len(RUN_FIGURES) + 1, "plot run prints one line per file")

    # With a run.json beside the trace (ibvs run's record: status and resolved config)
    # the desired points are drawn from the config; the same figures either way.
    cfg = json.loads(tutorial.read_text())
    rec = tmp / "run-with-record"
    shutil.copytree(run, rec, ignore=shutil.ignore_patterns("figures"))
    (rec / "run.json").write_text(json.dumps({"kind": "run", "name": cfg["name"], "status": "converged",
                                              "trial": None, "resolved_config": cfg}))
    r = ibvs("plot", rec)
    check(r.returncode == 0, f"plot run with run.json: exit 0 ({r.returncode}: {r.stderr.strip()})")
    check_figures("run with run.json", rec / "figures", RUN_FIGURES | {"estimator_nis"}, "png", r.stdout)

    # The same run as SVG into another folder.
    svg = tmp / "svg-figures"
    r = ibvs("plot", run, "--format", "svg", "--out", svg)
    check(r.returncode == 0, f"plot run --format svg --out: exit 0 ({r.returncode}: {r.stderr.strip()})")
    check_figures("run svg", svg, RUN_FIGURES | {"estimator_nis"}, "svg", r.stdout)

    # An mc of 20 trials.
    mc = tmp / "mc"
    must("mc", mc_cfg, "--trials", 20, "--out", mc, "-q")
    r = ibvs("plot", mc)
    check(r.returncode == 0, f"plot mc: exit 0 ({r.returncode}: {r.stderr.strip()})")
    check_figures("mc", mc / "figures", STUDY_FIGURES, "png", r.stdout)

    # With --traces, also every trial's error curve.
    mc_tr = tmp / "mc-traces"
    must("mc", mc_cfg, "--trials", 5, "--traces", "--out", mc_tr, "-q")
    r = ibvs("plot", mc_tr)
    check(r.returncode == 0, f"plot mc --traces: exit 0 ({r.returncode}: {r.stderr.strip()})")
    check_figures("mc --traces", mc_tr / "figures", STUDY_FIGURES | {"traces_error", "traces_band"}, "png", r.stdout)

    # An mc where no trial converges: the iterations histogram is there, empty with a note.
    mc_none = tmp / "mc-none-converged"
    must("mc", mc_cfg, "--trials", 5, "--out", mc_none, "-q", "--set", "control.max_iterations=5")
    r = ibvs("plot", mc_none)
    check(r.returncode == 0, f"plot mc without a converged trial: exit 0 ({r.returncode}: {r.stderr.strip()})")
    check_figures("mc without a converged trial", mc_none / "figures", STUDY_FIGURES, "png", r.stdout)

    # A sweep of 2 axes (4 estimators x 3 rotation spreads), few trials per cell, with traces:
    # lines against the numeric axis, box plots per estimator, the trace bands per cell.
    sweep = tmp / "sweep"
    must("sweep", sweep_cfg, "--trials", 4, "--traces", "--out", sweep, "-q")
    r = ibvs("plot", sweep)
    check(r.returncode == 0, f"plot sweep: exit 0 ({r.returncode}: {r.stderr.strip()})")
    check_figures("sweep", sweep / "figures", STUDY_FIGURES | COMPARE_FIGURES | {"traces_band"}, "png", r.stdout,
                  maybe=MAYBE)
    r = ibvs("plot", sweep, "--x", "estimator", "--out", tmp / "sweep-by-estimator")
    check(r.returncode == 0, f"plot sweep --x estimator (a categorical axis): exit 0 ({r.stderr.strip()})")
    r = ibvs("plot", run, "--size", "4by3", "--out", tmp / "run-bad-size")
    check(r.returncode == 2 and "--size" in r.stderr, f"plot --size 4by3: exit 2 naming --size ({r.returncode})")
    r = ibvs("plot", sweep, "--x", "no.such.axis", "--out", tmp / "sweep-bad-x")
    check(r.returncode == 2 and "no.such.axis" in r.stderr, f"plot sweep --x NOT-AN-AXIS: exit 2 naming it ({r.returncode})")

    # A batch: each result into FIGDIR/<subfolder>/.
    batch = tmp / "batch"
    must("batch", tutorial, mc_cfg, "--out", batch, "-q", "--set", "monte_carlo.trials=5")
    subs = sorted(p.name for p in batch.iterdir() if p.is_dir())
    r = ibvs("plot", batch)
    check(r.returncode == 0, f"plot batch: exit 0 ({r.returncode}: {r.stderr.strip()})")
    for s in subs:
        kind_names = STUDY_FIGURES if (batch / s / "trials.csv").exists() else RUN_FIGURES
        check_figures(f"batch/{s}", batch / "figures" / s, kind_names, "png", r.stdout)

    # Several folders: runs overlaid, studies compared (one category per folder).
    r = ibvs("plot", run, rec, "--out", tmp / "runs-overlaid")
    check(r.returncode == 0, f"plot RUN RUN: exit 0 ({r.returncode}: {r.stderr.strip()})")
    check_figures("plot RUN RUN", tmp / "runs-overlaid", {"error", "depth_error"}, "png", r.stdout)
    # ... here in paper style: PDF, one column wide.
    r = ibvs("plot", mc, mc_tr, "--style", "paper", "--out", tmp / "mcs-compared")
    check(r.returncode == 0, f"plot MC MC --style paper: exit 0 ({r.returncode}: {r.stderr.strip()})")
    check_figures("plot MC MC --style paper", tmp / "mcs-compared", COMPARE_FIGURES | {"traces_band"}, "pdf", r.stdout,
                  maybe=MAYBE)
    w = pdf_width_in(tmp / "mcs-compared" / "compare_success_rate.pdf")
    check(w is not None and abs(w - 3.5) < 0.01, f"--style paper: figures 3.5 in wide ({w})")
    # --size and --no-title in the default style.
    r = ibvs("plot", mc_none, "--size", "4x3", "--no-title", "--out", tmp / "mc-sized")
    shape = png_drawn(tmp / "mc-sized" / "iterations.png")[1] if r.returncode == 0 else None
    check(r.returncode == 0 and shape is not None and shape[:2] == (450, 600),
          f"plot --size 4x3 --no-title: 4 x 3 in at 150 dpi ({r.returncode}: {shape}, {r.stderr.strip()})")
    # A batch of two studies: each member's figures, then their comparison beside them.
    studies = tmp / "batch-of-studies"
    for name, src in (("a", mc), ("b", mc_tr)):
        shutil.copytree(src, studies / name, ignore=shutil.ignore_patterns("figures"))
    r = ibvs("plot", studies, "--format", "svg")
    check(r.returncode == 0, f"plot on a batch of two mc: exit 0 ({r.returncode}: {r.stderr.strip()})")
    check_figures("batch of two mc", studies / "figures", COMPARE_FIGURES | {"traces_band"}, "svg", r.stdout,
                  maybe=MAYBE)
    check_figures("batch of two mc, member b", studies / "figures" / "b", STUDY_FIGURES | {"traces_error", "traces_band"},
                  "svg", r.stdout)

    # Exit codes: 2 when nothing can be drawn, 1 when a figure failed.
    r = ibvs("plot", tmp / "no-such-folder")
    check(r.returncode == 2, f"plot on a missing folder: exit 2 ({r.returncode})")
    (tmp / "empty").mkdir()
    r = ibvs("plot", tmp / "empty")
    check(r.returncode == 2 and "no ibvs result" in r.stderr, f"plot on a folder without results: exit 2 ({r.returncode})")
    check(not (tmp / "empty" / "figures").exists(), "plot on a folder without results writes nothing")
    broken = tmp / "broken"
    broken.mkdir()
    (broken / "trace.csv").write_text("iteration,time\n0,0\n")
    r = ibvs("plot", broken)
    check(r.returncode == 2 and f"{broken / 'trace.csv'} is not an ibvs CSV file" in r.stderr
          and "no column error_norm" in r.stderr, f"plot on a trace without ibvs's columns: exit 2 naming it ({r.returncode})")
    r = ibvs("plot", run, "--format", "gif")
    check(r.returncode == 2, f"plot --format gif: exit 2 ({r.returncode})")
    check_hostile(tmp, run)

    # python3 or matplotlib missing: exit 2 naming the Debian package.
    r = ibvs("plot", run, env={"IBVS_PYTHON": str(tmp / "no-python3")})
    check(r.returncode == 2 and "python3-matplotlib" in r.stderr, f"no python3: exit 2 naming python3-matplotlib ({r.returncode})")
    fake = tmp / "fake-site" / "matplotlib"
    fake.mkdir(parents=True)
    (fake / "__init__.py").write_text("raise ImportError('no matplotlib here (test)')\n")
    r = ibvs("plot", run, "--out", tmp / "none", env={"PYTHONPATH": str(tmp / "fake-site")})
    check(r.returncode == 2 and "python3-matplotlib" in r.stderr, f"no matplotlib: exit 2 naming python3-matplotlib ({r.returncode}: {r.stderr.strip()})")

    check_geometry(tmp, tutorial)
    check_helpers()
    check_gnuplot(tmp, mc, sweep)


def no_python_words(text):
    """A message of ours, not Python's: no codec, errno or traceback text."""
    return not any(w in text for w in ("codec", "[Errno", "Traceback", "Error:"))


def check_hostile(tmp, run):
    """Files that are not ibvs's, figure folders that cannot be made, streams that refuse."""
    garbage = bytes((i * 151 + 7) % 256 for i in range(4096))  # binary, not UTF-8
    for name, kind in (("trace.csv", "run"), ("trials.csv", "mc"), ("sweep.csv", "sweep")):
        d = tmp / f"binary-{kind}"
        d.mkdir()
        (d / name).write_bytes(garbage)
        r = ibvs("plot", d)
        check(r.returncode == 2 and f"{d / name} is not an ibvs CSV file" in r.stderr and no_python_words(r.stderr),
              f"plot on a binary {name}: exit 2 naming the file ({r.returncode}: {r.stderr.strip()})")
        check(not (d / "figures").exists(), f"plot on a binary {name} leaves no figures folder")
    # A batch of one good run and one binary trace: the run is drawn, the other named, exit 1.
    batch = tmp / "batch-with-garbage"
    shutil.copytree(run, batch / "good", ignore=shutil.ignore_patterns("figures"))
    shutil.copytree(tmp / "binary-run", batch / "bad")
    r = ibvs("plot", batch)
    check(r.returncode == 1 and str(batch / "bad" / "trace.csv") in r.stderr and no_python_words(r.stderr)
          and (batch / "figures" / "good" / "error.png").is_file(),
          f"plot on a batch with a binary trace: the rest drawn, exit 1 ({r.returncode}: {r.stderr.strip()})")
    # A batch whose every member is not ibvs's drew nothing: exit 2.
    only_bad = tmp / "batch-only-garbage"
    shutil.copytree(tmp / "binary-run", only_bad / "bad")
    r = ibvs("plot", only_bad)
    check(r.returncode == 2 and no_python_words(r.stderr), f"plot on a batch of binary files: exit 2 ({r.returncode})")

    # Figures that cannot go where asked: exit 2 with the folder named, nothing drawn.
    blocked = tmp / "figures-is-a-file"
    shutil.copytree(run, blocked, ignore=shutil.ignore_patterns("figures"))
    (blocked / "figures").write_text("not a folder\n")
    r = ibvs("plot", blocked)
    check(r.returncode == 2 and f"{blocked / 'figures'}: it is a file" in r.stderr and no_python_words(r.stderr),
          f"plot when DIR/figures is a file: exit 2 ({r.returncode}: {r.stderr.strip()})")
    r = ibvs("plot", run, "--out", run / "trace.csv" / "figs")
    check(r.returncode == 2 and "is a file, not a folder" in r.stderr and no_python_words(r.stderr),
          f"plot --out under a file: exit 2 ({r.returncode}: {r.stderr.strip()})")

    # The list of files to a full stdout: the figures are drawn, exit 1 saying so; a full
    # or closed stderr changes no status.
    full = tmp / "stdout-full"
    sh = lambda cmd: subprocess.run(["sh", "-c", cmd], capture_output=True, text=True, timeout=300)  # noqa: E731
    r = sh(f"{IBVS} plot {run} --out {full} >/dev/full")
    check(r.returncode == 1 and "ibvs plot: cannot write to standard output: No space left on device" in r.stderr
          and (full / "error.png").is_file(), f"plot >/dev/full: exit 1 ({r.returncode}: {r.stderr.strip()})")
    for redirect in ("2>/dev/full", "2>&-"):
        r = sh(f"{IBVS} plot {tmp / 'binary-run'} {redirect}")
        check(r.returncode == 2, f"plot on a binary trace {redirect}: still exit 2 ({r.returncode})")
        r = sh(f"{IBVS} plot {run} --out {tmp / 'stderr-gone'} {redirect} >/dev/null")
        check(r.returncode == 0, f"plot {redirect}: still exit 0 ({r.returncode})")


def check_geometry(tmp, tutorial):
    """The script's camera path and desired image on a converged run: theta-u -> R is a rotation
    about u by |theta u|, the last camera position is the desired one (-t* for R* = I), and the
    desired pixels from the config are where the converged run ended."""
    sys.dont_write_bytecode = True  # no __pycache__ in the source tree
    sys.path.insert(0, str(SRC / "share/plot"))
    import numpy as np
    import ibvs_plot as p

    tu = np.array([0.3, -0.2, 0.9])
    R = p.rot_thetau(tu)
    th = np.linalg.norm(tu)
    check(np.allclose(R @ R.T, np.eye(3)) and abs(np.linalg.det(R) - 1) < 1e-12, "rot_thetau gives a rotation")
    check(np.allclose(R @ tu, tu) and abs(np.trace(R) - (1 + 2 * np.cos(th))) < 1e-12, "rot_thetau turns about u by |theta u|")
    q = [np.cos(th / 2), *(np.sin(th / 2) * tu / th)]
    check(np.allclose(p.rot_of_pose({"quaternion": q}), R), "the quaternion of the same rotation gives the same R")

    cfg = json.loads(tutorial.read_text())
    run = tmp / "run-geometry"
    must("run", tutorial, "--out", run, "-q", "--set", "control.tolerance=1e-6")
    _, c = p.read_table(run / "trace.csv")
    last = lambda name: float(c[name][-1])  # noqa: E731
    t = np.array([last("tx"), last("ty"), last("tz")])
    pos = p.camera_position(t, [last("tux"), last("tuy"), last("tuz")])
    want = -np.array(cfg["desired_pose"]["translation"], dtype=float)  # thetau_deg [0, 0, 0]
    check(np.allclose(pos, want, atol=1e-5), f"the camera path ends at the desired camera position ({pos} vs {want})")
    # At the start (a real rotation): the object points seen from that position and
    # orientation are at the trace's own depths z_i.
    first = lambda name: float(c[name][0])  # noqa: E731
    R0 = p.rot_thetau([first("tux"), first("tuy"), first("tuz")])
    pos0 = p.camera_position([first("tx"), first("ty"), first("tz")], [first("tux"), first("tuy"), first("tuz")])
    P = np.array(cfg["points"], dtype=float)
    z = [(R0 @ (P[i] - pos0))[2] for i in range(4)]
    check(np.allclose(z, [first(f"z_{i}") for i in range(4)], atol=1e-9), f"the first camera position sees the trace's depths ({z})")
    u, v = p.desired_pixels({"trial": None, "resolved_config": cfg})
    got_u = np.array([last(f"u_{i}") for i in range(4)])
    got_v = np.array([last(f"v_{i}") for i in range(4)])
    check(np.allclose(u, got_u, atol=0.01) and np.allclose(v, got_v, atol=0.01),
          f"the desired pixels from the config are where the converged run ended ({u}, {v} vs {got_u}, {got_v})")


def check_helpers():
    """Axis labels with units, the NIS band, the labels of several folders (check_geometry imported the script)."""
    import ibvs_plot as p
    check(p.key_label("monte_carlo.initial_rotation_sigma_deg").endswith("(deg)")
          and p.key_label("noise.pixel_sigma").endswith("(px)") and p.key_label("control.dt").endswith("(s)"),
          "sweep keys are labelled with their units")
    check(p.key_label("monte_carlo.desired_translation_sigma") == "desired translation σ (m)",
          f"a key without a label of its own gets the unit from the schema ({p.key_label('monte_carlo.desired_translation_sigma')})")
    lo, hi = p.chi2_band(2)
    check(abs(lo - 0.0506) < 1e-4 and abs(hi - 7.3778) < 1e-4, f"the 95 % chi-square band of 2 dof ({lo}, {hi})")
    lo4, hi4 = p.chi2_band(4)  # exact: 0.4844, 11.143
    check(abs(lo4 - 0.4844) < 0.01 and abs(hi4 - 11.143) < 0.05, f"the 95 % chi-square band of 4 dof ({lo4}, {hi4})")
    check(p.unique_labels(["r/gpf/run", "r/ekf/run"]) == ["gpf/run", "ekf/run"], "several folders named run are told apart")
    check(p.spans_decades([50, 200, 1000]) and not p.spans_decades([0, 0.5, 1]) and not p.spans_decades([10, 25, 40]),
          "a log axis where the values span a decade")


def check_gnuplot(tmp, mc, sweep):
    gp = shutil.which("gnuplot") or shutil.which("gnuplot-nox")
    if not gp:
        print("note: no gnuplot; its scripts' exit codes are not checked (apt install gnuplot-nox)")
        return
    share = SRC / "share/plot"

    def gnuplot(script, expr):
        return subprocess.run([gp, "-e", expr, str(share / script)] if expr else [gp, str(share / script)],
                              capture_output=True, text=True, timeout=120)

    r = gnuplot("mc_hist.gp", f"dir='{mc}'")
    check(r.returncode == 0 and (mc / "iterations_gnuplot.png").is_file() and (mc / "depth_error_gnuplot.png").is_file(),
          f"mc_hist.gp on an mc: exit 0 and both histograms ({r.returncode}: {r.stderr.strip()})")
    none = tmp / "mc-none-converged"
    r = gnuplot("mc_hist.gp", f"dir='{none}'")
    check(r.returncode == 0 and "no converged trial" in r.stderr and (none / "depth_error_gnuplot.png").is_file()
          and not (none / "iterations_gnuplot.png").exists(),
          f"mc_hist.gp without a converged trial: exit 0, a note, the depth histogram only ({r.returncode})")
    r = gnuplot("mc_hist.gp", f"dir='{tmp / 'no-such-folder'}'")
    check(r.returncode != 0 and "not found" in r.stderr, f"mc_hist.gp on a missing folder: non-zero with a message ({r.returncode})")
    r = gnuplot("mc_hist.gp", "")
    check(r.returncode != 0 and "usage" in r.stderr, f"mc_hist.gp without dir: non-zero with the usage ({r.returncode})")
    r = gnuplot("sweep.gp", f"dir='{sweep}'")
    check(r.returncode != 0 and "param" in r.stderr, f"sweep.gp without param: non-zero naming param ({r.returncode})")
    r = gnuplot("sweep.gp", f"dir='{mc}'; param='monte_carlo.initial_rotation_sigma_deg'")
    check(r.returncode != 0 and "sweep.csv" in r.stderr, f"sweep.gp on a folder without sweep.csv: non-zero ({r.returncode})")
    r = gnuplot("sweep.gp", f"dir='{sweep}'; param='monte_carlo.initial_rotation_sigma_deg'")
    check(r.returncode == 0 and (sweep / "success_rate_gnuplot.png").is_file(),
          f"sweep.gp on a sweep: exit 0 and the figure ({r.returncode}: {r.stderr.strip()})")


if __name__ == "__main__":
    sys.exit(main())
