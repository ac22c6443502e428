"""The study report's comparison with the paper (scripts/study_report.py): for every quantity
the paper states, its value or range, grainlab's and whether grainlab lies inside it; then the
study file's own account of the differences ([report] notes), which names the likely reasons
and the sensitivity runs behind them. The numbers come from the runs and [report.paper] only."""

import math


def _num(v, digits=3):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    return f"{v:.{digits}f}"


def _verdict(value, low, high, digits=3):
    """'inside', or how far outside [low, high] the value lies, at the digits shown."""
    if value is None or not math.isfinite(value):
        return "–"
    value, low, high = round(value, digits), round(low, digits), round(high, digits)
    if low <= value <= high:
        return "inside"
    gap = value - high if value > high else value - low
    return f"**outside by {gap:+.{digits}f}**"


def _range(v):
    """A paper value as [low, high]: a list gives the range, a number a point."""
    if isinstance(v, (list, tuple)) and len(v) == 2:
        return float(v[0]), float(v[1])
    return float(v), float(v)


def comparison_rows(specimens, tests, lines, paper):
    """Rows (quantity, where, paper, grainlab, verdict) for every number the paper gives; e0 is met
    within the specimen's own void_ratio_tolerance, in the definition its target was given in
    (chamber or interior: target_definition, interior when absent)."""
    rows = []
    for s in specimens.values():
        definition = "chamber" if s.get("target_definition") == "chamber" else "interior"
        target, e = s.get("target_void_ratio"), s.get("void_ratio_" + definition)
        tolerance = s.get("void_ratio_tolerance", 0.003)
        if target is not None and e is not None:
            rows.append((f"e0 ({definition})", s["name"], f"{target:.3f} ± {tolerance:g}", _num(e, 4),
                         _verdict(e, target - tolerance, target + tolerance, 4)))
    if "fabric_deviatoric" in paper:
        phi = float(paper["fabric_deviatoric"])
        for s in specimens.values():
            v = s.get("deviatoric_fabric")
            # The paper gives one value; the specimen counts as matching within a factor 2 either way.
            rows.append(("Φ1−Φ3 before shearing", s["name"], f"{phi:g} (×½ to ×2)", _num(v, 4),
                         _verdict(v, phi / 2, 2 * phi, 4)))
    for name, value in (paper.get("eta_csd") or {}).items():
        t = next((t for t in tests if t["name"] == name), None)
        c = (t or {}).get("csd_start")
        v = c["eta_walls"] if c else None
        rows.append(("η_CSD (walls)", name, f"{float(value):.2f} (± 0.005)", _num(v),
                     _verdict(v, float(value) - 0.005, float(value) + 0.005)))
    if "eta_IL_dem" in paper:
        low, high = _range(paper["eta_IL_dem"])
        for t in tests:
            o = t.get("onset")
            for which in ("walls", "contacts"):
                v = o[f"eta_{which}"] if o else None
                rows.append((f"η at the onset ({which})", t["name"], f"{low:.2f}–{high:.2f}",
                             _num(v) if o else "no onset", _verdict(v, low, high) if o else "–"))
    if "coordination_at_onset" in paper:
        z = float(paper["coordination_at_onset"])
        for t in tests:
            o = t.get("onset")
            # "Z ≈ 4.8": read as 4.8 ± 0.1 (the paper's figure resolves about that). Z over all
            # particles is the paper's definition; Z_m (rattlers left out) beside it.
            for label, key in (("Z at the onset", "coordination"), ("Z_m at the onset (no rattlers)",
                                                                     "coordination_mechanical")):
                v = o.get(key) if o else None
                rows.append((label, t["name"], f"≈ {z:g} (± 0.1)", _num(v, 2), _verdict(v, z - 0.1, z + 0.1, 2)))
    if "instability_line" in paper:
        low, high = _range(paper.get("eta_IL_dem", paper["instability_line"]))
        for group, by_stress in lines.items():
            for which in ("walls", "contacts"):
                v = by_stress.get(which)
                rows.append((f"instability line ({which})", group,
                             f"{float(paper['instability_line']):.2f} (DEM range {low:.2f}–{high:.2f})", _num(v),
                             _verdict(v, low, high)))
    return rows


def comparison_section(specimens, tests, lines, paper, notes):
    """The report's section: the table, a count, and the study file's notes."""
    rows = comparison_rows(specimens, tests, lines, paper)
    out = ["\n## Against the paper: where grainlab differs\n",
           "Every quantity the paper states, against the study's value. A range is the paper's own spread "
           "(its DEM onsets 0.70–0.75); a single value is read with the tolerance given beside it.\n",
           "| quantity | specimen / test / group | paper | grainlab | |", "|---|---|---|---|---|"]
    out += [f"| {q} | {w} | {p} | {g} | {v} |" for q, w, p, g, v in rows]
    outside = sum(1 for r in rows if r[4].startswith("**outside"))
    out.append(f"\n{outside} of {len(rows)} comparisons lie outside the paper's value or range.\n")
    if notes:
        out.append("Why, as far as the sensitivity runs and the checks tell (the study file's notes):\n")
        out += [f"- {n.strip()}" for n in notes]
        out.append("")
    return out, rows
