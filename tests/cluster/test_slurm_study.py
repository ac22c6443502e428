"""`grainlab study --slurm` against a real one-node Slurm (scripts/slurm-local.sh, started by the
ctest fixture `slurm` and stopped after): a study of two specimens and three tests goes to Slurm;
the slow test gets the time-limit signal (SIGTERM to the batch shell, as `--signal=B:TERM@N`
sends it), checkpoints, is requeued and resumes. Checked: the dependency order from sacct, the
requeue, that the report's tables equal those of the same study run here (`grainlab study -j 1`),
byte for byte, that a job signalled at every attempt stops after `max_restarts` requeues with a
clear message, and that a failing preparation is reported with its log and never starts its tests.

No verdict depends on the machine's speed. Slurm checks a time limit's signal lead only about
every 30 s, so a test that waits for Slurm's own signal either finishes first on a fast CPU or is
signalled before it makes any progress, attempt after attempt, on a slow one. So the time limit
here is far longer than any job, and the test sends the signal itself (`scancel --batch
--signal=TERM`, the signal and the target Slurm's time limit uses) at a moment it has seen: once
the slow test has written a stage checkpoint, which every speed reaches, and well before it ends
(its p' ramp runs about a minute of CPU on a fast core)."""
import json
import os
import re
import glob
import subprocess
import threading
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

# A test's stages with a slow p' ramp (~60 s of CPU on a Zen 5 core): still running when the
# test signals it.
SLOW_STAGES = """[[tests.stages]]
name = "drained"
type = "drained"
axial_strain_rate = 5.0
stop = { q_kPa = 60.0, axial_strain = 0.05 }
[[tests.stages]]
name = "csd"
type = "csd"
csd_mode = "mean_stress_ramp"
mean_stress_rate_kPa_s = 400.0
stop = { q_below_fraction = 0.8, max_steps = 2500000 }
"""

STUDY = """
[study]
title = "tiny CSD study on Slurm"

[slurm]
time_limit = "30"        # minutes: Slurm's own limit is never reached; the test signals the job
signal_seconds = 20
cpus_per_job = 1
max_restarts = 3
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
name = "dense-q60-slow"         # a slow p' ramp: running when the test signals it
specimen = "dense"
q_kPa = 60.0
""" + SLOW_STAGES

# One test signalled at every attempt: requeued max_restarts times, then it stops for good.
HELD = """
[study]
title = "a test that never gets the time to finish"

[slurm]
time_limit = "30"
cpus_per_job = 1
max_restarts = 1
""" + SPECIMENS + support("tiny-study-csd.toml").split("[[specimens]]\nname = \"loose\"")[0] + """
[[tests]]
name = "held"
specimen = "dense"
q_kPa = 60.0
""" + SLOW_STAGES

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


def wait_until(condition, what, timeout_s):
    """Polls `condition` until it holds; the limit only guards against a hang (the events waited
    for happen within seconds of CPU on any machine)."""
    deadline = time.time() + timeout_s
    while time.time() < deadline:
        if condition():
            return
        time.sleep(0.5)
    raise AssertionError(f"{what}: not seen within {timeout_s} s")


def signal_as_at_the_time_limit(slurm_id):
    """SIGTERM to the job's batch shell, as Slurm sends it `signal_seconds` before the time limit."""
    subprocess.run(["scancel", "--batch", "--signal=TERM", slurm_id], check=True)


def log_lines(study_dir, job, start):
    path = os.path.join(study_dir, "logs", job + ".log")
    if not os.path.exists(path):
        return 0
    with open(path) as f:
        return sum(1 for line in f if line.startswith(start))


def in_background(work):
    """Runs `work` in a thread; the returned function joins it and re-raises what it raised."""
    failure = []

    def run():
        try:
            work()
        except BaseException as e:  # handed to the test's thread
            failure.append(e)

    thread = threading.Thread(target=run, daemon=True)
    thread.start()

    def join(timeout_s):
        thread.join(timeout_s)
        assert not thread.is_alive(), "the signalling thread did not finish"
        if failure:
            raise failure[0]
    return join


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
    for line in ("#SBATCH --array=0-1", "#SBATCH --time=30", "#SBATCH --signal=B:TERM@20", "#SBATCH --requeue",
                 "tests=(dense-q60 dense-q60-slow)"):
        assert line in array_script, line
    submit = open(os.path.join(cluster_dir, "slurm", "submit.sh")).read()
    assert f"--dependency=afterok:$id_prepare_dense --kill-on-invalid-dep=yes tests-dense.sbatch" in submit, submit

    # The slow test's first attempt, once it has written a stage checkpoint, gets the time limit's
    # signal; so does every attempt of the held study's test. The signals go out from a thread
    # while the same study runs here.
    slow_id = sub["study_jobs"]["dense-q60-slow"]
    slow_checkpoints = os.path.join(cluster_dir, "runs", "dense-q60-slow", "checkpoints", "step-*.state")

    def signal_the_slow_test():
        wait_until(lambda: glob.glob(slow_checkpoints), "a stage checkpoint of dense-q60-slow", 1200)
        signal_as_at_the_time_limit(slow_id)

    held = tmp_path / "held.toml"
    held.write_text(HELD)
    held_dir = str(tmp_path / "held")
    grainlab("study", str(held), "-o", held_dir, "--slurm")
    held_sub = submissions(held_dir)[-1]
    held_ids = sorted(set(i.split("_")[0] for i in held_sub["slurm_jobs"].values()))
    held_id = held_sub["study_jobs"]["held"]

    def signal_the_held_test_at_every_attempt():
        for attempt in (1, 2):
            # The attempt's run has started (its first progress line, after the job's header).
            wait_until(lambda: log_lines(held_dir, "held", "=== grainlab study") == attempt
                       and log_lines(held_dir, "held", "[") >= attempt, f"attempt {attempt} of the held test", 1200)
            signal_as_at_the_time_limit(held_id)

    join_slow = in_background(signal_the_slow_test)
    join_held = in_background(signal_the_held_test_at_every_attempt)

    # The same study here, one job at a time, while Slurm runs its copy.
    local_dir = str(tmp_path / "here")
    grainlab("study", str(study), "-o", local_dir, "-j", "1", "--threads-per-job", "1")

    failing = tmp_path / "failing.toml"
    failing.write_text(FAILING)
    failing_dir = str(tmp_path / "failing")
    grainlab("study", str(failing), "-o", failing_dir, "--slurm")
    failing_ids = sorted(set(i.split("_")[0] for i in submissions(failing_dir)[-1]["slurm_jobs"].values()))

    join_slow(1200)
    join_held(1200)
    # A hang guard only: every job ends on its own once signalled.
    wait_for_slurm(ids + failing_ids + held_ids, timeout_s=1800)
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
    # Its requeue is its own: the other task of its array ran once.
    assert [r["state"] for r in rows if r["id"] == jobs["dense-q60"]] == ["COMPLETED"], rows
    assert len(attempts) >= 2 and any(r["state"] == "REQUEUED" for r in attempts), attempts
    state = json.load(open(os.path.join(cluster_dir, "study.json")))
    slow = next(j for j in state["jobs"] if j["name"] == "dense-q60-slow")
    assert slow["status"] == "done" and slow["sessions"] == len(attempts), slow
    log = open(os.path.join(cluster_dir, "logs", "dense-q60-slow.log")).read()
    assert log.count("resuming ") == len(attempts) - 1, log[-2000:]

    # The held test: requeued once (max_restarts = 1), then stopped with the reason in its log.
    held_rows = [r for r in sacct(held_ids) if r["id"] == held_id]
    print("sacct of the held test:")
    for r in held_rows:
        print(f"  {r['id']:<10} {r['name']:<28} {r['state']:<10} {r['start']} -> {r['end']}  {r['elapsed']}")
    assert [r["state"] for r in held_rows] == ["REQUEUED", "FAILED"], held_rows
    held_log = open(os.path.join(held_dir, "logs", "held.log")).read()
    reason = "held stopped at its checkpoint and is not requeued: its 1 restarts (max_restarts = 1) are used up"
    assert reason in held_log, held_log[-2000:]
    status = grainlab("study", held_dir, "--status").stdout
    assert re.search(r"held +test +interrupted .*" + re.escape(reason), status), status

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
