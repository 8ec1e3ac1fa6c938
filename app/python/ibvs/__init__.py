"""ibvs from Python: load a config, run one trial or a study, get numpy arrays.

    import ibvs
    cfg = ibvs.load("configs/visp-tutorial.json", set=["control.gain=0.3"])
    r = ibvs.run(cfg)                    # one trial, in memory
    r.status, r.trace["error_norm_px"]   # summary fields and trace columns (numpy)
    s = ibvs.mc("configs/mc/four-points-mc.json", trials=200, threads=4)
    s.trials["status"], s.summary["success_rate"]

The numbers are those of the CLI for the same config and seed: ``run`` gives
trace.csv's columns and run.json's fields, ``mc`` and ``sweep`` trials.csv's
columns and summary.json's fields. The C++ work runs with the GIL released;
Ctrl-C (a notebook's interrupt) stops it and raises KeyboardInterrupt.
A config that is not valid raises ConfigError (a ValueError) whose message
names the file and the key path of every problem. docs/python.md.
"""
import json as _json
import os as _os

import numpy as _np

from . import _ibvs
from ._ibvs import Config, ConfigError, __version__

ConfigError.__module__ = "ibvs"
Config.__module__ = "ibvs"

__all__ = ["Config", "ConfigError", "Run", "Study", "load", "run", "mc", "sweep", "trace_columns",
           "trials_columns", "__version__"]


def _json_default(x):
    # numpy values in a config dict (points as an array, a numpy float gain)
    if hasattr(x, "tolist"):
        return x.tolist()
    raise TypeError(f"a config value of type {type(x).__name__} is not JSON")


def _sets(set):
    if set is None:
        return []
    if isinstance(set, str):
        return [set]
    return [str(s) for s in set]


def load(source, set=None, *, file=None):
    """A checked Config from a JSON file, a dict, or a Config.

    source: a path (str or os.PathLike), a dict (the JSON of a config), or a
      Config (then only the overrides are applied).
    set: overrides as ``ibvs run --set`` takes them: "KEY.PATH=VALUE" strings
      (VALUE is JSON when it parses, else a string), applied in order.
    file: the name a dict goes by in messages (default "<dict>"); relative
      paths in the config (a points file) are relative to its folder.
    Raises ConfigError naming the file and the key path of each problem.
    """
    sets = _sets(set)
    if isinstance(source, Config):
        return _ibvs.with_changes(source, sets, []) if sets else source
    if isinstance(source, dict):
        text = _json.dumps(source, default=_json_default, allow_nan=True)
        return _ibvs.parse(text, file or "<dict>", sets)
    if isinstance(source, (str, _os.PathLike)):
        return _ibvs.load(_os.fspath(source), sets)
    raise TypeError(f"ibvs.load: expected a path, a dict or an ibvs.Config, got {type(source).__name__}")


def _config(source, sets, extra=(), vary=None):
    """load(source, set=sets + extra), then the sweep axes of vary merged in."""
    all_sets = _sets(sets) + list(extra)
    cfg = load(source, all_sets)
    if vary:
        axes = [(str(k), _json.dumps(list(v), default=_json_default)) for k, v in vary.items()]
        cfg = _ibvs.with_changes(cfg, [], axes)
    return cfg


def _pandas():
    try:
        import pandas
    except ImportError as e:
        raise ImportError("to_pandas() needs pandas (apt install python3-pandas); the columns are "
                          "numpy arrays without it") from e
    return pandas


def _text_columns(cols):
    # str columns come as lists from C++: arrays of Python str (dtype object), as pandas holds them
    for k, v in cols.items():
        if isinstance(v, list):
            a = _np.empty(len(v), dtype=object)
            a[:] = v
            cols[k] = a
    return cols


class Run:
    """One trial: ``trace`` (column -> numpy array, trace.csv's columns in its
    order, NaN where trace.csv has an empty field) and ``summary`` (run.json's
    fields without files, command line, start time and resolved config; NaN
    where run.json has null)."""

    def __init__(self, config, raw):
        self.config = config
        self.trace = raw["trace"]
        self.summary = raw["summary"]

    status = property(lambda self: self.summary["status"], doc="converged, max_iterations, feature_lost, ...")
    iterations = property(lambda self: self.summary["iterations"])

    def __getitem__(self, column):
        return self.trace[column]

    def to_pandas(self):
        """The trace as a pandas DataFrame (ImportError without pandas)."""
        return _pandas().DataFrame(self.trace)

    def __repr__(self):
        s = self.summary
        return (f"<ibvs.Run '{s['name']}': {s['status']} after {s['iterations']} iterations, "
                f"{s['rows']} trace rows>")


class Study:
    """An mc or a sweep: ``trials`` (column -> numpy array, trials.csv's
    columns in its order) and ``summary`` (summary.json's fields but the
    command line). A sweep also has ``cells``: sweep.csv's columns."""

    def __init__(self, config, raw):
        self.config = config
        self.trials = _text_columns(raw["trials"])
        self.summary = raw["summary"]
        self.cells = _read_csv_columns(raw["sweep_csv"]) if "sweep_csv" in raw else None

    def to_pandas(self):
        """The trials as a pandas DataFrame (ImportError without pandas)."""
        return _pandas().DataFrame(self.trials)

    def cells_to_pandas(self):
        """A sweep's cells (sweep.csv) as a pandas DataFrame."""
        if self.cells is None:
            raise ValueError("an mc has no cells; only a sweep does")
        return _pandas().DataFrame(self.cells)

    def __repr__(self):
        s = self.summary
        n = len(self.trials["trial"])
        what = "mc" if s["kind"] == "monte_carlo" else f"sweep of {len(s['cells'])} cells"
        return f"<ibvs.Study {what} '{s['name']}': {n} trials>"


def _read_csv_columns(text):
    """A CSV text as columns, as pandas reads them: int64 when every field of
    the column is an integer, else float64 when every one is a number (empty
    fields NaN), else arrays of str."""
    import csv
    import io
    rows = list(csv.reader(io.StringIO(text)))
    header, body = rows[0], rows[1:]
    cols = {}
    for j, name in enumerate(header):
        fields = [r[j] for r in body]
        try:
            cols[name] = _np.array([int(f) for f in fields], dtype=_np.int64)
            continue
        except (ValueError, OverflowError):
            pass
        try:
            cols[name] = _np.array([float(f) if f else _np.nan for f in fields], dtype=float)
        except ValueError:
            a = _np.empty(len(fields), dtype=object)
            a[:] = fields
            cols[name] = a
    return cols


def run(config, *, trial=None, cell=None, set=None, allow_large=False):
    """One trial, as ``ibvs run CONFIG [--trial K [--cell C]] [--set ...]``.

    config: a path, a dict or a Config (see load); set: overrides.
    trial: K replays trial K of ``ibvs mc`` on this config (its drawn start
      and its random stream); None runs the config's own start.
    cell: with trial, trial K of sweep cell C.
    allow_large: run even beyond the trace and memory limits (--allow-large).
    Returns a Run.
    """
    for name, v in (("trial", trial), ("cell", cell)):
        if v is not None and int(v) < 0:
            raise ValueError(f"{name}={v}: expected a number >= 0 (or None)")
    cfg = _config(config, set)
    raw = _ibvs.run(cfg, -1 if trial is None else int(trial), -1 if cell is None else int(cell), bool(allow_large))
    return Run(cfg, raw)


def mc(config, *, trials=None, threads=0, set=None, allow_large=False):
    """Monte Carlo trials, as ``ibvs mc CONFIG [--trials N] [--threads T] [--set ...]``.

    trials: N overrides monte_carlo.trials (as --trials does); threads: OpenMP
    threads (0: OMP_NUM_THREADS or every core). The rows do not depend on it.
    Returns a Study.
    """
    extra = [f"monte_carlo.trials={int(trials)}"] if trials is not None else []
    cfg = _config(config, set, extra)
    return Study(cfg, _ibvs.study(cfg, False, int(threads), bool(allow_large)))


def sweep(config, *, vary=None, trials=None, threads=0, set=None, allow_large=False):
    """A Monte Carlo run per cell of a grid, as ``ibvs sweep CONFIG [--vary KEY=V1,V2,...]``.

    vary: {KEY: [V1, V2, ...]}, each an axis of the grid (replacing the sweep
      block's axis of that key), values as JSON values (numbers, strings, dicts).
    trials: per cell. Returns a Study whose trials have a cell column.
    """
    extra = [f"monte_carlo.trials={int(trials)}"] if trials is not None else []
    cfg = _config(config, set, extra, vary)
    return Study(cfg, _ibvs.study(cfg, True, int(threads), bool(allow_large)))


def trace_columns(config):
    """The columns a trace of this config has (trace.csv's header)."""
    return _ibvs.trace_columns(load(config))


def trials_columns(with_cell=False, occlusion=False):
    """trials.csv's columns (with_cell: a sweep's, with the cell column)."""
    return _ibvs.trials_columns(with_cell, occlusion)
