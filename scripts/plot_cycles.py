"""Figures of the cyclic stages of grainlab runs (imported by plot_run.py).

Reads RUN_DIR/cycles.csv (one row per cycle, written by every run with a cyclic stage) beside the
series that plot_run.py has read, and draws, one colour per run:

  cyclic_loops         q against the stage's axial strain, every cyclic stage (q-eps_a loops)
  cyclic_stress_path   q against p' in the cyclic stages (the stress path)
  cyclic_ru_n          excess pore pressure ratio r_u = 1 - p'/p'0 at each cycle's end (undrained),
                       and the double amplitude of axial strain, against the cycle number

The stresses are the boundary's, the ones the stage was controlled on: the walls' in the
cylinder (q_walls_kPa, p_walls_kPa), the contact stress in the periodic cell.
"""

import csv
import math
import os

FIGURE_NAMES = ("cyclic_loops", "cyclic_stress_path", "cyclic_ru_n")
TITLES = {
    "cyclic_loops": "Cyclic stages: q against axial strain",
    "cyclic_stress_path": "Cyclic stages: stress path",
    "cyclic_ru_n": "Cyclic stages: pore pressure and strain amplitude by cycle",
}


def read_cycles(run_dir):
    """The rows of RUN_DIR/cycles.csv as dicts of floats (stage: str); [] without the file."""
    path = os.path.join(run_dir, "cycles.csv")
    if not os.path.isfile(path):
        return []
    rows = []
    with open(path, newline="", encoding="utf-8") as f:
        for row in csv.DictReader(f):
            rows.append({k: (v if k == "stage" else float(v)) for k, v in row.items()})
    return rows


def boundary_columns(series):
    """The control stresses of the run's boundary: the walls' in the cylinder, else the contacts'."""
    header = series["header"]
    if "q_walls_kPa" in header and "p_walls_kPa" in header:
        return "p_walls_kPa", "q_walls_kPa"
    return "p_contacts_kPa", "q_contacts_kPa"


def cyclic_rows(run):
    """Per cyclic stage of a run: its series rows' stage axial strain, p' and q."""
    stages = []
    for c in run["cycles"]:
        if c["stage"] not in stages:
            stages.append(c["stage"])
    v = run["series"]["values"]
    p_col, q_col = boundary_columns(run["series"])
    out = {}
    for stage in stages:
        idx = [i for i, s in enumerate(v["stage"]) if s == stage]
        out[stage] = {"strain_percent": [100 * v["stage_axial_strain"][i] for i in idx],
                      "p": [v[p_col][i] for i in idx], "q": [v[q_col][i] for i in idx]}
    return out, p_col, q_col


def finite(values):
    return [x if isinstance(x, float) and math.isfinite(x) else None for x in values]


def draw(plt, runs, colors, out_dir, save):
    """Draws the cyclic figures of the runs that have cycles; returns (figures, skipped)."""
    figures, skipped = {}, {}
    with_cycles = []
    for r in runs:
        r["cycles"] = read_cycles(r["dir"])
        if r["cycles"]:
            with_cycles.append(r)
    if not with_cycles:  # no cyclic stage: the figures do not apply (stale ones of an earlier call removed)
        for name in FIGURE_NAMES:
            for ext in ("png", "svg"):
                stale = os.path.join(out_dir, f"{name}.{ext}")
                if os.path.isfile(stale):
                    os.remove(stale)
        return figures, skipped

    # Loops and stress path from the series.
    for name, (xkey, xlabel) in {"cyclic_loops": ("strain_percent", "stage axial strain $\\varepsilon_a$ (%)"),
                                 "cyclic_stress_path": ("p", "mean effective stress p' (kPa)")}.items():
        fig, ax = plt.subplots(figsize=(6.4, 4.6))
        series = []
        for r in with_cycles:
            rows, p_col, q_col = cyclic_rows(r)
            for stage, d in rows.items():
                label = r["name"] if len(rows) == 1 else f"{r['name']}: {stage}"
                ax.plot(d[xkey], d["q"], color=colors[r["name"]], linewidth=1.0, label=label)
                series.append({"run": r["name"], "stage": stage, "x": finite(d[xkey]), "y": finite(d["q"]),
                               "x_column": "stage_axial_strain" if xkey == "strain_percent" else p_col,
                               "y_column": q_col})
        ax.axhline(0.0, color="k", linewidth=0.6)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("deviator stress q (kPa)")
        ax.set_title(TITLES[name])
        ax.legend(loc="best")
        figures[name] = {"files": save(fig, out_dir, name), "series": series}
        plt.close(fig)

    # r_u and the double amplitude against the cycle number, from cycles.csv.
    fig, (ax_ru, ax_da) = plt.subplots(2, 1, figsize=(6.4, 5.4), sharex=True)
    series = []
    for r in with_cycles:
        for stage in dict.fromkeys(c["stage"] for c in r["cycles"]):
            rows = [c for c in r["cycles"] if c["stage"] == stage]
            n = [c["cycle"] for c in rows]
            ru = [c["pore_pressure_ratio"] for c in rows]
            da = [100 * c["axial_strain_double_amplitude"] for c in rows]
            label = r["name"] if len(set(c["stage"] for c in r["cycles"])) == 1 else f"{r['name']}: {stage}"
            # Complete cycles joined; the cycle a liquefaction criterion stopped in, open.
            full = [k for k, c in enumerate(rows) if c["complete"] == 1]
            part = [k for k, c in enumerate(rows) if c["complete"] != 1]
            for ax, y in ((ax_ru, ru), (ax_da, da)):
                if not any(math.isfinite(x) for x in y):
                    continue
                ax.plot([n[k] for k in full], [y[k] for k in full], color=colors[r["name"]], marker="o",
                        markersize=3, linewidth=1.0, label=label)
                ax.plot([n[k] for k in part], [y[k] for k in part], color=colors[r["name"]], marker="o",
                        markersize=6, fillstyle="none", linestyle="none")
            series.append({"run": r["name"], "stage": stage, "cycle": n, "pore_pressure_ratio": finite(ru),
                           "double_amplitude_percent": finite(da),
                           "complete": [c["complete"] == 1 for c in rows]})
    ax_ru.set_ylabel("$r_u = 1 - p'/p'_0$ (-)")
    ax_ru.set_ylim(bottom=0.0)
    ax_da.set_ylabel("double amplitude $\\varepsilon_a$ (%)")
    ax_da.set_xlabel("cycle N (open: the cycle a liquefaction criterion stopped the stage in)")
    ax_da.xaxis.get_major_locator().set_params(integer=True)
    ax_ru.set_title(TITLES["cyclic_ru_n"])
    ax_da.legend(loc="best")
    figures["cyclic_ru_n"] = {"files": save(fig, out_dir, "cyclic_ru_n"), "series": series}
    plt.close(fig)
    return figures, skipped
