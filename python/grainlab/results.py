"""A run directory's outputs: series.csv as a NumPy structured array, summary.json as a dict."""
import csv
import json
import os

import numpy as np


def _column(values):
    """The narrowest of int64, float64 and str that holds every value of a column."""
    for kind in (np.int64, np.float64):
        try:
            return np.array([kind(v) for v in values], dtype=kind)
        except ValueError:
            pass
    return np.array(values, dtype=str)


def read_series(run_dir):
    """series.csv of a run directory (or the path of a CSV file) as a structured array.

    One field per column, named as in the header (e.g. 'p_walls_kPa', 'eta_contacts', 'stage');
    integer columns as int64, the stage name as str, the rest float64 (units in the names,
    docs/protocol-reference.md).
    """
    path = os.fspath(run_dir)
    if os.path.isdir(path):
        path = os.path.join(path, "series.csv")
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ValueError(f"{path}: empty series")
    header, body = rows[0], rows[1:]
    columns = [_column([r[k] for r in body]) for k in range(len(header))]
    out = np.empty(len(body), dtype=[(name, c.dtype) for name, c in zip(header, columns)])
    for name, c in zip(header, columns):
        out[name] = c
    return out


def read_summary(run_dir):
    """summary.json of a run directory as a dict (stresses in kPa, as written)."""
    with open(os.path.join(os.fspath(run_dir), "summary.json"), encoding="utf-8") as f:
        return json.load(f)
