"""Shared setup of the Python tests (run by ctest as `python -m pytest -q tests/python`).

ctest sets PYTHONPATH to the build tree's python/ folder and GRAINLAB_BINARY to the CLI; run by
hand, the default build folder ./build is used.
"""
import os
import signal
import sys

import pytest

# The Ctrl-C tests raise SIGINT in this process and expect Python's own handler before and after a
# run: a shell's background job starts with SIGINT ignored, and Python then leaves it ignored.
signal.signal(signal.SIGINT, signal.default_int_handler)

SOURCE_DIR = os.environ.get("GRAINLAB_SOURCE_DIR", os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
try:
    import grainlab  # noqa: F401
except ImportError:
    sys.path.insert(0, os.path.join(SOURCE_DIR, "build", "python"))


@pytest.fixture(scope="session")
def grainlab_binary():
    path = os.environ.get("GRAINLAB_BINARY", os.path.join(SOURCE_DIR, "build", "grainlab"))
    if not os.path.exists(path):
        pytest.skip(f"no grainlab binary at {path}")
    return path
