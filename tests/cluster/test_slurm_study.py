"""`grainlab study --slurm` against a real one-node Slurm (scripts/slurm-local.sh, started by the
ctest fixture `slurm` and stopped after): a study of two specimens and three tests goes to Slurm
with a one-minute time limit; the slow test is signalled before its limit, checkpoints, is
requeued and resumes, more than once. Checked: the dependency order from sacct, the requeues,
that the report's tables equal those of the same study run here (`grainlab study -j 1`), byte
for byte, and that a failing preparation is reported with its log and never starts its tests.
Each job takes seconds; the slow test about a minute of CPU."""
import json
import os
import re
import subprocess
import time
from datetime import datetime

import pytest

BINARY = os.environ["GRAINLAB_BINARY"]
SOURCE = os.environ["GRAINLAB_SOURCE_DIR"]
ENV = dict(os.environ, GRAINLAB_REPORT_SCRIPT=os.path.join(SOURCE, "scripts", "study_report.py"))


def support(name):
    """A file of the tests' shared tiny study (tests/support/)."""
    with open(os.path.join(SOURCE, "tests", "support", name)) as f:
        return f.read()


SPECIMENS = support("tiny-study-protocol.toml")

STUDY = """
[study]
title = "tiny CSD study on Slurm"

[slurm]
time_limit = "1"        # minute: the slow test runs longer and is requeued
signal_seconds = 20      # Slurm signals up to 30 s (its check interval) earlier: 10-40 s into a job
cpus_per_job = 1
max_restarts = 30
""" + SPECIMENS + support("tiny-study-csd.toml") + """
[[tests]]
name = "dense-q60"
specimen = "dense"
q_kPa = 60.0

[[tests]]
name = "loose-q60"
specimen = "loose"
q_kPa = 60.0

[[tests]]
name = "dense-q60-slow"         # a slow p' ramp: over the one-minute limit
specimen = "dense"
q_kPa = 60.0
[[tests.stages]]
name = "drained"
type = "drained"
axial_strain_rate = 5.0
stop = { q_kPa = 60.0, axial_strain = 0.05 }
[[tests.stages]]
name = "csd"
type = "csd"
csd_mode = "mean_stress_ramp"
mean_stress_rate_kPa_s = 400.0       # ~60 s of CPU; at 800 kPa/s it took 31 s (Dec 2026): too few for the signal
stop = { q_below_fraction = 0.8, max_steps = 2500000 }
"""

# A specimen denser than any compaction reaches: its preparation fails after one trial.
FAILING = """
[study]
title = "a study whose preparation fails"
""" + SPECIMENS + """
[[specimens]]
name = "unreachable"
target_void_ratio = 0.30

[[tests]]
name = "never"
specimen = "unreachable"
q_kPa = 60.0

[[stages]]
name = "drained"
type = "drained"
axial_strain_rate = 5.0
stop = { q_kPa = 60.0, axial_strain = 0.05 }
"""


def grainlab(*args, check=True):
    r = subprocess.run([BINARY, *args], capture_output=True, text=True, env=ENV)
    if check:
        assert r.returncode == 0, r.stdout + r.stderr
    return r


def submissions(study_dir):
    with open(os.path.join(study_dir, "slurm", "submissions.json")) as f:
        return json.load(f)


def wait_for_slurm(ids, timeout_s):
    """Until Slurm holds none of `ids` (pending, running or requeued)."""
    deadline = time.time() + timeout_s
    while time.time() < deadline:
        r = subprocess.run(["squeue", "-h", "-o", "%i", "-j", ",".join(ids)], capture_output=True, text=True)
        if r.returncode == 0 and not r.stdout.strip():
            return
        time.sleep(2)
    pytest.fail(f"Slurm jobs {ids} still queued after {timeout_s} s:\n" + subprocess.run(
        ["squeue"], capture_output=True, text=True).stdout)


def sacct(ids):
    """Every record of the jobs (requeued attempts too): id, name, state, start, end, elapsed."""
    out = subprocess.run(["sacct", "-n", "-P", "-X", "-D", "--format=JobID,JobName,State,Start,End,Elapsed",
                          "-j", ",".join(ids)], capture_output=True, text=True, check=True).stdout
    rows = [dict(zip(["id", "name", "state", "start", "end", "elapsed"], line.split("|")))
            for line in out.splitlines() if line.strip()]
    return rows


def when(text):
    return datetime.fromisoformat(text)


def tables(report_path):
    """The report's table rows, up to its wall-clock section (the only part that may differ)."""
    with open(report_path) as f:
        text = f.read()
    text = text.split("## Wall-clock time")[0]
    return [line for line in text.splitlines() if line.startswith("|")]


def test_study_on_slurm_keeps_dependencies_resumes_at_the_time_limit_and_matches_a_local_run(tmp_path):
    study = tmp_path / "study.toml"
    study.write_text(STUDY)
    cluster_dir = str(tmp_path / "on-slurm")
    out = grainlab("study", str(study), "-o", cluster_dir, "--slurm").stdout
    assert "submitted to Slurm" in out, out
    sub = submissions(cluster_dir)[-1]
    ids = sorted(set(i.split("_")[0] for i in sub["slurm_jobs"].values()))
    # The job scripts are in the study directory, readable and complete.
    array_script = open(os.path.join(cluster_dir, "slurm", "tests-dense.sbatch")).read()
    for line in ("#SBATCH --array=0-1", "#SBATCH --time=1", "#SBATCH --signal=B:TERM@20", "#SBATCH --requeue",
                 "tests=(dense-q60 dense-q60-slow)"):
        assert line in array_script, line
    submit = open(os.path.join(cluster_dir, "slurm", "submit.sh")).read()
    assert f"--dependency=afterok:$id_prepare_dense --kill-on-invalid-dep=yes tests-dense.sbatch" in submit, submit

    # The same study here, one job at a time, while Slurm runs its copy.
    local_dir = str(tmp_path / "here")
    grainlab("study", str(study), "-o", local_dir, "-j", "1", "--threads-per-job", "1")

    failing = tmp_path / "failing.toml"
    failing.write_text(FAILING)
    failing_dir = str(tmp_path / "failing")
    grainlab("study", str(failing), "-o", failing_dir, "--slurm")
    failing_ids = sorted(set(i.split("_")[0] for i in submissions(failing_dir)[-1]["slurm_jobs"].values()))

    wait_for_slurm(ids + failing_ids, timeout_s=480)
    time.sleep(3)  # the accounting records of the last jobs reach slurmdbd a moment after they end

    rows = sacct(ids)
    print("\nsacct of the study on Slurm:")
    for r in rows:
        print(f"  {r['id']:<10} {r['name']:<28} {r['state']:<10} {r['start']} -> {r['end']}  {r['elapsed']}")
    final = {}  # each job's last record
    for r in rows:
        final[r["id"]] = r
    jobs = sub["study_jobs"]
    for name in ("prepare-dense", "prepare-loose", "dense-q60", "loose-q60", "dense-q60-slow"):
        assert final[jobs[name]]["state"] == "COMPLETED", (name, final[jobs[name]])
    report_id = sub["slurm_jobs"]["report"]
    assert final[report_id]["state"] == "COMPLETED", final[report_id]
    # Dependency order: every attempt of a test starts after its specimen's preparation ended,
    # the report after every job's last attempt.
    for test, prep in (("dense-q60", "prepare-dense"), ("dense-q60-slow", "prepare-dense"), ("loose-q60", "prepare-loose")):
        prep_end = when(final[jobs[prep]]["end"])
        for r in rows:
            if r["id"] == jobs[test]:
                assert when(r["start"]) >= prep_end, (test, r, prep_end)
    last_end = max(when(final[jobs[n]]["end"]) for n in jobs)
    assert when(final[report_id]["start"]) >= last_end
    # The slow test reached its time limit's signal, was requeued and resumed from its checkpoint.
    attempts = [r for r in rows if r["id"] == jobs["dense-q60-slow"]]
    assert len(attempts) >= 2 and any(r["state"] == "REQUEUED" for r in attempts), attempts
    state = json.load(open(os.path.join(cluster_dir, "study.json")))
    slow = next(j for j in state["jobs"] if j["name"] == "dense-q60-slow")
    assert slow["status"] == "done" and slow["sessions"] == len(attempts), slow
    log = open(os.path.join(cluster_dir, "logs", "dense-q60-slow.log")).read()
    assert log.count("resuming ") == len(attempts) - 1, log[-2000:]

    # The report, tables byte for byte as the local run's (wall-clock times aside).
    cluster_tables = tables(os.path.join(cluster_dir, "report", "reproduction.md"))
    local_tables = tables(os.path.join(local_dir, "report", "reproduction.md"))
    assert len(cluster_tables) > 15
    assert cluster_tables == local_tables
    status = grainlab("study", cluster_dir, "--status").stdout
    assert "5 of 5 jobs done" in status and "COMPLETED" in status, status

    # The failing preparation: FAILED, its tests and the report never ran (cancelled by
    # Slurm, --kill-on-invalid-dep), and --status names its log.
    failing_sub = submissions(failing_dir)[-1]
    prep_id = failing_sub["study_jobs"]["prepare-unreachable"]
    failing_rows = sacct(failing_ids)
    assert [r["state"] for r in failing_rows if r["id"] == prep_id] == ["FAILED"], failing_rows
    for r in failing_rows:
        if r["id"] != prep_id:  # the test array and the report: cancelled, never started
            assert r["state"] == "CANCELLED" and r["elapsed"] == "00:00:00", r
    status = grainlab("study", failing_dir, "--status").stdout
    assert re.search(r"prepare-unreachable +preparation +failed .*failed: see .*prepare-unreachable\.log", status), status
    assert not os.path.exists(os.path.join(failing_dir, "runs", "never"))
