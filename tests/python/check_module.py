#!/usr/bin/python3
"""`import ibvs` gives the CLI's numbers (docs/python.md).

  check_module.py IBVS SOURCE_DIR      (the module on PYTHONPATH)

For the same config and seed, column by column and exactly:
  - ibvs.run against `ibvs run CONFIG --out DIR` (trace.csv, run.json),
    with --set, and a --trial K replay of an mc trial;
  - ibvs.mc against `ibvs mc CONFIG --trials N --out DIR` (trials.csv,
    summary.json), and the same rows for any thread count;
  - ibvs.sweep against `ibvs sweep CONFIG --vary ...` (trials.csv, sweep.csv).
The CSV writer (lib/src/io/csv, CsvRow) prints each double in the shortest
form that reads back to the same double, so comparing the parsed doubles
with == (NaN for an empty field) is comparing the bytes.
Also: config errors are ibvs.ConfigError (a ValueError) with the library's
message, the GIL is released while the C++ work runs, and
share/examples/paper_fig2.py draws its figure.
"""
import csv
import json
import math
import pathlib
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np

import ibvs

ibvs_bin, src = sys.argv[1], pathlib.Path(sys.argv[2])
RUN_CFG = str(src / "configs/paper/gpf.json")          # gpf, pixel noise: every column moves
MC_CFG = str(src / "configs/mc/four-points-mc.json")   # start spread, pixel noise
SWEEP_CFG = str(src / "configs/mc/estimator-sweep.json")
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print(f"FAIL: {what}")


def cli(*args):
    r = subprocess.run([ibvs_bin, *args], capture_output=True, text=True, env={"OMP_NUM_THREADS": "2"})
    if r.returncode != 0:
        sys.exit(f"ibvs {' '.join(args)} failed ({r.returncode}): {r.stderr}")
    return r


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def same_column(name, got, fields, where):
    """got: the module's array; fields: the CSV's texts of that column."""
    if len(got) != len(fields):
        return check(False, f"{where}: {name}: {len(got)} values, the CSV has {len(fields)}")
    if got.dtype == object:  # str columns
        want = np.array(fields, dtype=object)
    elif got.dtype.kind == "f":
        want = np.array([float(f) if f else math.nan for f in fields])
    else:
        want = np.array([int(f) for f in fields], dtype=got.dtype)
    if got.dtype.kind == "f":
        ok = np.array_equal(got, want, equal_nan=True)
    else:
        ok = bool(np.all(got == want))
    if not ok:
        i = next(i for i in range(len(got)) if not (got[i] == want[i] or (got.dtype.kind == "f" and
                                                                            math.isnan(got[i]) and math.isnan(want[i]))))
        check(False, f"{where}: {name}: row {i}: module {got[i]!r}, CSV {fields[i]!r}")


def same_table(columns, path, where):
    header, rows = read_csv(path)
    check(list(columns) == header, f"{where}: columns {list(columns)} != the CSV's {header}")
    for j, name in enumerate(header):
        if name in columns:
            same_column(name, columns[name], [r[j] for r in rows], where)
    return len(rows)


ORIGIN_ONLY = {"command_line", "start_time", "files", "resolved_config"}  # run.json's, not the module's


def same_json(got, want, where, skip=(), complete=False):
    """The keys both have, null in the file being NaN in the module; with complete, every
    key of the file but where it came from is in the module's too."""
    if complete:
        missing = sorted(set(want) - set(got) - ORIGIN_ONLY - set(skip))
        check(not missing, f"{where}: keys of the file missing from the module's: {missing}")
    for k in want.keys() & got.keys():
        if k in skip:
            continue
        g, w = got[k], want[k]
        if isinstance(w, dict):
            same_json(g, w, f"{where}.{k}", skip)
            continue
        if isinstance(g, np.ndarray):
            g = g.tolist()
        if isinstance(w, list):
            w = [math.nan if x is None else x for x in w]
            ok = len(g) == len(w) and all(a == b or (a != a and b != b) for a, b in zip(g, w))
        elif w is None:
            ok = g is None or (isinstance(g, float) and math.isnan(g))
        else:
            ok = g == w
        check(ok, f"{where}.{k}: module {g!r}, file {w!r}")


with tempfile.TemporaryDirectory() as tmp:
    tmp = pathlib.Path(tmp)

    # One trial: trace.csv and run.json.
    cli("run", RUN_CFG, "--out", str(tmp / "run"), "-q")
    r = ibvs.run(RUN_CFG)
    n = same_table(r.trace, tmp / "run/trace.csv", "run")
    check(n > 10, f"run: only {n} trace rows")
    same_json(r.summary, json.loads((tmp / "run/run.json").read_text()), "run.json", skip={"wall_time_s"},
              complete=True)
    # With points hidden: run.json's occlusion counters.
    hide = ['occlusion={"loss_probability": 0.05}']
    cli("run", RUN_CFG, "--set", hide[0], "--out", str(tmp / "hidden"), "-q")
    rh = ibvs.run(RUN_CFG, set=hide)
    same_table(rh.trace, tmp / "hidden/trace.csv", "run with occlusion")
    same_json(rh.summary, json.loads((tmp / "hidden/run.json").read_text()), "run.json with occlusion",
              skip={"wall_time_s"}, complete=True)
    check(rh.summary["occlusion"]["hidden_point_frames"] > 0, "run with occlusion: no point was hidden")
    check(r.status == r.summary["status"] and r.iterations == r.summary["iterations"], "run: status, iterations")
    check(list(r.trace) == ibvs.trace_columns(RUN_CFG), "trace_columns")

    # With --set, from a dict, and from a Config.
    cli("run", RUN_CFG, "--set", "control.gain=0.3", "--set", "estimator.particles=100",
        "--out", str(tmp / "set"), "-q")
    sets = ["control.gain=0.3", "estimator.particles=100"]
    same_table(ibvs.run(RUN_CFG, set=sets).trace, tmp / "set/trace.csv", "run --set")
    as_dict = json.loads(pathlib.Path(RUN_CFG).read_text())
    same_table(ibvs.run(as_dict, set=sets).trace, tmp / "set/trace.csv", "run of a dict --set")
    cfg = ibvs.load(RUN_CFG)
    same_table(ibvs.run(cfg, set=sets).trace, tmp / "set/trace.csv", "run of a Config --set")

    # Monte Carlo: trials.csv and summary.json, for any thread count.
    mc_args = ["--trials", "20", "--set", "estimator.type=ekf"]
    cli("mc", MC_CFG, *mc_args, "--threads", "2", "--out", str(tmp / "mc"), "-q")
    t0 = time.perf_counter()
    s = ibvs.mc(MC_CFG, trials=20, threads=2, set=["estimator.type=ekf"])
    mc_seconds = time.perf_counter() - t0
    check(same_table(s.trials, tmp / "mc/trials.csv", "mc") == 20, "mc: 20 rows")
    same_json(s.summary, json.loads((tmp / "mc/summary.json").read_text()), "summary.json",
              skip={"wall_time_s", "trials_per_second", "command_line"})
    one = ibvs.mc(MC_CFG, trials=20, threads=1, set=["estimator.type=ekf"])
    same_table(one.trials, tmp / "mc/trials.csv", "mc threads=1")

    # Trial K of that mc replayed: `ibvs run CONFIG --trial K`.
    k = 7
    cli("run", MC_CFG, "--set", "estimator.type=ekf", "--trial", str(k), "--out", str(tmp / "trial"), "-q")
    rk = ibvs.run(MC_CFG, trial=k, set=["estimator.type=ekf"])
    same_table(rk.trace, tmp / "trial/trace.csv", f"run --trial {k}")
    check(rk.summary["trial"] == k, "run --trial: summary's trial")
    check(rk.summary["final_error_norm_px"] == s.trials["final_error_norm_px"][k]
          and rk.status == s.trials["status"][k], f"run --trial {k}: the mc's row {k}")

    # A sweep: trials.csv with its cell column, and sweep.csv.
    cli("sweep", SWEEP_CFG, "--trials", "2", "--vary", "monte_carlo.initial_rotation_sigma_deg=10,30",
        "--out", str(tmp / "sweep"), "-q")
    sw = ibvs.sweep(SWEEP_CFG, trials=2, vary={"monte_carlo.initial_rotation_sigma_deg": [10, 30]})
    check(same_table(sw.trials, tmp / "sweep/trials.csv", "sweep") == 16, "sweep: 8 cells x 2 trials")
    same_table(sw.cells, tmp / "sweep/sweep.csv", "sweep.csv")
    same_json(sw.summary, json.loads((tmp / "sweep/summary.json").read_text()), "sweep summary.json",
              skip={"wall_time_s", "trials_per_second", "command_line"})
    c = 5
    # (run has no --vary: the replay takes a cell of the config's own sweep block)
    cli("run", SWEEP_CFG, "--cell", str(c), "--trial", "1", "--out", str(tmp / "cell"), "-q")
    same_table(ibvs.run(SWEEP_CFG, cell=c, trial=1).trace, tmp / "cell/trace.csv", f"run --cell {c} --trial 1")

    # DataFrames (when Debian's python3-pandas is there): what pandas.read_csv makes of the files.
    try:
        import pandas as pd
    except ImportError:
        pd = None
        print("pandas not installed: to_pandas() not checked")
    if pd is not None:
        def same_frame(df, path, where):
            want = pd.read_csv(path, keep_default_na=False, na_values=[""], float_precision="round_trip")
            check(list(df.columns) == list(want.columns), f"{where}: columns")
            for col in want.columns:
                g, w = df[col], want[col]
                if pd.api.types.is_numeric_dtype(w) and pd.api.types.is_numeric_dtype(g):
                    ok = np.array_equal(g.to_numpy(dtype=float), w.to_numpy(dtype=float), equal_nan=True)
                else:
                    ok = list(g.fillna("").astype(str)) == list(w.fillna("").astype(str))
                check(ok, f"{where}: column {col}")
            check(len(df) == len(want), f"{where}: {len(df)} rows, the file {len(want)}")
        same_frame(r.to_pandas(), tmp / "run/trace.csv", "Run.to_pandas")
        same_frame(sw.to_pandas(), tmp / "sweep/trials.csv", "Study.to_pandas")
        same_frame(sw.cells_to_pandas(), tmp / "sweep/sweep.csv", "Study.cells_to_pandas")

    # A config error: ibvs.ConfigError, a ValueError, with the library's message.
    bad = ["control.gain=-1", "control.bogus=1"]
    v = subprocess.run([ibvs_bin, "validate", RUN_CFG] + [a for s_ in bad for a in ("--set", s_)],
                       capture_output=True, text=True)
    try:
        ibvs.load(RUN_CFG, set=bad)
        check(False, "a bad config loaded")
    except ibvs.ConfigError as e:
        check(isinstance(e, ValueError), "ConfigError is a ValueError")
        lines = str(e).strip().splitlines()
        check(lines and all(line in v.stderr for line in lines), f"ConfigError {str(e)!r} vs the CLI's {v.stderr!r}")
        check({p for p, _ in e.problems} == {"/control/gain", "/control/bogus"}, f"problems {e.problems}")
        check(RUN_CFG in str(e) and "/control/gain" in str(e), "the message names the file and the key path")
    try:
        ibvs.run({"name": "x"}, set=["control.gain=2"])
        check(False, "a bad dict ran")
    except ibvs.ConfigError as e:
        check("<dict>" in str(e), f"a dict's errors name <dict>: {e}")

    # The GIL is released while the trials run: this thread keeps ticking meanwhile.
    span = {}

    def work():
        span["t0"] = time.perf_counter()
        ibvs.mc(MC_CFG, trials=60, threads=1, set=["estimator.type=gpf", "estimator.particles=300"])
        span["t1"] = time.perf_counter()

    ticks = []
    th = threading.Thread(target=work)
    th.start()
    while th.is_alive():
        ticks.append(time.perf_counter())
        time.sleep(0.002)
    th.join()
    inside = sum(span["t0"] < t < span["t1"] for t in ticks)  # none if the call held the GIL
    check(inside >= 5, f"GIL: {inside} ticks during a {span['t1'] - span['t0']:.3f} s run")

    # The example share/examples/paper_fig2.py draws its figure (with matplotlib, when it is there).
    try:
        import matplotlib  # noqa: F401
        png = tmp / "figure2.png"
        ex = subprocess.run([sys.executable, str(src / "share/examples/paper_fig2.py"), str(png)],
                            capture_output=True, text=True)
        check(ex.returncode == 0 and png.exists() and png.stat().st_size > 10000,
              f"paper_fig2.py: {ex.returncode} {ex.stderr[-500:]}")
    except ImportError:
        print("matplotlib missing: share/examples/paper_fig2.py not run")

    # pandas when it is there.
    try:
        import pandas  # noqa: F401
        df = s.to_pandas()
        check(list(df.columns) == list(s.trials) and len(df) == 20, "to_pandas: columns and rows")
        check(list(r.to_pandas().columns) == list(r.trace), "Run.to_pandas")
    except ImportError:
        try:
            r.to_pandas()
            check(False, "to_pandas without pandas")
        except ImportError:
            pass

print(f"mc of 20 trials in {mc_seconds:.3f} s; {len(failures)} failure(s)")
sys.exit(1 if failures else 0)
