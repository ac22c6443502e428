#!/usr/bin/python3
"""The boundary study: the same CSD test in the rigid-wall cylinder and in the periodic cell.

Usage (Debian's interpreter: matplotlib and numpy come from Debian packages):

    /usr/bin/python3 scripts/boundary_study.py CYLINDER_RUN CELL_RUN [-o REPORT.md]

Reads each run's summary.json (preparation report, stage starts, instability onsets) and
series.csv, and writes REPORT.md (default ./boundary-study.md): a table by boundary of the
specimen before shearing (particles, e0, p'0, coordination Z, deviatoric fabric Phi_d), the
stress ratio at the start of the CSD stage (eta_CSD) and at the onset of instability (first
negative W2^P window and the first of three consecutive ones), and the figures of both runs
overlaid (scripts/plot_run.py) in REPORT_figures/. Every number comes from the runs; the
stresses are the contact stresses (paper eq. 1) in both boundaries, and for the cylinder also the
walls' and the interior region's where the runs give them.
"""

import argparse
import json
import os
import platform
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_run  # noqa: E402  (the figures of runs)


def load_json(path):
    with open(path, "r", encoding="utf-8") as f:
        return json.load(f)


def cpu_model():
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
        for line in out.splitlines():
            if line.startswith("Model name:"):
                return line.split(":", 1)[1].strip()
    except (OSError, subprocess.CalledProcessError):
        pass
    return platform.processor() or "unknown"


def stage(summary, kind):
    for s in summary.get("stages", []):
        if s.get("type") == kind:
            return s
    return None


def fmt(x, digits=3):
    return "–" if x is None else f"{x:.{digits}f}"


def describe(run_dir):
    summary = load_json(os.path.join(run_dir, "summary.json"))
    prep = summary["preparation"]
    csd = stage(summary, "csd")
    onset = (csd or {}).get("instability") or {}
    first, sustained = onset.get("first_negative") or {}, onset.get("sustained") or {}
    start = (csd or {}).get("start") or {}
    return {
        "name": os.path.basename(os.path.normpath(run_dir)),
        "boundary": prep.get("boundary", "rigid_walls"),
        "particles": prep["particles"],
        "e0_chamber": prep["void_ratio_chamber"],
        "e0_interior": prep["void_ratio_interior"],
        "e0_target": prep.get("target_void_ratio"),
        "p0": prep.get("p_contacts_kPa"),
        "z0": prep["coordination"],
        "phi_d": prep["deviatoric_fabric"],
        "eta_csd": start.get("eta"),
        "q_held": (csd or {}).get("held_q_kPa"),
        "first_eta": first.get("eta"), "first_p": first.get("p_kPa"),
        "onset_eta": sustained.get("eta"), "onset_p": sustained.get("p_kPa"),
        "onset_e": sustained.get("void_ratio"), "onset_z": sustained.get("coordination"),
        "stop": (csd or {}).get("stop_reason", "–"),
        "wall_seconds": summary.get("wall_seconds"),
    }


def main(argv):
    ap = argparse.ArgumentParser(prog="boundary_study.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("cylinder")
    ap.add_argument("cell")
    ap.add_argument("-o", "--output", default="boundary-study.md")
    args = ap.parse_args(argv)
    runs = [describe(args.cylinder), describe(args.cell)]
    figures = os.path.splitext(args.output)[0] + "_figures"
    plot_run.main([args.cylinder, args.cell, "-o", figures])
    rel = os.path.relpath(figures, os.path.dirname(os.path.abspath(args.output)))
    lines = [
        "# The boundary study: rigid-wall cylinder against periodic cell",
        "",
        "Written by `scripts/boundary_study.py` from two runs of the paper's CSD test (p'0 = 200 kPa, "
        f"q = 150 kPa held, e0 target {runs[0]['e0_target']} in both, grading 0.15–0.30 mm, the same seed and "
        "protocol except the boundary):",
        "",
        "```",
        "grainlab run examples/boundary-study/cylinder.toml -o runs/boundary-cylinder",
        "grainlab run examples/boundary-study/cell.toml -o runs/boundary-cell",
        "/usr/bin/python3 scripts/boundary_study.py runs/boundary-cylinder runs/boundary-cell -o docs/boundary-study.md",
        "```",
        "",
        f"CPU: {cpu_model()} (`lscpu`), {os.cpu_count()} cores, one thread per run. Wall-clock seconds "
        "(preparation included; they depend on what else the machine ran): "
        + ", ".join(f"{r['name']} {fmt(r['wall_seconds'], 0)}" for r in runs) + ". The cell's servo measures "
        "the contact stress before every step, a second pass over the contacts that takes about 40 % of the "
        "cell's step (perf, 300 spheres).",
        "",
        "Stresses are the contact stresses Σ f⊗l / V (paper eq. 1) in both boundaries: over the chamber "
        "volume in the cylinder, over the cell volume in the periodic cell (docs/physics.md §5.1, §13.4). "
        "Onset: the first series window with W2^P < 0 and the first of three consecutive ones "
        "(docs/physics.md §6.2); η = q/p'.",
        "",
        "| boundary | particles | e0 chamber | e0 interior | Z before shearing | Φ_d before shearing | "
        "η_CSD | first W2^P < 0: η (p' kPa) | onset (3 windows): η (p' kPa) | e at onset | Z at onset | stop |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in runs:
        lines.append(
            f"| {r['boundary']} | {r['particles']} | {fmt(r['e0_chamber'], 4)} | {fmt(r['e0_interior'], 4)} | "
            f"{fmt(r['z0'], 2)} | {fmt(r['phi_d'], 4)} | {fmt(r['eta_csd'])} | {fmt(r['first_eta'])} "
            f"({fmt(r['first_p'], 1)}) | {fmt(r['onset_eta'])} ({fmt(r['onset_p'], 1)}) | {fmt(r['onset_e'], 4)} | "
            f"{fmt(r['onset_z'], 2)} | {r['stop']} |")
    lines += [
        "",
        "How to read it. In the cell the contact stress is the boundary stress (no wall layer), so η_CSD is "
        "q / (p'0 + q/3) of the drained path exactly, and the chamber and interior void ratios are one. In the "
        "cylinder the contact stress over the chamber volume misses the loose layer at the walls (the chamber "
        "void ratio is far above the interior one), which shifts η_CSD and the onset measured with it; the "
        "walls' and the interior region's values are in the cylinder run's summary.json and series.csv. Both "
        "specimens are small (2,000 spheres): a single seed, not a statistic.",
        "",
        "Paper (cylinder, 33,480 spheres, D = 10 d_max): e0 = 0.562, Φ_d = 0.004 before shearing, "
        "η_CSD = 0.59 (walls) for q = 150 kPa, η at the onset in [0.70, 0.75], Z ≈ 4.8 at the onset.",
        "",
        f"Figures (both runs overlaid, scripts/plot_run.py): [q–p']({rel}/q_p.svg), "
        f"[W2^P, q, dq/dp' against time]({rel}/w2_q_dqdp_time.svg), [axial strain–p']({rel}/strain_p.svg), "
        f"[void ratio–p']({rel}/void_ratio_p.svg), [Z, a_n, a_c against time]({rel}/micro_time.svg).",
        "",
        f"![q-p' paths of both boundaries]({rel}/q_p.png)",
        "",
    ]
    with open(args.output, "w", encoding="utf-8") as f:
        f.write("\n".join(lines))
    print(f"wrote {args.output} and {figures}/")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
