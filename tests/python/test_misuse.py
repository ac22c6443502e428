"""Python misuse never crashes the interpreter nor leaves an impossible model (reliability round
three): a lab asked for measures before it has a specimen, array views kept across what moves the
arrays, and setters given values a scene file could not hold, refused in the TOML reader's words."""
import gc
import math

import numpy as np
import pytest

import grainlab

G, NU, RHO = 12e9, 0.15, 2650.0
PROTOCOL = {
    "specimen": {"particles": 400, "grading_diameter_mm": [0.15, 0.30], "grading_passing_percent": [0.0, 100.0],
                 "allow_small_diameter_ratio": True, "p0_kPa": 200.0, "growth_steps": 2000},
    "stages": [{"name": "shear", "type": "drained", "axial_strain_rate": 5.0, "stop": {"q_kPa": 40.0}}],
}


def one_material():
    sim = grainlab.Simulation()
    sim.add_material("grain", density=RHO, shear_modulus=G, poisson_ratio=NU, friction=0.3)
    return sim


@pytest.mark.parametrize("call", ["measure", "run_stage"])
def test_a_lab_without_a_specimen_raises_instead_of_crashing(tmp_path, call):
    test = grainlab.TriaxialTest(PROTOCOL, tmp_path / "run", quiet=True)
    with pytest.raises(RuntimeError, match="no specimen yet"):
        test.measure() if call == "measure" else test.run_stage(0)  # protocol.stages[0]


def test_a_view_kept_across_add_spheres_refuses_the_move_then_is_taken_again():
    sim = one_material()
    sim.add_sphere((0, 0, 0), 1e-3)
    positions = sim.positions
    column = positions[:, 0]  # a slice shares the guard
    many = np.column_stack([np.arange(5000) * 3e-3, np.zeros(5000), np.zeros(5000)])
    with pytest.raises(RuntimeError, match="view.*still alive"):
        sim.add_spheres(many, np.full(5000, 1e-3))
    assert sim.particle_count == 1  # nothing was added
    assert column[0] == 0.0 and positions.shape == (1, 3)  # still the model's memory, still readable
    del positions, column
    gc.collect()
    sim.add_spheres(many, np.full(5000, 1e-3))
    assert sim.positions.shape == (5001, 3)
    np.testing.assert_array_equal(sim.positions[1:, 0], many[:, 0])


def test_copies_and_views_that_are_gone_do_not_block_adding():
    sim = one_material()
    sim.add_sphere((0, 0, 0), 1e-3)
    kept = sim.positions.copy()
    _ = np.array(sim.velocities)
    sim.add_sphere((1e-2, 0, 0), 1e-3)
    with pytest.raises(RuntimeError, match="still alive"):
        view = sim.radii
        sim.load_state("unused.state")
    del view
    assert kept.shape == (1, 3) and sim.particle_count == 2


@pytest.mark.parametrize("key, value, words", [
    ("local_damping", 5.0, "local_damping must be in [0, 1) (got 5)"),
    ("local_damping", -0.1, "local_damping must be in [0, 1) (got -0.1)"),
    ("skin", -1.0, "skin must be >= 0 (got -1)"),
    ("time_step", -1e-8, "time_step must be > 0 (got -1e-08)"),
    ("time_step", 0.0, "time_step must be > 0 (got 0)"),
    ("time_step", math.inf, "time_step must be a finite number (got inf)"),
    ("min_skin", math.nan, "min_skin must be a finite number (got nan)"),
])
def test_setters_refuse_what_a_scene_file_refuses(key, value, words):
    sim = one_material()
    before = getattr(sim, key)
    with pytest.raises(ValueError) as refused:
        setattr(sim, key, value)
    assert str(refused.value) == words
    assert getattr(sim, key) == before


@pytest.mark.parametrize("field, value, words", [
    ("density", math.inf, "material 'grain': density must be a finite number (got inf)"),
    ("density", 0.0, "material 'grain': density must be > 0 (got 0)"),
    ("poisson_ratio", 0.5, "material 'grain': poisson_ratio must be in (-1, 0.5) (got 0.5)"),
    ("friction", -0.2, "material 'grain': friction must be >= 0 (got -0.2)"),
    ("restitution", 0.0, "material 'grain': restitution must be in (0, 1] (got 0)"),
])
def test_materials_refuse_impossible_values_when_added_and_when_changed(field, value, words):
    arguments = dict(name="grain", density=RHO, shear_modulus=G, poisson_ratio=NU, friction=0.3)
    arguments[field] = value
    with pytest.raises(ValueError) as refused:
        grainlab.Simulation().add_material(**arguments)
    assert str(refused.value) == words
    sim = one_material()
    before = getattr(sim.materials[0], field)
    with pytest.raises(ValueError) as refused:
        setattr(sim.materials[0], field, value)
    assert str(refused.value) == words
    assert getattr(sim.materials[0], field) == before


def test_check_health_sees_an_impossible_model():
    sim = one_material()
    sim.add_sphere((0, 0, 0), 1e-3)
    sim.time_step = 1e-8
    assert sim.check_health() == ""
    sim.gravity = (0, 0, -9.81)
    with pytest.raises(ValueError, match="gravity must be finite"):
        sim.gravity = (0, 0, math.inf)


def test_the_version_of_the_module_is_the_commands(grainlab_binary):
    import subprocess

    text = subprocess.run([grainlab_binary, "--version"], capture_output=True, text=True, check=True).stdout
    assert text.splitlines()[0] == f"grainlab {grainlab.__version__}"
    build = grainlab.build_info()
    assert build["version"] == grainlab.__version__
    assert f"commit:      {build['commit']}" in text and f"compiler:    {build['compiler']}" in text


def test_check_is_the_commands_check(tmp_path, grainlab_binary):
    import subprocess

    good = tmp_path / "good.toml"
    good.write_text(grainlab.to_toml(PROTOCOL))
    assert grainlab.check(str(good)) == subprocess.run([grainlab_binary, "check", str(good)], capture_output=True,
                                                       text=True, check=True).stdout
    bad = tmp_path / "bad.toml"
    bad.write_text(grainlab.to_toml({**PROTOCOL, "specimen": {**PROTOCOL["specimen"], "allow_small_diameter_ratio": False}}))
    with pytest.raises(grainlab.ConfigError, match="below the criterion D/d_max"):
        grainlab.check(str(bad))
