"""The study report's comparison with the paper (scripts/report_comparison.py): which values
lie inside the paper's value or range, and by how much the others miss it."""
import os
import sys

from conftest import SOURCE_DIR

sys.path.insert(0, os.path.join(SOURCE_DIR, "scripts"))
import report_comparison  # noqa: E402


def test_verdict_inside_outside_and_at_the_digits_shown():
    assert report_comparison._verdict(0.72, 0.70, 0.75) == "inside"
    assert report_comparison._verdict(0.7000004, 0.70, 0.75) == "inside"
    assert report_comparison._verdict(0.69996, 0.70, 0.75) == "inside"  # shown as 0.700
    assert report_comparison._verdict(0.768, 0.70, 0.75) == "**outside by +0.018**"
    assert report_comparison._verdict(0.416, 0.70, 0.75) == "**outside by -0.284**"
    assert report_comparison._verdict(float("nan"), 0.70, 0.75) == "–"


def test_rows_cover_every_paper_quantity():
    specimens = {"dense": {"name": "dense", "target_void_ratio": 0.562, "void_ratio_interior": 0.5661,
                           "void_ratio_tolerance": 0.003, "deviatoric_fabric": 0.0049}}
    onset = {"eta_walls": 0.72, "eta_contacts": 0.77, "coordination": 4.5, "coordination_mechanical": 4.85}
    tests = [{"name": "t150", "csd_start": {"eta_walls": 0.598}, "onset": onset},
             {"name": "t240", "csd_start": {"eta_walls": 0.41}, "onset": None}]
    lines = {"all": {"walls": 0.726, "contacts": 0.775}}
    paper = {"fabric_deviatoric": 0.004, "eta_csd": {"t150": 0.59}, "eta_IL_dem": [0.70, 0.75],
             "coordination_at_onset": 4.8, "instability_line": 0.75}
    rows = {(q, w): v for q, w, _, _, v in report_comparison.comparison_rows(specimens, tests, lines, paper)}
    assert rows[("e0 (interior)", "dense")] == "**outside by +0.0011**"  # 0.5661 > 0.562 + 0.003
    # A target over the chamber is compared with the chamber void ratio.
    chamber = {"c": {"name": "c", "target_void_ratio": 0.562, "target_definition": "chamber", "void_ratio_chamber": 0.5593,
                     "void_ratio_interior": 0.5233, "void_ratio_tolerance": 0.003}}
    chamber_rows = {(q, w): v for q, w, _, _, v in report_comparison.comparison_rows(chamber, [], {}, {})}
    assert chamber_rows == {("e0 (chamber)", "c"): "inside"}
    assert rows[("Φ1−Φ3 before shearing", "dense")] == "inside"
    assert rows[("η_CSD (walls)", "t150")] == "**outside by +0.003**"
    assert rows[("η at the onset (walls)", "t150")] == "inside"
    assert rows[("η at the onset (contacts)", "t150")] == "**outside by +0.020**"
    assert rows[("η at the onset (walls)", "t240")] == "–"  # no onset
    assert rows[("Z at the onset", "t150")] == "**outside by -0.20**"
    assert rows[("Z_m at the onset (no rattlers)", "t150")] == "inside"
    assert rows[("Z_m at the onset (no rattlers)", "t240")] == "–"  # no onset
    assert rows[("instability line (walls)", "all")] == "inside"
    assert rows[("instability line (contacts)", "all")] == "**outside by +0.025**"
    section, _ = report_comparison.comparison_section(specimens, tests, lines, paper, ["a reason"])
    assert "5 of 13 comparisons lie outside" in "\n".join(section)
    assert "- a reason" in section
