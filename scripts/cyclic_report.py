"""The report of a grainlab study of cyclic tests (imported by study_report.py).

A study whose tests have cyclic stages (their run directories hold cycles.csv) gets this report
instead of the CSD one: its specimens, and per test the cyclic stress ratio CSR = q_amplitude /
(2 p'0) (p'0: p' at the start of the cyclic stage, Seed & Lee 1966), the number of the cycle in
which a liquefaction criterion stopped the stage (N_L), the criterion, r_u and the double
amplitude of axial strain at the last cycle; the cyclic resistance curve CSR against N_L; the
run figures of scripts/plot_run.py (loops, stress paths, r_u by cycle); the wall-clock table.
Every number is read from the runs.
"""

import json
import math
import os
import tomllib

import plot_run
import report_costs


def fmt(v, digits=3):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    return f"{v:.{digits}f}"


def cyclic_stage_of(run_dir):
    """(stage summary, stage protocol table) of the run's cyclic stage, or (None, None)."""
    with open(os.path.join(run_dir, "summary.json"), encoding="utf-8") as f:
        summary = json.load(f)
    with open(os.path.join(run_dir, "protocol.toml"), "rb") as f:
        protocol = tomllib.load(f)
    for s, p in zip(summary.get("stages", []), protocol.get("stages", [])):
        if s.get("type") == "cyclic":
            return s, p
    return None, None


def q_amplitude_kPa(stage):
    """The single amplitude of q the stage was given (stress control), kPa; None for strain control."""
    if stage.get("control") != "stress":
        return None
    if "q_amplitude_kPa" in stage:
        return float(stage["q_amplitude_kPa"])
    return 0.5 * (float(stage["q_max_kPa"]) - float(stage["q_min_kPa"]))


def test_row(job, run_dir):
    summary, protocol = cyclic_stage_of(run_dir)
    if summary is None:
        return None
    cycles = summary.get("cycles") or []  # the rows of cycles.csv, at full precision
    last = cycles[-1] if cycles else {}
    p0 = (summary.get("start") or {}).get("p_kPa")
    amplitude = q_amplitude_kPa(protocol)
    return {"name": job["name"], "specimen": job["specimen"], "stage": summary["name"],
            "control": protocol.get("control"), "drainage": protocol.get("drainage"),
            "p0_kPa": p0, "q_amplitude_kPa": amplitude,
            "csr": amplitude / (2 * p0) if amplitude is not None and p0 else None,
            "liquefaction_cycle": summary.get("liquefaction_cycle"),
            "cycles_completed": summary.get("cycles_completed"), "stop_reason": summary.get("stop_reason"),
            "last_pore_pressure_ratio": last.get("pore_pressure_ratio"),
            "last_double_amplitude": last.get("axial_strain_double_amplitude"),
            "wall_seconds": job["wall_seconds"]}


def draw_resistance_curve(rows, fig_dir):
    plt = plot_run.setup_matplotlib()
    fig, ax = plt.subplots(figsize=(5.6, 4.2))
    liquefied = [r for r in rows if r["liquefaction_cycle"] and r["csr"] is not None]
    not_yet = [r for r in rows if not r["liquefaction_cycle"] and r["csr"] is not None]
    ax.plot([r["liquefaction_cycle"] for r in liquefied], [r["csr"] for r in liquefied], "o-", color="C0",
            label="liquefied in cycle N_L")
    for r in not_yet:  # not liquefied within its cycles: an arrow to the right of the cycles done
        ax.annotate("", xy=(1.6 * max(r["cycles_completed"], 1), r["csr"]), xytext=(max(r["cycles_completed"], 1), r["csr"]),
                    arrowprops={"arrowstyle": "->", "color": "C1"})
        ax.plot([max(r["cycles_completed"], 1)], [r["csr"]], "o", fillstyle="none", color="C1")
    ax.set_xscale("log")
    ax.set_xlabel("cycles to liquefaction $N_L$")
    ax.set_ylabel("cyclic stress ratio CSR = $q_{amp} / 2p'_0$")
    ax.set_title("Cyclic resistance curve")
    if liquefied:
        ax.legend(loc="best")
    files = []
    for ext in ("png", "svg"):
        path = os.path.join(fig_dir, f"cyclic_resistance.{ext}")
        fig.savefig(path, bbox_inches="tight", **({"metadata": {"Date": None}} if ext == "svg" else {"dpi": 150}))
        files.append(path)
    plt.close(fig)
    return files


def write(state, jobs, runs, specimens, out, fig_dir, fig_rel, unfinished, finite_or_none):
    tests = [r for j in jobs if j["kind"] == "test" for r in [test_row(j, runs[j["name"]])] if r]
    plot_run.main([runs[t["name"]] for t in tests] + ["-o", os.path.join(fig_dir, "all")])
    curve = draw_resistance_curve(tests, fig_dir)
    L = [f"# {state.get('title') or 'grainlab study'}: cyclic resistance report\n",
         "Written by `scripts/study_report.py` from the study directory "
         f"(`grainlab study`, {len(jobs)} of {len(state['jobs'])} jobs, wall-clock "
         f"{fmt(state.get('wall_seconds', 0) / 60, 1)} min on {report_costs.hosts_text(jobs, runs)}). Every number is read from "
         "the jobs' `summary.json` (its stages' `cycles`, the rows of `cycles.csv`) and `protocol.toml`.\n"]
    if unfinished:
        L.append(f"**Partial report: {len(unfinished)} of {len(state['jobs'])} jobs have not finished** "
                 f"({', '.join(unfinished)}); they are left out.\n")
    L.append("## Specimens\n")
    L.append("| specimen | particles | p'0 (kPa) | e0 | μ_c | trials |")
    L.append("|---|---|---|---|---|---|")
    for s in specimens.values():
        L.append(f"| {s['name']} | {s['particles']} | {fmt(s['p0_kPa'], 1)} | {fmt(s['void_ratio_chamber'], 4)} | "
                 f"{fmt(s['compaction_friction'], 4)} | {s['trials']} |")
    L.append("\n## Cyclic tests\n")
    L.append("CSR = q_amplitude / (2 p'0), p'0 the p' at the start of the cyclic stage (the boundary's stress). "
             "N_L: the number of the cycle in which a liquefaction criterion (the stop reason) stopped the stage; "
             "'–' where the stage ended without liquefying. r_u and the double amplitude (DA) are those of the last "
             "cycle (the one it stopped in).\n")
    L.append("| test | control, drainage | p'0 (kPa) | q_amp (kPa) | CSR | N_L | cycles completed | r_u last | "
             "DA last (%) | stop reason |")
    L.append("|---|---|---|---|---|---|---|---|---|---|")
    for t in tests:
        da = t["last_double_amplitude"]
        L.append(f"| {t['name']} | {t['control']}, {t['drainage']} | {fmt(t['p0_kPa'], 1)} | "
                 f"{fmt(t['q_amplitude_kPa'], 1)} | {fmt(t['csr'])} | {t['liquefaction_cycle'] or '–'} | "
                 f"{t['cycles_completed']} | {fmt(t['last_pore_pressure_ratio'])} | "
                 f"{fmt(100 * da if da is not None else None, 2)} | {t['stop_reason']} |")
    L.append("\n## Figures\n")
    L.append(f"![cyclic resistance curve]({fig_rel}/cyclic_resistance.png)\n")
    for name, caption in (("cyclic_loops", "q against axial strain"), ("cyclic_stress_path", "stress paths"),
                          ("cyclic_ru_n", "r_u and DA by cycle")):
        if os.path.isfile(os.path.join(fig_dir, "all", f"{name}.png")):
            L.append(f"![{caption}]({fig_rel}/all/{name}.png)\n")
    section, cost_rows = report_costs.cost_section(jobs, runs, state.get("wall_seconds"))
    L += section
    data = {"study": state.get("title"), "wall_seconds": state.get("wall_seconds"), "specimens": specimens,
            "cyclic_tests": tests, "figures": [os.path.basename(f) for f in curve], "costs": cost_rows}
    with open(os.path.join(fig_dir, "report-data.json"), "w", encoding="utf-8") as f:
        json.dump(finite_or_none(data), f, indent=1, allow_nan=False)
        f.write("\n")
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    with open(out, "w", encoding="utf-8") as f:
        f.write("\n".join(L))
    print(f"report {out}, figures in {fig_dir}, data in {os.path.join(fig_dir, 'report-data.json')}")
    return 0
