#!/usr/bin/env python3
"""Two spheres in a head-on elastic impact, scripted step by step (docs/python.md).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/hertz_impact.py

Compares the peak contact force, the peak overlap and the contact duration with Hertz's solution
(docs/physics.md §9): F_max = 4/3 E* sqrt(R*) delta_max^1.5, delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^0.4.
"""
import math

import grainlab

G, NU, RHO = 12e9, 0.15, 2650.0      # the paper's grain: Pa, -, kg/m^3
RADIUS, SPEED = 1e-3, 1.0            # m, closing speed m/s

sim = grainlab.Simulation()
sim.add_material("grain", density=RHO, shear_modulus=G, poisson_ratio=NU, friction=0.3)
sim.add_sphere((-RADIUS - 1e-6, 0, 0), RADIUS, velocity=(0.5 * SPEED, 0, 0))
sim.add_sphere((RADIUS + 1e-6, 0, 0), RADIUS, velocity=(-0.5 * SPEED, 0, 0))

m_eff, r_eff, e_eff = 0.5 * sim.masses[0], 0.5 * RADIUS, G / (1 - NU)   # m*, R*, E* of two equal spheres
delta_max = (15 * m_eff * SPEED**2 / (16 * e_eff * math.sqrt(r_eff))) ** 0.4
force_max = 4 / 3 * e_eff * math.sqrt(r_eff) * delta_max**1.5
duration = 2.868 * (m_eff**2 / (r_eff * e_eff**2 * SPEED)) ** 0.2

sim.time_step = duration / 2000      # 2,000 steps per contact
sim.skin = 0.1 * RADIUS
sim.initialize()

peak_force = peak_overlap = 0.0
touching = 0
while True:
    sim.advance()
    c = sim.contacts()
    if len(c["overlap"]):
        touching += 1
        peak_force = max(peak_force, c["normal_force"][0])
        peak_overlap = max(peak_overlap, c["overlap"][0])
    elif touching:
        break

print(f"F_max     {peak_force:.6g} N   (Hertz {force_max:.6g} N, {peak_force / force_max - 1:+.1e})")
print(f"delta_max {peak_overlap:.6g} m   (Hertz {delta_max:.6g} m, {peak_overlap / delta_max - 1:+.1e})")
print(f"t_c       {touching * sim.time_step:.6g} s   (Hertz {duration:.6g} s)")
print(f"rebound speed / impact speed = {(sim.velocities[1, 0] - sim.velocities[0, 0]) / SPEED:.9f}")
