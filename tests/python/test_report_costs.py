"""The study report's cost table (scripts/report_costs.py): steps of a preparation are its
compaction trials' (not those taken from the compaction-trial cache), of a test its stages'; the
rate is wall-clock over steps x particles."""
import json
import os
import sys

from conftest import SOURCE_DIR

sys.path.insert(0, os.path.join(SOURCE_DIR, "scripts"))
import report_costs  # noqa: E402


def _run_dir(tmp_path, name, manifest, summary):
    d = tmp_path / name
    d.mkdir()
    (d / "manifest.json").write_text(json.dumps(manifest))
    (d / "summary.json").write_text(json.dumps(summary))
    return str(d)


def test_steps_and_rate_of_a_preparation_and_a_test(tmp_path):
    prep = _run_dir(tmp_path, "prep", {"particles": 1000, "threads": 1},
                    {"preparation": {"particles": 1000, "trials": [{"steps": 30000}, {"steps": 10000},
                                                                   {"steps": 7000, "from_cache": True}]}})
    test = _run_dir(tmp_path, "test", {"particles": 1000, "threads": 2},
                    {"stages": [{"steps": 5000}, {"steps": 15000}]})
    jobs = [{"name": "prep", "kind": "preparation", "wall_seconds": 4.0},
            {"name": "test", "kind": "test", "wall_seconds": 3.0}]
    section, rows = report_costs.cost_section(jobs, {"prep": prep, "test": test}, 5.5)
    assert rows[0]["steps"] == 40000 and abs(rows[0]["us_per_particle_step"] - 0.1) < 1e-12
    assert rows[0]["cached_trials"] == 1 and rows[1]["cached_trials"] == 0
    assert rows[1]["steps"] == 20000 and abs(rows[1]["us_per_particle_step"] - 0.15) < 1e-12
    assert rows[1]["threads"] == 2
    text = "\n".join(section)
    assert "| prep | preparation | 1000 | 1 | 40000 | 1 | 4 | 0.100 |" in text
    assert "| test | test | 1000 | 2 | 20000 | – | 3 | 0.150 |" in text
    assert "Whole study: 6 s of wall-clock (7 s of job time)." in text  # 5.5 s rounds to 6


def test_a_job_without_outputs_has_no_rate(tmp_path):
    c = report_costs.job_cost(str(tmp_path / "missing"), {"kind": "test", "wall_seconds": 1.0})
    assert c["steps"] == 0 and c["us_per_particle_step"] is None


def test_the_section_names_the_machines_the_jobs_ran_on(tmp_path):
    """The manifests' "host" text, once when every job ran on one machine, with each machine's count
    of jobs when they differ; a manifest without it (older runs) is said to name none."""
    zen3 = {"text": "AMD EPYC (family 25, model 1), 2 cores"}
    xeon = {"text": "Intel Xeon (family 6, model 143), 2 cores"}
    runs = {"a": _run_dir(tmp_path, "a", {"particles": 10, "host": zen3}, {"stages": []}),
            "b": _run_dir(tmp_path, "b", {"particles": 10, "host": zen3}, {"stages": []}),
            "c": _run_dir(tmp_path, "c", {"particles": 10, "host": xeon}, {"stages": []}),
            "d": _run_dir(tmp_path, "d", {"particles": 10}, {"stages": []})}
    job = lambda name: {"name": name, "kind": "test", "wall_seconds": 1.0}  # noqa: E731
    assert report_costs.hosts_text([job("a"), job("b")], runs) == zen3["text"]
    assert report_costs.hosts_text([job("a"), job("b"), job("c")], runs) == (
        zen3["text"] + " (2 jobs); " + xeon["text"] + " (1 job)")
    assert report_costs.hosts_text([job("d")], runs) == "a machine its manifest does not name"
    section, _ = report_costs.cost_section([job("a"), job("b")], runs, 2.0)
    assert "The jobs ran on " + zen3["text"] + "." in "\n".join(section)
