"""Pieces of scripts/study_report.py: where a specimen's e0 lies within its preparer's range."""
import os
import sys

from conftest import SOURCE_DIR

sys.path.insert(0, os.path.join(SOURCE_DIR, "scripts"))
import study_report  # noqa: E402


def test_density_index_within_the_friction_search_range():
    prep = {"void_ratio_interior": 0.5608,
            "trials": [{"compaction_friction": 0.0, "void_ratio_interior": 0.5299},
                       {"compaction_friction": 0.3, "void_ratio_interior": 0.6376},
                       {"compaction_friction": 0.0648, "void_ratio_interior": 0.5608}]}
    r = study_report.preparer_range(prep)
    assert r["e_densest"] == 0.5299 and r["e_loosest"] == 0.6376
    assert abs(r["density_index"] - (0.6376 - 0.5608) / (0.6376 - 0.5299)) < 1e-12


def test_the_frictionless_compaction_meeting_e0_is_the_densest():
    prep = {"void_ratio_interior": 0.5662, "trials": [{"compaction_friction": 0.0, "void_ratio_interior": 0.5662}]}
    r = study_report.preparer_range(prep)
    assert r["density_index"] == 1.0 and r["e_loosest"] is None


def test_without_trials_nothing_is_known():
    assert study_report.preparer_range({"void_ratio_interior": 0.6})["density_index"] is None
