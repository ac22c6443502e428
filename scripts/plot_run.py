#!/usr/bin/python3
"""Figures of grainlab triaxial runs, after Allulakshmi et al. (2021).

Usage (Debian's interpreter: matplotlib and numpy come from Debian packages):

    /usr/bin/python3 scripts/plot_run.py RUN_DIR [RUN_DIR ...] [-o OUT_DIR]

Reads RUN_DIR/series.csv and RUN_DIR/summary.json of every run and draws, overlaid (one colour
per run, legend = run directory name), as PNG and SVG in OUT_DIR (default RUN_DIR/figures for one
run, ./figures-compare for several):

  q_p                 q-p' path, CSD start (diamond), instability onset (cross), instability
                      line through the origin, q = eta_IL p', least squares through the onsets
                      (paper Figs 2, 4a, 5a, 6)
  w2_q_dqdp_time      particle-scale second-order work, q and dq/dp' against time (Fig 3)
  strain_p            axial strain (%) against p' (Figs 4b, 5b)
  void_ratio_p        void ratio against p' (Fig 4c)
  micro_time          coordination, a_n, a_c against time (Fig 7)
  eta_e_instability   stress ratio at instability against void ratio at instability (Fig 8)

and, for runs with cyclic stages (RUN_DIR/cycles.csv; scripts/plot_cycles.py): cyclic_loops
(q-eps_a loops), cyclic_stress_path (q-p'), cyclic_ru_n (r_u and the double amplitude of axial
strain against the cycle number).

and OUT_DIR/plot-data.json, the exact arrays plotted (per figure, panel, run: x and y, marker
coordinates, the fitted slope), so that tests can check what was drawn.

Input errors (no series.csv, empty file, a required column missing, a malformed row) print
"error: RUN_DIR/series.csv: <what>" and exit 1 before anything is drawn.  A series still being
written (last line unterminated or short) is plotted up to its last complete line, with a note.
summary.json is optional (no markers without it).  Figures without any data are skipped with a
note (and stale files of that name in OUT_DIR are removed).
"""

import argparse
import json
import math
import os
import sys

_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, _HERE)
# The series reader of grainlab.results: beside this script where installed, in the source tree's
# python/grainlab/ otherwise.
sys.path.insert(1, os.path.join(_HERE, "..", "python", "grainlab"))
import plot_cycles  # noqa: E402  (beside this script, installed with it)
import series_file  # noqa: E402

# Columns without which no figure can be drawn; the others (micromechanics) are optional.
REQUIRED_COLUMNS = ("time_s", "stage", "axial_strain", "void_ratio", "p_contacts_kPa", "q_contacts_kPa")

FIGURE_NAMES = ("q_p", "w2_q_dqdp_time", "strain_p", "void_ratio_p", "micro_time", "eta_e_instability")


class InputError(Exception):
    """A run's input cannot be plotted; the message is the full 'error: ...' line."""


def note(message):
    print(f"note: {message}", file=sys.stderr)


# --------------------------------------------------------------------------------------------
# Reading


def read_series(run_dir):
    """series.csv of a run (grainlab's one reader, series_file), with the columns the figures need."""
    path = series_file.series_path(run_dir)
    try:
        table = series_file.read(run_dir)
    except series_file.SeriesFileError as e:
        what = str(e)
        if what == "no such file" and not os.path.isdir(run_dir):
            what += f" (no directory {run_dir})"
        raise InputError(f"error: {path}: {what}") from None
    missing = [c for c in REQUIRED_COLUMNS if c not in table["header"]]
    if missing:
        raise InputError(f"error: {path}: header lacks required column" + ("s " if len(missing) > 1 else " ") +
                         ", ".join(f"'{c}'" for c in missing))
    dropped = table["dropped_last_line"]
    if dropped:
        note(f"{path}: last line {dropped['line']} is incomplete ({dropped['reason']}; still being written?); "
             f"plotting the {table['rows']} complete rows")
    return table


def number(d, *keys):
    """First finite number under one of keys in dict d, else None."""
    if not isinstance(d, dict):
        return None
    for k in keys:
        v = d.get(k)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            continue
        v = float(v)
        if math.isfinite(v):
            return v
    return None


def point_record(d):
    return {
        "time_s": number(d, "time_s"),
        "step": number(d, "step"),
        "p_kPa": number(d, "p_kPa", "p_contacts_kPa"),
        "q_kPa": number(d, "q_kPa", "q_contacts_kPa"),
        "eta": number(d, "eta", "eta_contacts"),
        "void_ratio": number(d, "void_ratio"),
        "axial_strain": number(d, "axial_strain"),
        "coordination": number(d, "coordination"),
    }


def read_summary(run_dir):
    """Markers of the CSD stages: [{'kind': 'csd_start'|'instability', 'stage', ...point}]."""
    path = os.path.join(run_dir, "summary.json")
    if not os.path.isfile(path):
        note(f"{path}: not found; no CSD start or instability markers for this run")
        return []
    try:
        with open(path, "r", encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError) as e:
        note(f"{path}: unreadable ({e}); no markers for this run")
        return []
    stages = data.get("stages") if isinstance(data, dict) else None
    if not isinstance(stages, list):
        note(f"{path}: no 'stages' list; no markers for this run")
        return []
    markers = []
    for index, stage in enumerate(stages):
        if not isinstance(stage, dict) or stage.get("type") != "csd":
            continue
        name = stage.get("name") if isinstance(stage.get("name"), str) else f"stage {index}"
        if isinstance(stage.get("start"), dict):
            markers.append({"kind": "csd_start", "stage": name, **point_record(stage["start"])})
        instability = stage.get("instability")
        if isinstance(instability, dict):
            for criterion in ("sustained", "first_negative"):
                onset = instability.get(criterion)
                if isinstance(onset, dict):
                    markers.append({"kind": "instability", "criterion": criterion, "stage": name,
                                    **point_record(onset)})
                    break
    return markers


# --------------------------------------------------------------------------------------------
# Figures: every figure is a list of panels; a panel draws one (x, y) column pair per run plus
# markers taken from the summary.

TIME = ("time_s", 1.0, "time t (s)")
P = ("p_contacts_kPa", 1.0, "mean effective stress p' (kPa)")

# name -> (panels, characteristic panel names: the figure is skipped if none of them has data)
# panel: (name, x (column, scale, label), y (column, scale, label), marker y key, options)
FIGURES = {
    "q_p": ([("q_p", P, ("q_contacts_kPa", 1.0, "deviatoric stress q (kPa)"), "q_kPa", {"origin": True})],
            ("q_p",)),
    "w2_q_dqdp_time": ([
        ("w2", TIME, ("w2_particle_scale_J", 1.0, "second-order work $W_2^P$ (J)"), None, {"zero_line": True}),
        ("q", TIME, ("q_contacts_kPa", 1.0, "q (kPa)"), "q_kPa", {}),
        ("dq_dp", TIME, ("dq_dp", 1.0, "dq/dp' (-)"), None, {"robust_ylim": True, "zero_line": True}),
    ], ("w2", "dq_dp")),
    "strain_p": ([("strain_p", P, ("axial_strain", 100.0, "axial strain $\\varepsilon_a$ (%)"), "axial_strain",
                   {})], ("strain_p",)),
    "void_ratio_p": ([("void_ratio_p", P, ("void_ratio", 1.0, "void ratio e (-)"), "void_ratio", {})],
                     ("void_ratio_p",)),
    "micro_time": ([
        ("coordination", TIME, ("coordination", 1.0, "coordination number Z (-)"), "coordination", {}),
        ("a_n", TIME, ("a_n", 1.0, "normal force anisotropy $a_n$ (-)"), None, {}),
        ("a_c", TIME, ("a_c", 1.0, "contact anisotropy $a_c$ (-)"), None, {}),
    ], ("coordination", "a_n", "a_c")),
}

TITLES = {
    "q_p": "q–p' stress path",
    "w2_q_dqdp_time": "second-order work, q and dq/dp' against time",
    "strain_p": "axial strain against p'",
    "void_ratio_p": "void ratio against p'",
    "micro_time": "coordination and anisotropies against time",
    "eta_e_instability": "stress ratio and void ratio at instability",
}


def json_list(a):
    return [float(v) if math.isfinite(v) else None for v in a]


def finite_pairs(x, y):
    return sum(1 for a, b in zip(x, y) if math.isfinite(a) and math.isfinite(b))


def panel_data(panel, runs):
    name, (xc, xs, xl), (yc, ys, yl), marker_key, options = panel
    series, markers, absent = [], [], []
    for run in runs:
        cols = run["series"]["values"]
        if xc not in cols or yc not in cols:
            absent.append({"run": run["name"], "missing_columns": [c for c in (xc, yc) if c not in cols]})
            continue
        x = [v * xs for v in cols[xc]]
        y = [v * ys for v in cols[yc]]
        series.append({"run": run["name"], "x_column": xc, "y_column": yc, "x": x, "y": y,
                       "finite_points": finite_pairs(x, y)})
        xkey = {"p_contacts_kPa": "p_kPa", "time_s": "time_s"}[xc]
        for m in run["markers"]:
            mx = m[xkey]
            my = m[marker_key] if marker_key else None
            if mx is None:
                continue
            if my is None:
                if xc == "time_s":  # no y for this panel: a vertical line at the time instead
                    markers.append({"run": run["name"], "kind": m["kind"], "stage": m["stage"], "x": mx * xs,
                                    "y": None})
                continue
            markers.append({"run": run["name"], "kind": m["kind"], "stage": m["stage"], "x": mx * xs, "y": my * ys})
    return {"name": name, "xlabel": xl, "ylabel": yl, "x_column": xc, "y_column": yc, "x_scale": xs,
            "y_scale": ys, "series": series, "markers": markers, "absent": absent, "options": options}


def robust_limits(values):
    """y limits ignoring isolated spikes (dq/dp' over short windows with dp' ~ 0)."""
    import numpy as np
    v = np.array([a for a in values if math.isfinite(a)])
    if v.size < 10:
        return None
    lo, hi = np.percentile(v, [2.0, 98.0])
    if hi <= lo or (v.max() - v.min()) <= 10.0 * (hi - lo):
        return None
    pad = 0.25 * (hi - lo)
    return [float(lo - pad), float(hi + pad)]


def instability_line(runs, xmax):
    pts = [(m["p_kPa"], m["q_kPa"], r["name"], m["stage"]) for r in runs for m in r["markers"]
           if m["kind"] == "instability" and m["p_kPa"] is not None and m["q_kPa"] is not None]
    if not pts:
        return None
    spp = sum(p * p for p, _, _, _ in pts)
    if spp <= 0:
        return None
    slope = sum(p * q for p, q, _, _ in pts) / spp
    xend = max([xmax] + [p for p, _, _, _ in pts]) * 1.05
    return {"slope": slope, "points": [{"run": r, "stage": s, "p": p, "q": q} for p, q, r, s in pts],
            "x": [0.0, xend], "y": [0.0, slope * xend]}


def eta_e_points(runs):
    pts = []
    for r in runs:
        for m in r["markers"]:
            if m["kind"] != "instability" or m["void_ratio"] is None:
                continue
            eta = m["eta"]
            if eta is None and m["p_kPa"] and m["q_kPa"] is not None:
                eta = m["q_kPa"] / m["p_kPa"]
            if eta is None:
                continue
            pts.append({"run": r["name"], "stage": m["stage"], "criterion": m.get("criterion"),
                        "x": m["void_ratio"], "y": eta})
    return pts


# --------------------------------------------------------------------------------------------
# Drawing


def setup_matplotlib():
    import matplotlib
    matplotlib.use("Agg")
    matplotlib.rcParams.update({"svg.hashsalt": "grainlab", "font.size": 9, "axes.grid": True,
                                "grid.alpha": 0.3, "legend.fontsize": 8, "legend.framealpha": 0.85})
    import matplotlib.pyplot as plt
    return plt


def marker_legend_handles(with_lines):
    """Black legend entries for the markers (and, in time figures, the vertical lines)."""
    from matplotlib.lines import Line2D
    return [Line2D([], [], linestyle=":" if with_lines else "none", color="k", linewidth=0.9, marker="D",
                   markerfacecolor="white", markeredgecolor="k", markersize=6, label="CSD start"),
            Line2D([], [], linestyle="--" if with_lines else "none", color="k", linewidth=0.9, marker="x",
                   markersize=8, markeredgewidth=2, label="instability onset")]


def draw_markers(ax, markers, colors, vlines):
    for m in markers:
        c = colors[m["run"]]
        if m["y"] is None:
            if vlines:
                ax.axvline(m["x"], color=c, linestyle=":" if m["kind"] == "csd_start" else "--", linewidth=0.9)
            continue
        if m["kind"] == "csd_start":
            ax.plot([m["x"]], [m["y"]], linestyle="none", marker="D", markersize=7, markerfacecolor="white",
                    markeredgecolor=c, markeredgewidth=1.6, zorder=5)
        else:
            ax.plot([m["x"]], [m["y"]], linestyle="none", marker="x", markersize=10, color=c,
                    markeredgewidth=2.2, zorder=6)


def save(fig, out_dir, name):
    files = []
    for ext in ("png", "svg"):
        path = os.path.join(out_dir, f"{name}.{ext}")
        kwargs = {"metadata": {"Date": None}} if ext == "svg" else {"dpi": 150}
        fig.savefig(path, bbox_inches="tight", **kwargs)
        files.append(os.path.basename(path))
    return files


def draw_panels(plt, name, all_panels, colors, out_dir, line=None):
    """Draws the panels that have data (a missing micromechanics column drops its panel)."""
    for p in all_panels:
        p["drawn"] = any(s["finite_points"] for s in p["series"])
        if not p["drawn"]:
            note(f"figure {name}: panel {p['name']} left out: column '{p['y_column']}' missing or empty")
    panels = [p for p in all_panels if p["drawn"]]
    n = len(panels)
    fig, axes = plt.subplots(n, 1, figsize=(6.4, 4.6 if n == 1 else 2.7 * n), sharex=(n > 1), squeeze=False)
    axes = axes[:, 0]
    has_markers = False
    for ax, p in zip(axes, panels):
        for s in p["series"]:
            ax.plot(s["x"], s["y"], color=colors[s["run"]], linewidth=1.2, label=s["run"])
        if p["options"].get("zero_line"):
            ax.axhline(0.0, color="k", linewidth=0.8)
        draw_markers(ax, p["markers"], colors, vlines=(p["x_column"] == "time_s"))
        has_markers = has_markers or any(m["y"] is not None for m in p["markers"])
        if p["options"].get("robust_ylim"):
            lim = robust_limits([v for s in p["series"] for v in s["y"]])
            if lim:
                ax.set_ylim(lim)
                p["ylim"] = lim
                outside = sum(1 for s in p["series"] for v in s["y"] if math.isfinite(v) and not lim[0] <= v <= lim[1])
                ax.text(0.99, 0.97, f"{outside} spikes outside the view", transform=ax.transAxes, ha="right",
                        va="top", fontsize=7, color="0.4")
        if p["options"].get("origin"):
            xs_all = [v for s in p["series"] for v in s["x"] if math.isfinite(v)]
            ys_all = [v for s in p["series"] for v in s["y"] if math.isfinite(v)]
            if xs_all and min(xs_all) >= 0:
                ax.set_xlim(left=0.0)
            if ys_all and min(ys_all) >= 0:
                ax.set_ylim(bottom=0.0)
        ax.set_ylabel(p["ylabel"])
        if ax is axes[-1] or n == 1:
            ax.set_xlabel(p["xlabel"])
    if line is not None:
        ax = axes[0]
        xlim, ylim = ax.get_xlim(), ax.get_ylim()
        ax.plot(line["x"], line["y"], color="k", linestyle="--", linewidth=1.0,
                label=f"instability line, $\\eta_{{IL}}$ = {line['slope']:.3f}")
        ax.set_xlim(xlim)
        ax.set_ylim(ylim)
    handles, labels = axes[0].get_legend_handles_labels()
    if has_markers:
        handles += marker_legend_handles(with_lines=(panels[0]["x_column"] == "time_s"))
    axes[0].legend(handles=handles, loc="best")
    axes[0].set_title(TITLES[name])
    fig.align_ylabels(axes)
    files = save(fig, out_dir, name)
    plt.close(fig)
    return files


def draw_eta_e(plt, points, colors, out_dir):
    fig, ax = plt.subplots(figsize=(5.6, 4.4))
    by_run = {}
    for pt in points:
        by_run.setdefault(pt["run"], []).append(pt)
    for run, pts in by_run.items():
        ax.plot([p["x"] for p in pts], [p["y"] for p in pts], linestyle="none", marker="x", markersize=10,
                markeredgewidth=2.2, color=colors[run], label=run)
        for p in pts if len(pts) > 1 else []:  # several CSD stages in one run: name them
            ax.annotate(p["stage"], (p["x"], p["y"]), textcoords="offset points", xytext=(6, 4), fontsize=7,
                        color=colors[run])
    ax.margins(0.25)
    for get_lim, set_lim, span in ((ax.get_xlim, ax.set_xlim, 0.05), (ax.get_ylim, ax.set_ylim, 0.1)):
        lo, hi = get_lim()  # near-equal values should not look scattered: a minimum span
        if hi - lo < span:
            mid = 0.5 * (lo + hi)
            set_lim(mid - 0.5 * span, mid + 0.5 * span)
    ax.set_xlabel("void ratio at instability $e_{IL}$ (-)")
    ax.set_ylabel("stress ratio at instability $\\eta_{IL} = q/p'$ (-)")
    ax.set_title(TITLES["eta_e_instability"])
    ax.legend(loc="best")
    files = save(fig, out_dir, "eta_e_instability")
    plt.close(fig)
    return files


# --------------------------------------------------------------------------------------------


def run_names(dirs):
    base = [os.path.basename(os.path.normpath(d)) or os.path.normpath(d) for d in dirs]
    names = [b if base.count(b) == 1 else os.path.normpath(d) for b, d in zip(base, dirs)]
    for i, n in enumerate(names):  # same directory given twice
        if names.count(n) > 1:
            names[i] = f"{n} [{i + 1}]"
    return names


def main(argv):
    ap = argparse.ArgumentParser(prog="plot_run.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", metavar="RUN_DIR", help="run directory with series.csv (and summary.json)")
    ap.add_argument("-o", "--output", metavar="OUT_DIR",
                    help="figure directory (default RUN_DIR/figures for one run, ./figures-compare for several)")
    args = ap.parse_args(argv)

    runs = []
    try:
        for d, name in zip(args.runs, run_names(args.runs)):
            runs.append({"dir": d, "name": name, "series": read_series(d)})
    except InputError as e:
        print(e, file=sys.stderr)
        return 1
    for r in runs:
        r["markers"] = read_summary(r["dir"])

    out_dir = args.output or (os.path.join(args.runs[0], "figures") if len(runs) == 1 else "figures-compare")
    try:
        os.makedirs(out_dir, exist_ok=True)
    except OSError as e:
        print(f"error: {out_dir}: cannot create the output directory: {e.strerror}", file=sys.stderr)
        return 1

    plt = setup_matplotlib()
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    colors = {r["name"]: cycle[i % len(cycle)] for i, r in enumerate(runs)}

    data = {"runs": [{"name": r["name"], "dir": r["dir"], "series_csv": r["series"]["path"],
                      "rows": r["series"]["rows"], "dropped_last_line": r["series"]["dropped_last_line"],
                      "columns": r["series"]["header"], "color": colors[r["name"]], "markers": r["markers"]}
                     for r in runs],
            "figures": {}, "skipped": {}}

    for name, (panel_specs, characteristic) in FIGURES.items():
        panels = [panel_data(p, runs) for p in panel_specs]
        if not any(s["finite_points"] for p in panels if p["name"] in characteristic for s in p["series"]):
            cols = sorted({p["y_column"] for p in panels if p["name"] in characteristic})
            data["skipped"][name] = f"no finite data in column(s) {', '.join(cols)}"
            continue
        line = None
        if name == "q_p":
            xmax = max([v for s in panels[0]["series"] for v in s["x"] if math.isfinite(v)], default=0.0)
            line = instability_line(runs, xmax)
        files = draw_panels(plt, name, panels, colors, out_dir, line)
        for p in panels:
            for s in p["series"]:
                s["x"], s["y"] = json_list(s["x"]), json_list(s["y"])
        data["figures"][name] = {"files": files, "panels": panels}
        if name == "q_p":
            data["figures"][name]["instability_line"] = line
    points = eta_e_points(runs)
    if points:
        data["figures"]["eta_e_instability"] = {
            "files": draw_eta_e(plt, points, colors, out_dir),
            "xlabel": "void ratio at instability e_IL (-)", "ylabel": "stress ratio at instability eta_IL (-)",
            "points": points}
    else:
        data["skipped"]["eta_e_instability"] = "no CSD stage with an instability onset (p', q, e) in summary.json"

    cyclic, cyclic_skipped = plot_cycles.draw(plt, runs, colors, out_dir, save)
    data["figures"].update(cyclic)
    data["skipped"].update(cyclic_skipped)

    for name, why in data["skipped"].items():
        note(f"figure {name} skipped: {why}")
        for ext in ("png", "svg"):  # a stale figure from an earlier call would mislead
            stale = os.path.join(out_dir, f"{name}.{ext}")
            if os.path.isfile(stale):
                os.remove(stale)

    tmp = os.path.join(out_dir, "plot-data.json.tmp")
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(data, f, allow_nan=False)
        f.write("\n")
    os.replace(tmp, os.path.join(out_dir, "plot-data.json"))
    drawn = ", ".join(data["figures"])
    print(f"figures ({drawn}) and plot-data.json in {out_dir}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
