#!/usr/bin/env bash
# Smoke test of an installed grainlab (docs/install.md), from an empty folder with nothing of the
# source tree on any path: --version, a tiny protocol and its figures, a tiny study and its
# report, the benchmark on the installed packing, the manual page, and `import grainlab` with
# the same version.
#   install-smoke.sh GRAINLAB [PYTHON [SOURCE_TREE]]
# GRAINLAB: the installed command; PYTHON: the interpreter that imports the installed package
# (default /usr/bin/python3; PYTHONPATH is passed on as it is); SOURCE_TREE: a checkout that no
# file used may come from (default: none to check).
set -euo pipefail
grainlab=$(readlink -f "$1")
python=${2:-/usr/bin/python3}
source_tree=${3:-}
work=$(mktemp -d /tmp/grainlab-smoke-XXXXXX)
trap 'rm -rf "$work"' EXIT
cd "$work"
export PATH="$(dirname "$grainlab"):/usr/bin:/bin"
unset GRAINLAB_PLOT_SCRIPT GRAINLAB_REPORT_SCRIPT GRAINLAB_SOURCE_DIR GRAINLAB_BINARY GRAINLAB_SIMD
start=$SECONDS
step() { echo "-- smoke: $1 ($((SECONDS - start)) s)"; }
fail() { echo "install smoke test FAILED: $*" >&2; exit 1; }

step "grainlab --version"
grainlab --version | tee version.txt
version=$(sed -n 's/^grainlab \([0-9.]*\)$/\1/p' version.txt)
[ -n "$version" ] || fail "no version in grainlab --version"
grep -q '^commit: ' version.txt && grep -q '^compiler: ' version.txt && grep -q '^SIMD levels: ' version.txt ||
  fail "--version lacks a field"
share="$(dirname "$grainlab")/../share"
[ -s "$share/man/man1/grainlab.1" ] || fail "no manual page in $share/man/man1"
[ -d "$share/grainlab/examples" ] && [ -d "$share/grainlab/docs" ] || fail "no examples or docs in $share/grainlab"
# Every script the installed ones import is installed beside them.
/usr/bin/python3 -c "import sys; sys.path.insert(0, sys.argv[1]); import plot_run, study_report" \
  "$share/grainlab/scripts" || fail "an installed script imports one that is not installed"

cat > tiny.toml <<'EOF'
[specimen]
particles = 400
grading_diameter_mm = [0.15, 0.30]
grading_passing_percent = [0.0, 100.0]
allow_small_diameter_ratio = true
p0_kPa = 200.0
compaction_friction = 0.1
growth_steps = 2000

[[stages]]
name = "shear"
type = "drained"
axial_strain_rate = 5.0
[stages.stop]
max_steps = 1500

[output]
every = 100
progress_seconds = 30.0
EOF
step "grainlab run (a 400-sphere protocol)"
grainlab check tiny.toml > /dev/null
grainlab run tiny.toml -o run > run.log 2>&1 || { cat run.log; fail "run"; }
grep -q "\"commit\"" run/manifest.json || fail "manifest.json has no build commit"
step "grainlab plot"
grainlab plot run > plot.log 2>&1 || { cat plot.log; fail "plot"; }
ls run/figures/*.png > /dev/null || fail "no figures"

cat > study.toml <<'EOF'
[study]
title = "smoke study"

[protocol.specimen]
particles = 400
grading_diameter_mm = [0.15, 0.30]
grading_passing_percent = [0.0, 100.0]
allow_small_diameter_ratio = true
p0_kPa = 200.0
growth_steps = 2000

[protocol.output]
every = 200
progress_seconds = 30.0

[[specimens]]
name = "dense"
compaction_friction = 0.0

[[stages]]
name = "drained"
type = "drained"
axial_strain_rate = 5.0
[stages.stop]
q_kPa = 60.0
axial_strain = 0.05

[[stages]]
name = "csd"
type = "csd"
csd_mode = "mean_stress_ramp"
mean_stress_rate_kPa_s = 40000.0
[stages.stop]
q_below_fraction = 0.8
max_steps = 5000

[[tests]]
name = "dense-q60"
specimen = "dense"
q_kPa = 60.0
EOF
step "grainlab study (one specimen, one test, the report)"
grainlab study study.toml -o study -j 1 > study.log 2>&1 || { cat study.log; fail "study"; }
[ -s study/report/reproduction.md ] || fail "no study report"
step "grainlab bench (the installed packing)"
grainlab bench --steps 20 --warmup 0 --threads 1 > bench.log 2>&1 || { cat bench.log; fail "bench"; }
grep -q "^particles: *33480" bench.log || fail "bench did not read the 33,480-sphere packing"

step "import grainlab ($python)"
"$python" - "$version" "$source_tree" <<'EOF'
import os
import sys

import grainlab

version, source_tree = sys.argv[1], sys.argv[2]
where = os.path.realpath(grainlab.__file__)
print(f"grainlab {grainlab.__version__} from {where}; build {grainlab.build_info()}")
assert grainlab.__version__ == version, (grainlab.__version__, version)
assert grainlab.build_info()["version"] == version
if source_tree:
    assert not where.startswith(os.path.realpath(source_tree) + os.sep), f"imported from the source tree: {where}"
# The module finds the installed scripts as the command does (beside its own files).
assert grainlab.plot(["run"], "figures-python") == 0
assert os.path.exists("figures-python/plot-data.json")
sim = grainlab.Simulation()
sim.add_material("grain", density=2650.0, shear_modulus=12e9, poisson_ratio=0.15, friction=0.3)
sim.add_sphere((0, 0, 0), 1e-3)
assert sim.particle_count == 1
EOF
if [ -n "$source_tree" ]; then
  for f in run/manifest.json study/report/reproduction.md; do
    ! grep -q "$(readlink -f "$source_tree" 2>/dev/null || echo "$source_tree")/" "$f" || fail "$f names the source tree"
  done
fi
step "passed"
