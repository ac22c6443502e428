"""series.csv of a grainlab run, read once for every reader: grainlab.results (NumPy arrays),
scripts/plot_run.py (the figures) and scripts/study_report.py (the report). Pure Python, no
NumPy, so that the scripts can load it by path beside them (it is installed there too).

    table = read(path)   # a run directory or a CSV path
    table["header"]      # the column names (units in the names: docs/protocol-reference.md)
    table["values"]      # {name: [float, ...]}, 'stage' as str; empty fields -> NaN
    table["integer"]     # the names of the columns whose every field is an integer
    table["rows"]        # number of complete rows
    table["dropped_last_line"]  # None, or {"line", "reason"} of an incomplete last line
    rows_as_dicts(table) # [{name: value}, ...]

A malformed file raises SeriesFileError(what) naming the line and column; a last line still being
written (unterminated or short) is left out and reported in "dropped_last_line".
"""

import os

STRING_COLUMNS = {"stage"}


class SeriesFileError(Exception):
    """The file cannot be read as a series; the message says what and where."""


def _number(text):
    """A CSV field as a float: empty -> NaN; nan/inf accepted; anything else must parse."""
    s = text.strip()
    if s == "":
        return float("nan")
    if "_" in s:  # float() would accept digit separators; a CSV writer never emits them
        raise ValueError(s)
    return float(s)


def _is_integer(text):
    s = text.strip()
    return s.isdigit() or (s[:1] == "-" and s[1:].isdigit())


def series_path(run_dir):
    path = os.fspath(run_dir)
    return os.path.join(path, "series.csv") if os.path.isdir(path) else path


def read(run_dir):
    path = series_path(run_dir)
    if not os.path.exists(path):
        raise SeriesFileError("no such file")
    if not os.path.isfile(path):
        raise SeriesFileError("not a regular file")
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except OSError as e:
        raise SeriesFileError(f"cannot read: {e.strerror}") from e
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise SeriesFileError(f"not UTF-8 text (byte {e.start})") from e
    if text.strip() == "":
        raise SeriesFileError("empty file")

    terminated = text.endswith("\n")
    lines = text.split("\n")
    if terminated:
        lines.pop()
    lines = [line[:-1] if line.endswith("\r") else line for line in lines]
    while lines and lines[-1].strip() == "":  # trailing blank lines carry no row
        lines.pop()
        terminated = True

    header = [name.strip() for name in lines[0].split(",")]
    seen = set()
    for i, name in enumerate(header):
        if name == "":
            raise SeriesFileError(f"line 1 (header): column {i + 1} has no name")
        if name in seen:
            raise SeriesFileError(f"line 1 (header): column '{name}' appears twice")
        seen.add(name)
    ncols = len(header)
    if len(lines) == 1 and not terminated:
        raise SeriesFileError("only a header line, unterminated (file still being written?), no data rows")

    values = {name: [] for name in header}
    integer = {name: name not in STRING_COLUMNS for name in header}
    dropped_last = None
    rows = 0
    for lineno in range(2, len(lines) + 1):
        fields = lines[lineno - 1].split(",")
        is_last = lineno == len(lines)
        plural = "" if len(fields) == 1 else "s"
        if len(fields) > ncols:
            raise SeriesFileError(f"line {lineno}: {len(fields)} field{plural}, the header has {ncols}")
        if is_last and (not terminated or len(fields) < ncols):
            dropped_last = {"line": lineno, "reason": "no line end" if not terminated else f"{len(fields)} of {ncols} fields"}
            break
        if len(fields) != ncols:
            raise SeriesFileError(f"line {lineno}: {len(fields)} field{plural}, the header has {ncols}")
        parsed = []
        for name, field in zip(header, fields):
            if name in STRING_COLUMNS:
                parsed.append(field.strip())
                continue
            try:
                parsed.append(_number(field))
            except ValueError:
                raise SeriesFileError(f"line {lineno}: column '{name}': '{field.strip()}' is not a number") from None
            integer[name] = integer[name] and _is_integer(field)
        for name, v in zip(header, parsed):
            values[name].append(v)
        rows += 1
    if rows == 0:
        raise SeriesFileError("no complete data rows")
    return {"path": path, "header": header, "values": values, "rows": rows, "dropped_last_line": dropped_last,
            "integer": [name for name in header if integer[name]]}


def rows_as_dicts(table):
    """The table's rows as dicts {column: value}."""
    names = table["header"]
    columns = [table["values"][n] for n in names]
    return [dict(zip(names, values)) for values in zip(*columns)]
