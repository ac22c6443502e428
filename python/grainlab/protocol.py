"""Protocols from Python dicts, with the validation of protocol files.

A dict with the keys of a protocol file (docs/protocol-reference.md) is written as TOML and read
by load_protocol, so that every check and every message is the file's, naming the key:
    ConfigError: .../protocol.toml:14: key 'stages[0].stop.q_kPa': target stress must be > 0 kPa (got -5)
Line numbers refer to the written TOML (grainlab.to_toml(d) shows it).
"""
import json
import math
import os
import re
import tempfile

from ._grainlab import load_protocol

_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")
# Temporary protocol files live as long as the interpreter: TriaxialTest.run() copies the
# protocol into the run directory, which may happen long after the dict was read.
_temporary_dirs = []


def _key(k):
    k = str(k)
    return k if _BARE_KEY.match(k) else json.dumps(k)


def _value(v, where):
    if hasattr(v, "item") and not isinstance(v, (list, tuple, dict)):  # NumPy scalars and 0-d arrays
        v = v.item() if getattr(v, "ndim", 0) == 0 else v.tolist()
    if hasattr(v, "tolist"):
        v = v.tolist()
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, (str, os.PathLike)):
        return json.dumps(os.fspath(v))  # a JSON string is a TOML basic string
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x, where) for x in v) + "]"
    raise TypeError(f"protocol key '{where}': cannot write a {type(v).__name__} as TOML")


def _is_table_array(v):
    return isinstance(v, (list, tuple)) and len(v) > 0 and all(isinstance(x, dict) for x in v)


def _emit(table, prefix, lines):
    # Plain keys first, then sub-tables, then arrays of tables (TOML's order of definition).
    for k, v in table.items():
        if not isinstance(v, dict) and not _is_table_array(v):
            lines.append(f"{_key(k)} = {_value(v, prefix + str(k))}")
    for k, v in table.items():
        if isinstance(v, dict):
            name = prefix + _key(k)
            lines.append(f"\n[{name}]")
            _emit(v, name + ".", lines)
    for k, v in table.items():
        if _is_table_array(v):
            name = prefix + _key(k)
            for item in v:
                lines.append(f"\n[[{name}]]")
                _emit(item, name + ".", lines)


def to_toml(d):
    """The TOML text of a protocol dict (nested dicts = tables, lists of dicts = [[arrays]])."""
    if not isinstance(d, dict):
        raise TypeError("a protocol is a dict of the protocol file's tables and keys")
    lines = []
    _emit(d, "", lines)
    return "\n".join(lines).lstrip("\n") + "\n"


def protocol_from_dict(d, path=None):
    """A ProtocolSpec from a dict with the keys of a protocol file, validated as a file is.

    path: where to write the TOML (default: a temporary file kept until the interpreter exits).
    Raises grainlab.ConfigError with the file, line, key and reason of the first problem.
    """
    if path is None:
        directory = tempfile.TemporaryDirectory(prefix="grainlab-protocol-")
        _temporary_dirs.append(directory)
        path = os.path.join(directory.name, "protocol.toml")
    path = os.fspath(path)
    with open(path, "w", encoding="utf-8") as f:
        f.write(to_toml(d))
    return load_protocol(path)


def stage_from_dict(stage):
    """A StageSpec from a dict with the keys of one [[stages]] table (messages name stages[0])."""
    if not isinstance(stage, dict):
        raise TypeError("a stage is a StageSpec, an index into protocol.stages or a dict of [[stages]] keys")
    # [start] is required by a protocol; its state is not read here.
    return protocol_from_dict({"start": {"state": "unused.state"}, "stages": [stage]}).stages[0]
