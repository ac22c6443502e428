"""The engine from Python: a scripted Hertz impact, array views, contacts, walls, state files."""
import math
import os
import signal
import threading

import numpy as np
import pytest

import grainlab

# The paper's grain (tests/support/models.hpp): G = 12 GPa, nu = 0.15, rho = 2650 kg/m^3.
G, NU, RHO = 12e9, 0.15, 2650.0


def hertz_impact(effective_mass, effective_radius, effective_youngs, speed):
    """Hertz's elastic impact (docs/physics.md §9): delta_max, F_max, t_c."""
    delta = (15 * effective_mass * speed**2 / (16 * effective_youngs * math.sqrt(effective_radius))) ** 0.4
    force = 4 / 3 * effective_youngs * math.sqrt(effective_radius) * delta**1.5
    duration = 2.868 * (effective_mass**2 / (effective_radius * effective_youngs**2 * speed)) ** 0.2
    return delta, force, duration


def two_spheres(radius=1e-3, speed=1.0):
    """Two identical spheres closing head-on at `speed` (tests/contact/hertz_impact_test.cpp)."""
    sim = grainlab.Simulation()
    sim.add_material("grain", density=RHO, shear_modulus=G, poisson_ratio=NU, friction=0.3)
    sim.add_sphere((-radius - 1e-6, 0, 0), radius, velocity=(0.5 * speed, 0, 0))
    sim.add_sphere((radius + 1e-6, 0, 0), radius, velocity=(-0.5 * speed, 0, 0))
    return sim


def test_hertz_head_on_impact_matches_analytic_peak_force():
    radius, speed = 1e-3, 1.0
    sim = two_spheres(radius, speed)
    mass = sim.masses[0]
    delta_max, force_max, duration = hertz_impact(0.5 * mass, 0.5 * radius, G / (1 - NU), speed)
    sim.time_step = duration / 2000  # discretisation error of t_c well below 0.1 %
    sim.skin = 0.1 * radius
    sim.initialize()
    assert sim.time_step < grainlab.rayleigh_time_step(radius, RHO, G, NU)
    forces = sim.forces  # a view: it follows the model step by step
    peak_force = peak_overlap = 0.0
    touching_steps = 0
    started = False
    for _ in range(20000):
        sim.advance()
        c = sim.contacts()
        if len(c["overlap"]):
            started = True
            touching_steps += 1
            peak_overlap = max(peak_overlap, c["overlap"][0])
            peak_force = max(peak_force, c["normal_force"][0])
            assert forces[1, 0] == pytest.approx(c["force_on_j"][0, 0], rel=1e-12)
        elif started:
            break
    rebound = sim.velocities[1, 0] - sim.velocities[0, 0]
    errors = (peak_force / force_max - 1, peak_overlap / delta_max - 1, touching_steps * sim.time_step / duration - 1)
    print(f"\n  Hertz impact from Python: F_max {peak_force:.6g} N (Hertz {force_max:.6g}), relative errors: "
          f"F_max {errors[0]:+.2e}, delta_max {errors[1]:+.2e}, t_c {errors[2]:+.2e}; "
          f"rebound/impact - 1 = {rebound / speed - 1:+.2e}")
    assert abs(errors[0]) < 1e-3
    assert abs(errors[1]) < 1e-3
    assert abs(errors[2]) < 2e-3
    assert rebound / speed == pytest.approx(1.0, abs=1e-6)


def test_arrays_are_views_that_follow_the_model_and_writes_take_effect():
    sim = two_spheres()
    sim.time_step = 1e-8
    sim.skin = 1e-4
    sim.initialize()
    positions, velocities = sim.positions, sim.velocities
    assert positions.shape == (2, 3) and positions.dtype == np.float64
    assert np.shares_memory(positions, sim.positions)  # no copy: the model's own storage
    x0 = positions.copy()
    sim.advance(10)
    assert sim.step == 10 and sim.time == pytest.approx(10e-8)
    np.testing.assert_allclose(positions[:, 0] - x0[:, 0], [0.5 * 10e-8, -0.5 * 10e-8], rtol=1e-9)
    # A velocity written from Python is the model's velocity at the next step.
    velocities[:] = 0.0
    velocities[0, 2] = 2.0
    before = positions.copy()
    sim.advance(5)
    np.testing.assert_allclose(positions[0, 2] - before[0, 2], 2.0 * 5e-8, rtol=1e-9)
    assert positions[1, 2] == before[1, 2]
    # Derived or computed arrays are read-only.
    for name in ("forces", "torques", "radii", "masses", "ids"):
        with pytest.raises(ValueError):
            getattr(sim, name)[0] = 1
    assert list(sim.ids) == [0, 1]
    # The view keeps the model alive.
    view = two_spheres().radii
    assert view[0] == 1e-3


def test_sphere_on_a_plane_wall_contact_and_wall_force():
    sim = grainlab.Simulation()
    sim.add_material("grain", RHO, G, NU, 0.3)
    radius = 1e-3
    sim.add_sphere((0, 0, radius - 1e-6), radius)  # 1 um overlap with the plane z = 0
    k = sim.add_plane((0, 0, 0), (0, 0, 2.0), name="floor")
    sim.time_step = 1e-8
    sim.initialize()
    wc = sim.wall_contacts()
    assert list(wc["particle"]) == [0] and list(wc["wall"]) == [k]
    np.testing.assert_allclose(wc["normal"][0], [0, 0, 1])
    assert wc["overlap"][0] == pytest.approx(1e-6)
    np.testing.assert_allclose(wc["point"][0], [0, 0, -0.5e-6], atol=1e-15)
    assert wc["force_on_particle"][0, 2] > 0
    wall = sim.walls[k]
    assert wall.type == "plane" and wall.name == "floor" and wall.normal == [0, 0, 1]
    np.testing.assert_allclose(wall.force, -wc["force_on_particle"][0])
    np.testing.assert_allclose(sim.wall_forces()[k], wall.force)
    assert wall.contact_count == 1
    k_cylinder = sim.add_cylinder(5e-3, z_min=-1, z_max=1)
    cyl = sim.walls[k_cylinder]
    assert cyl.type == "cylinder" and cyl.radius == 5e-3


def test_state_file_round_trip_continues_bit_identically(tmp_path):
    a = two_spheres()
    a.time_step = 1e-8
    a.skin = 1e-4
    a.initialize()
    a.advance(500)
    path = str(tmp_path / "impact.state")
    a.save_state(path)
    b = grainlab.load_state(path)
    c = grainlab.Simulation()
    c.load_state(path)
    assert b.step == 500 and c.step == 500
    for s in (a, b, c):
        s.advance(1000)
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.forces, c.forces)


def test_adaptive_skin_moves_the_skin_and_not_the_trajectory():
    # Head-on impact with a fixed skin and with the skin chosen at each rebuild: the same bits.
    # 20 um of skin lasts 2,000 steps at 1 m/s relative: s* = sqrt(3 d_min w) = 7.7 um after it.
    fixed, adaptive = two_spheres(), two_spheres()
    for s in (fixed, adaptive):
        s.time_step = 1e-8
        s.skin = 2e-5
    adaptive.min_skin = 1e-7
    fixed.initialize()
    adaptive.initialize()
    skins = set()
    for _ in range(600):
        fixed.advance(10)
        adaptive.advance(10)
        skins.add(adaptive.list_skin)
    print(f"\n  adaptive skin: {len(skins)} values in [{min(skins):.3g}, {max(skins):.3g}] m, "
          f"{adaptive.neighbor_builds} builds against {fixed.neighbor_builds} at a fixed 2e-5 m")
    assert len(skins) > 1 and min(skins) >= 1e-7 and max(skins) <= 2e-5
    assert adaptive.list_skin == pytest.approx(7.746e-6, rel=0.01)  # the steady balance
    assert fixed.list_skin == 2e-5
    np.testing.assert_array_equal(fixed.positions, adaptive.positions)
    np.testing.assert_array_equal(fixed.velocities, adaptive.velocities)


def test_scene_file_loads_initialised(tmp_path):
    scene = tmp_path / "scene.toml"
    scene.write_text(
        '[simulation]\ntime_step = 1e-8\nsteps = 10\n'
        '[[materials]]\nname = "grain"\ndensity = 2650.0\nshear_modulus = 12e9\npoisson_ratio = 0.15\nfriction = 0.3\n'
        '[[particles]]\nposition = [0.0, 0.0, 0.0]\nradius = 1e-3\nvelocity = [0.0, 0.0, -1.0]\nmaterial = "grain"\n'
    )
    try:
        sim = grainlab.load_scene(str(scene))
    except grainlab.ConfigError as e:  # the scene format is docs/scene-reference.md's
        pytest.fail(str(e))
    assert len(sim) == 1 and sim.time_step == 1e-8
    sim.advance(10)
    assert sim.positions[0, 2] == pytest.approx(-1e-7)
    bad = tmp_path / "bad.toml"
    bad.write_text(scene.read_text().replace("poisson_ratio = 0.15", "poisson_rato = 0.15"))
    with pytest.raises(grainlab.ConfigError, match="did you mean 'poisson_ratio'"):
        grainlab.load_scene(str(bad))


def test_errors_are_python_exceptions():
    sim = grainlab.Simulation()
    with pytest.raises(ValueError, match="material index 0 out of range"):
        sim.add_sphere((0, 0, 0), 1e-3)
    sim.add_material("grain", RHO, G, NU, 0.3)
    with pytest.raises(ValueError):
        sim.add_material("bad", -1.0, G, NU, 0.3)
    with pytest.raises(RuntimeError, match="cannot|No such|open"):
        grainlab.load_state("/nonexistent/grainlab.state")


def test_ctrl_c_during_advance_raises_keyboard_interrupt():
    sim = two_spheres()
    sim.time_step = 1e-9
    sim.skin = 1e-4
    sim.initialize()
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            sim.advance(10**12)
    finally:
        timer.cancel()
    assert sim.step % 100 == 0 and sim.step > 0  # stopped between blocks of 100 steps


def test_views_stay_valid_across_spatial_sorts_and_ids_follow_the_rows():
    # >= 4096 particles are sorted along a Morton curve every sort_every steps: the rows change
    # order, the storage (and so every view) stays; ids tell which particle a row holds.
    rng = np.random.default_rng(7)
    n, spacing, radius = 4096, 3e-3, 1e-3
    lattice = spacing * np.stack(np.meshgrid(*[np.arange(16)] * 3, indexing="ij"), axis=-1).reshape(-1, 3)
    order = rng.permutation(n)
    sim = grainlab.Simulation()
    sim.add_material("grain", RHO, G, NU, 0.3)
    velocities = rng.normal(0, 0.01, (n, 3))
    ids = sim.add_spheres(lattice[order], np.full(n, radius), velocities=velocities)
    assert list(ids) == list(range(n))
    sim.time_step = 1e-7
    sim.skin = 1e-4
    sim.sort_every = 10
    sim.initialize()
    positions, row_ids = sim.positions, sim.ids
    sorts = sim.sort_count
    sim.advance(20)
    assert sim.sort_count == sorts + 2 and not np.array_equal(row_ids, np.arange(n))
    assert np.shares_memory(positions, sim.positions) and np.shares_memory(row_ids, sim.ids)
    by_id = np.empty_like(positions)
    by_id[row_ids] = positions
    np.testing.assert_allclose(by_id, lattice[order] + 20 * 1e-7 * velocities, rtol=0, atol=1e-15)


def test_periodic_cell_carries_particles_with_its_velocity_gradient():
    """Affine flow (docs/physics.md §13.1): spheres far apart at rest keep their fractional
    coordinates in a deforming cell (to round-off, 1e-12), and their velocities stay zero."""
    sim = grainlab.Simulation()
    sim.add_material("grain", density=RHO, shear_modulus=G, poisson_ratio=NU, friction=0.3)
    edge, radius = 1e-3, 5e-5
    for x in (0.1, 0.4, 0.7):
        sim.add_sphere((x * edge, (1 - x) * edge, 0.5 * edge), radius)
    sim.set_periodic_box((0, 0, 0), (edge, edge, edge))
    sim.velocity_gradient = (200.0, -100.0, 50.0)
    sim.time_step = 1e-7
    sim.skin = 1e-5
    sim.initialize()
    start = np.array(sim.positions) / edge
    for _ in range(1000):
        sim.advance()
    lo, hi = sim.periodic_box
    fraction = (np.array(sim.positions) - np.array(lo)) / (np.array(hi) - np.array(lo))
    drift = np.abs(fraction - start).max()
    print(f"\n  deforming cell from Python: edges {np.array(hi) - np.array(lo)} m, fractional drift {drift:.2e}")
    assert drift < 1e-12
    assert np.all(np.array(sim.velocities) == 0.0)
    assert sim.velocity_gradient == pytest.approx((200.0, -100.0, 50.0))
    assert hi[0] - lo[0] == pytest.approx(edge * (1 + 1e-7 * 200.0) ** 1000, rel=1e-12)
    assert sim.friction_dissipation == 0.0


def test_every_simd_level_gives_the_same_bits_and_an_unavailable_one_is_refused():
    """The SIMD level from Python (util/simd_level.hpp): each level the CPU runs gives the
    same trajectory, bit for bit, on a small sheared cloud; unknown or unavailable levels raise."""
    levels = grainlab.supported_simd_levels()
    assert levels[0] == "baseline" and grainlab.simd_level() in levels
    before = grainlab.simd_level()

    def run(level):
        grainlab.set_simd_level(level)
        sim = grainlab.Simulation()
        sim.add_material("grain", density=RHO, shear_modulus=G, poisson_ratio=NU, friction=0.3)
        rng = np.random.default_rng(3)
        for k in range(300):  # a 10 x 10 x 3 lattice, touching, with random velocities
            x = (2.0e-4 * (k % 10), 2.0e-4 * ((k // 10) % 10), 2.0e-4 * (k // 100))
            sim.add_sphere(x, 1.01e-4, velocity=tuple(rng.uniform(-0.5, 0.5, 3)))
        sim.time_step = 1e-8
        sim.skin = 1e-5
        sim.initialize()
        sim.advance(400)
        return sim.positions.copy(), sim.velocities.copy(), sim.forces.copy()

    try:
        reference = run("baseline")
        for level in levels[1:]:
            for a, b in zip(reference, run(level)):
                np.testing.assert_array_equal(a, b)
        for bad in ("sse9", "avx512") if "avx512" not in levels else ("sse9",):
            with pytest.raises(ValueError, match="baseline"):
                grainlab.set_simd_level(bad)
    finally:
        grainlab.set_simd_level(before)
