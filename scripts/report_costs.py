"""The study report's cost table (scripts/study_report.py): for every job its steps, wall-clock
time and the rate it ran at, microseconds per particle-step, from its manifest.json and
summary.json. The rate is the job's as run: with the study's other jobs and whatever else the
machine did beside it (docs/performance.md has the engine's rates on a quiet machine)."""

import json
import os


def _load(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError):
        return {}


def job_cost(run_dir, job):
    """{steps, particles, threads, us_per_particle_step, cached_trials} of one job; steps of a
    preparation are those of the compaction trials it ran (not those it took from the compaction-trial
    cache, which it did not compute), of a test those of its stages."""
    manifest = _load(os.path.join(run_dir, "manifest.json"))
    summary = _load(os.path.join(run_dir, "summary.json"))
    if job["kind"] == "preparation":
        trials = (summary.get("preparation") or {}).get("trials", [])
        steps = sum(t.get("steps", 0) for t in trials if not t.get("from_cache"))
        cached = sum(1 for t in trials if t.get("from_cache"))
    else:
        steps = sum(s.get("steps", 0) for s in summary.get("stages", []))
        cached = 0
    particles = manifest.get("particles") or (summary.get("preparation") or {}).get("particles")
    wall = job.get("wall_seconds") or 0.0
    rate = 1e6 * wall / (steps * particles) if steps and particles and wall else None
    return {"steps": steps, "particles": particles, "threads": manifest.get("threads"), "us_per_particle_step": rate,
            "cached_trials": cached}


def hosts_text(jobs, runs):
    """The machines the jobs ran on, from their manifests' "host" (util/host_info.hpp): "AMD EPYC
    (family 25, model 1), 2 cores", or each with its count of jobs when they differ. A manifest
    written before manifests named their machine counts as "a machine its manifest does not name"."""
    counts = {}
    for j in jobs:
        host = (_load(os.path.join(runs[j["name"]], "manifest.json")).get("host") or {}).get("text")
        key = host or "a machine its manifest does not name"
        counts[key] = counts.get(key, 0) + 1
    if len(counts) == 1:
        return next(iter(counts))
    return "; ".join(f"{host} ({n} job{'' if n == 1 else 's'})" for host, n in counts.items()) or "no machine (no job ran)"


def cost_section(jobs, runs, study_wall_seconds):
    """The report's 'Wall-clock time' section and its rows."""
    rows = []
    out = ["## Wall-clock time\n",
           "Each job's wall-clock time (all its sessions), its steps (a preparation's compaction trials, a test's "
           "stages; trials taken from the compaction-trial cache are counted under 'cached', not in the steps) and the "
           "rate it ran at, µs per particle-step, as run: beside the study's other jobs on the same machine. "
           f"The jobs ran on {hosts_text(jobs, runs)}.\n",
           "| job | kind | particles | threads | steps | cached trials | wall-clock (s) | µs per particle-step |",
           "|---|---|---|---|---|---|---|---|"]
    for j in jobs:
        c = job_cost(runs[j["name"]], j)
        rows.append(dict(name=j["name"], kind=j["kind"], wall_seconds=j["wall_seconds"], **c))
        rate = f"{c['us_per_particle_step']:.3f}" if c["us_per_particle_step"] else "–"
        out.append(f"| {j['name']} | {j['kind']} | {c['particles'] or '–'} | {c['threads'] or '–'} | {c['steps']} | "
                   f"{c['cached_trials'] or '–'} | {j['wall_seconds']:.0f} | {rate} |")
    total = sum(r["wall_seconds"] for r in rows)
    out.append(f"\nWhole study: {study_wall_seconds or 0:.0f} s of wall-clock ({total:.0f} s of job time).\n")
    return out, rows
