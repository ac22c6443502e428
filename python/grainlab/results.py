"""A run directory's outputs: series.csv as a NumPy structured array, summary.json as a dict."""
import json
import os

import numpy as np

from . import series_file


def read_series(run_dir):
    """series.csv of a run directory (or the path of a CSV file) as a structured array.

    One field per column, named as in the header (e.g. 'p_walls_kPa', 'eta_contacts', 'stage');
    integer columns as int64, the stage name as str, the rest float64 (units in the names,
    docs/protocol-reference.md). Read by grainlab.series_file, the reader of the figures and the
    report too; a malformed file raises ValueError naming the line, an incomplete last line (a run
    still writing) is left out.
    """
    try:
        table = series_file.read(run_dir)
    except series_file.SeriesFileError as e:
        raise ValueError(f"{series_file.series_path(run_dir)}: {e}") from None
    header, values = table["header"], table["values"]
    integer = set(table["integer"])
    columns = [np.array(values[n], dtype=str) if n in series_file.STRING_COLUMNS
               else np.array(values[n], dtype=np.int64 if n in integer else np.float64) for n in header]
    out = np.empty(table["rows"], dtype=[(name, c.dtype) for name, c in zip(header, columns)])
    for name, c in zip(header, columns):
        out[name] = c
    return out


def read_summary(run_dir):
    """summary.json of a run directory as a dict (stresses in kPa, as written)."""
    with open(os.path.join(os.fspath(run_dir), "summary.json"), encoding="utf-8") as f:
        return json.load(f)
