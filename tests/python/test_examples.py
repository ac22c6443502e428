"""The Python examples of docs/python.md run (the sweep at a smaller size)."""
import json
import os
import subprocess
import sys

from conftest import SOURCE_DIR

EXAMPLES = os.path.join(SOURCE_DIR, "examples", "python")


def run_example(name, *args):
    return subprocess.run([sys.executable, os.path.join(EXAMPLES, name), *args], check=True, capture_output=True,
                          text=True, env=dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))).stdout


def test_hertz_impact_example():
    out = run_example("hertz_impact.py")
    print("\n" + out)
    assert out.startswith("F_max") and "rebound speed / impact speed = 0.99999" in out


def test_csd_sweep_example_draws_the_onsets(tmp_path):
    out = run_example("csd_sweep.py", "--particles", "400", "--q-kPa", "120", "-o", str(tmp_path))
    print("\n" + out)
    onsets = json.loads((tmp_path / "onsets.json").read_text())
    assert len(onsets) == 1 and 0.3 < onsets[0]["eta"] < 1.2
    assert (tmp_path / "onset-eta.png").stat().st_size > 1000
