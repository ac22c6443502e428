#!/usr/bin/env python3
"""A sweep of the held deviator stress q over branches of one saved specimen (docs/python.md).

Prepares a small specimen once (isotropic consolidation to p'0 = 200 kPa), then branches from its
saved state: drained shearing to each q, and a constant-shear-drained (CSD) stage with that q held
while p' is ramped down, stopped at the sustained instability onset (W2^P windows negative over a
10 kPa fall of p', docs/physics.md §6.2). Draws the onset stress ratio eta = q/p' against q.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/csd_sweep.py -o runs/csd-sweep

1,000 spheres and four q: about two minutes on 2 cores. The figure is OUT/onset-eta.png (+ .svg),
the numbers OUT/onsets.json; each branch is an ordinary run directory (series.csv, summary.json).
"""
import argparse
import json
import math
import os
import time

import grainlab


def specimen_protocol(particles, seed):
    # quick-csd.toml's grading at 1/3 of its size; frictionless compaction gives a dense specimen.
    return {
        "specimen": {
            "particles": particles,
            "grading_diameter_mm": [0.15, 0.30],
            "grading_passing_percent": [0.0, 100.0],
            "allow_small_diameter_ratio": True,  # D/d_max ~ 5.6 at 1,000 spheres
            "p0_kPa": 200.0,
            "compaction_friction": 0.0,
            "seed": seed,
        },
        "output": {"every": 500},
    }


def branch_protocol(state, q_kpa):
    return {
        "start": {"state": state},
        "servo": {"gain_factor": 0.5, "max_strain_rate": 5.0},
        "stages": [
            {"name": "drained", "type": "drained", "axial_strain_rate": 2.0, "stop": {"q_kPa": q_kpa}},
            {"name": "csd", "type": "csd", "csd_mode": "mean_stress_ramp", "mean_stress_rate_kPa_s": 20000.0,
             # the onset ends the branch; the others guard against a specimen that never turns unstable
             "stop": {"instability": True, "q_below_fraction": 0.8, "axial_strain": 0.03, "p_kPa_below": 20.0}},
        ],
        "output": {"every": 500},  # the W2^P window: 500 steps
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", default="runs/csd-sweep", help="output directory")
    parser.add_argument("--particles", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--q-kPa", type=float, nargs="+", default=[80.0, 110.0, 140.0, 170.0], dest="q_kpa")
    args = parser.parse_args()
    os.makedirs(args.output, exist_ok=True)

    start = time.time()
    specimen_dir = os.path.join(args.output, "specimen")
    specimen = grainlab.TriaxialTest(specimen_protocol(args.particles, args.seed), specimen_dir, quiet=True)
    specimen.run()
    m = specimen.measure()
    print(f"specimen: {len(specimen.sim)} spheres, p'0 = {m['p_walls'] / 1e3:.1f} kPa, "
          f"e = {m['void_ratio_interior']:.4f} (interior), {time.time() - start:.0f} s")
    state = os.path.join(specimen_dir, "consolidated.state")

    onsets = []
    for q in args.q_kpa:
        t0 = time.time()
        test = grainlab.TriaxialTest(branch_protocol(state, q), os.path.join(args.output, f"q{q:g}"), quiet=True)
        test.run()
        csd = test.stage_results[1]
        onset = csd["sustained"] or {}
        eta = onset.get("eta", math.nan)
        onsets.append({"q_kPa": q, "held_q_kPa": csd["held_q"] / 1e3, "eta": eta,
                       "p_kPa": onset.get("p", math.nan) / 1e3, "stop_reason": csd["stop_reason"],
                       "first_negative_eta": (csd["first_negative"] or {}).get("eta", math.nan)})
        print(f"q = {q:g} kPa: {csd['stop_reason']} after {csd['steps']} CSD steps, onset eta = {eta:.3f} "
              f"at p' = {onsets[-1]['p_kPa']:.1f} kPa ({time.time() - t0:.0f} s)")

    with open(os.path.join(args.output, "onsets.json"), "w") as f:
        json.dump(onsets, f, indent=2)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    found = [o for o in onsets if not math.isnan(o["eta"])]
    fig, ax = plt.subplots(figsize=(5, 3.6))
    ax.plot([o["held_q_kPa"] for o in found], [o["eta"] for o in found], "o-", label="sustained W2^P < 0")
    ax.plot([o["held_q_kPa"] for o in onsets], [o["first_negative_eta"] for o in onsets], "x", color="grey",
            label="first negative window")
    if found:
        mean = sum(o["eta"] for o in found) / len(found)
        ax.axhline(mean, ls="--", lw=0.8, color="k", label=f"mean eta_IL = {mean:.3f}")
    ax.set_xlabel("held q (kPa)")
    ax.set_ylabel("eta = q / p' at the onset")
    ax.set_title(f"CSD instability onsets, {len(specimen.sim)} spheres")
    ax.legend(fontsize=8)
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(args.output, f"onset-eta.{ext}"), dpi=150)
    print(f"figure: {os.path.join(args.output, 'onset-eta.png')}; total {time.time() - start:.0f} s")


if __name__ == "__main__":
    main()
