"""The triaxial lab from Python on a small specimen (400 spheres, as tests/lab/triaxial_protocol_test.cpp):
the same series as the CLI, measures, callbacks that stop stages, Ctrl-C and resume."""
import os
import shutil
import signal
import subprocess

import numpy as np
import pytest

import grainlab

SPECIMEN = {
    "particles": 400,
    "grading_diameter_mm": [0.15, 0.30],
    "grading_passing_percent": [0.0, 100.0],
    "allow_small_diameter_ratio": True,
    "p0_kPa": 200.0,
    "compaction_friction": 0.1,
    "growth_steps": 2000,
    "seed": 3,
}
SHEAR = {"name": "shear", "type": "drained", "axial_strain_rate": 5.0, "stop": {"q_kPa": 40.0}}


def small_protocol():
    return {"specimen": SPECIMEN, "stages": [SHEAR], "output": {"every": 100}}


@pytest.fixture(scope="module")
def runs(tmp_path_factory, grainlab_binary):
    """The small protocol run by the CLI and from Python (file and dict), into three directories."""
    root = tmp_path_factory.mktemp("lab")
    protocol_file = root / "small.toml"
    protocol_file.write_text(grainlab.to_toml(small_protocol()))
    subprocess.run([grainlab_binary, "run", str(protocol_file), "-o", str(root / "cli")], check=True,
                   stdout=subprocess.DEVNULL)
    from_file = grainlab.TriaxialTest(str(protocol_file), root / "python", quiet=True)
    assert from_file.run() == 0
    from_dict = grainlab.TriaxialTest(small_protocol(), root / "python-dict", quiet=True)
    assert from_dict.run() == 0
    return {"root": root, "test": from_file, "cli": root / "cli", "python": root / "python", "dict": root / "python-dict"}


def branch(runs, name, stages, **output):
    """A protocol that starts from the small specimen's consolidated state."""
    protocol = {"start": {"state": str(runs["python"] / "consolidated.state")}, "stages": stages,
                "output": {"every": 100, **output}}
    return grainlab.TriaxialTest(protocol, runs["root"] / name, quiet=True)


def test_series_from_python_is_byte_identical_to_the_cli(runs):
    cli = (runs["cli"] / "series.csv").read_bytes()
    for which in ("python", "dict"):
        assert (runs[which] / "series.csv").read_bytes() == cli, which
    rows = cli.count(b"\n") - 1
    print(f"\n  series.csv: {rows} rows, {len(cli)} bytes, identical from the CLI, TriaxialTest(file) and TriaxialTest(dict)")
    assert rows > 5
    for state in ("consolidated.state",):
        assert (runs["python"] / state).read_bytes() == (runs["cli"] / state).read_bytes()


def test_series_summary_and_measures(runs):
    series = grainlab.read_series(runs["python"])
    assert series.dtype["step"] == np.int64 and series.dtype["p_walls_kPa"] == np.float64
    assert series["stage"][0] == "start" and series["stage"][-1] == "shear"
    assert len(series) == (runs["python"] / "series.csv").read_text().count("\n") - 1
    summary = runs["test"].summary()
    assert summary == grainlab.read_summary(runs["python"])
    stage = summary["stages"][0]
    assert stage["name"] == "shear" and stage["stop_reason"].startswith("q reached")
    assert series["q_walls_kPa"][-1] <= stage["end"]["q_walls_kPa"]  # the last row: the last multiple of output.every
    m = runs["test"].measure()
    print(f"\n  end of shear: p'_walls {m['p_walls'] / 1e3:.2f} kPa, q_walls {m['q_walls'] / 1e3:.2f} kPa, "
          f"e {m['void_ratio']:.4f}, Z {m['coordination']:.3f}, eps_a {m['axial_strain']:.5f}")
    assert m["q_walls"] == pytest.approx(stage["end"]["q_walls_kPa"] * 1e3, rel=1e-9)
    assert m["sigma_radial_walls"] == pytest.approx(200e3, rel=0.01)
    assert m["stress_contacts"].shape == (3, 3) and m["coordination"] > 3
    result = runs["test"].stage_results[0]
    assert result["stop_reason"] == stage["stop_reason"] and result["steps"] == stage["steps"]
    assert result["start"]["p"] == pytest.approx(stage["start"]["p_kPa"] * 1e3)


def test_callback_stops_a_stage_and_reads_measurements(runs):
    test = branch(runs, "callback", [dict(SHEAR, stop={"q_kPa": 150.0}), dict(SHEAR, name="after")])
    seen = []

    def stop_at_20_kpa(step):
        q = test.measure()["q_walls"]
        seen.append((step, q))
        return q > 20e3

    def first_stage_calls():
        return [(step, q) for step, q in seen if step <= start_step + first["steps"]]

    start_step = grainlab.load_state(str(runs["python"] / "consolidated.state")).step
    test.run(callback=stop_at_20_kpa, every=100)
    first, second = test.stage_results
    calls = first_stage_calls()
    print(f"\n  callback: {len(calls)} calls, stage stopped at step {calls[-1][0]} with q = {calls[-1][1] / 1e3:.2f} kPa "
          f"({first['stop_reason']}); the next stage: {second['stop_reason']} after {second['steps']} steps")
    assert first["stop_reason"] == "stopped by callback"
    assert first["steps"] % 100 == 0 and 20e3 < first["end"]["q_walls_kPa"] * 1e3 < 40e3
    assert all(q <= 20e3 for _, q in calls[:-1]) and calls[-1][1] > 20e3
    assert len(calls) == first["steps"] // 100
    assert second["name"] == "after" and second["stop_reason"] == "stopped by callback"  # the callback stays set
    assert test.summary()["stages"][0]["stop_reason"] == "stopped by callback"


def test_a_callback_that_never_stops_changes_nothing(runs):
    quiet = branch(runs, "no-callback", [SHEAR])
    quiet.run()
    watched = branch(runs, "watched", [SHEAR])
    calls = []
    watched.run(callback=lambda step: calls.append(step) and False, every=50)
    assert len(calls) > 10
    a = (runs["root"] / "no-callback" / "series.csv").read_bytes()
    assert (runs["root"] / "watched" / "series.csv").read_bytes() == a


def test_run_stage_on_a_loaded_state_with_a_callback(runs):
    test = grainlab.TriaxialTest(small_protocol(), runs["root"] / "unused", quiet=True)
    test.load_start_state(str(runs["python"] / "consolidated.state"))
    p0 = test.measure()["p_contacts"]  # stage start points are contact stresses
    result = test.run_stage({"type": "drained", "axial_strain_rate": 5.0, "stop": {"max_steps": 5000}},
                            callback=lambda step: test.measure()["q_walls"] > 10e3, every=10)
    assert result["stop_reason"] == "stopped by callback" and result["steps"] % 10 == 0
    assert result["start"]["p"] == pytest.approx(p0, rel=1e-9)
    assert 10e3 < test.measure()["q_walls"] < 15e3
    again = test.run_stage(0)  # the protocol's own stage: to q = 40 kPa
    assert again["stop_reason"].startswith("q reached")
    with pytest.raises(IndexError):
        test.run_stage(5)
    with pytest.raises(grainlab.ConfigError, match="axial_strain_rate"):
        test.run_stage({"type": "drained", "stop": {"max_steps": 10}})


def test_a_callback_error_propagates(runs):
    test = branch(runs, "callback-error", [SHEAR])

    def broken(step):
        raise ZeroDivisionError("from the callback")

    with pytest.raises(ZeroDivisionError, match="from the callback"):
        test.run(callback=broken, every=100)


def test_ctrl_c_writes_a_checkpoint_and_resume_ends_identical(runs):
    stages = [dict(SHEAR, stop={"max_steps": 6000})]
    reference = branch(runs, "uninterrupted", stages)
    reference.run()
    test = branch(runs, "interrupted", stages)

    start_step = grainlab.load_state(str(runs["python"] / "consolidated.state")).step

    def ctrl_c(step):  # a deterministic Ctrl-C in the middle of the stage
        if step - start_step == 2500:
            os.kill(os.getpid(), signal.SIGINT)
        return False

    with pytest.raises(KeyboardInterrupt) as interrupted:
        test.run(callback=ctrl_c, every=500)
    checkpoint = interrupted.value.checkpoint
    print(f"\n  interrupted: {interrupted.value}")
    assert os.path.exists(checkpoint) and interrupted.value.signal == signal.SIGINT
    assert checkpoint.endswith(f"step-{start_step + 2500:012d}.state")  # before the next step
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # Python's handler is back
    assert grainlab.resume(str(runs["root"] / "interrupted"), quiet=True) == 0
    a = (runs["root"] / "uninterrupted" / "series.csv").read_bytes()
    assert (runs["root"] / "interrupted" / "series.csv").read_bytes() == a
    shutil.rmtree(runs["root"] / "interrupted")


def test_plot_from_python_draws_what_the_command_draws(runs, grainlab_binary):
    """grainlab.plot is the library call `grainlab plot` makes: the same figures, the same data file."""
    assert grainlab.plot([str(runs["python"])], str(runs["root"] / "figures-python")) == 0
    subprocess.run([grainlab_binary, "plot", str(runs["python"]), "-o", str(runs["root"] / "figures-cli")], check=True,
                   stdout=subprocess.DEVNULL)
    python_files = sorted(p.name for p in (runs["root"] / "figures-python").iterdir())
    assert "plot-data.json" in python_files and any(name.endswith(".png") for name in python_files)
    assert python_files == sorted(p.name for p in (runs["root"] / "figures-cli").iterdir())
    assert (runs["root"] / "figures-python" / "plot-data.json").read_text() == \
        (runs["root"] / "figures-cli" / "plot-data.json").read_text().replace("figures-cli", "figures-python")
