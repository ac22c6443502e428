"""grainlab: a DEM engine for geomechanics laboratory tests (docs/python.md).

The compiled module (_grainlab) holds the engine and the lab; this package adds what is
plain Python: protocols from dicts (validated exactly as protocol files are), and the run
directory's series.csv and summary.json as NumPy arrays and dicts.

Build tree use: ``PYTHONPATH=build/python /usr/bin/python3 -c "import grainlab"``.
"""
from ._grainlab import (  # noqa: F401  (the public API)
    ConfigError,
    Material,
    ProtocolSpec,
    Simulation,
    StageSpec,
    TriaxialTest,
    Wall,
    __version__,
    build_info,
    check,
    load_protocol,
    load_scene,
    load_state,
    plot,
    rayleigh_time_step,
    resume,
    set_simd_level,
    simd_level,
    standard_workload,
    supported_simd_levels,
)
from .protocol import protocol_from_dict, stage_from_dict, to_toml  # noqa: F401
from .results import read_series, read_summary  # noqa: F401


def _summary(self):
    """The run directory's summary.json as a dict."""
    return read_summary(self.output_dir)


def _series(self):
    """The run directory's series.csv as a NumPy structured array."""
    return read_series(self.output_dir)


TriaxialTest.summary = _summary
TriaxialTest.series = _series
