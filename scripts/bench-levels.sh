#!/usr/bin/env bash
# The standard workload at every SIMD level this CPU runs (grainlab bench --simd), and beside it
# any other grainlab binaries (earlier versions, other builds), interleaved: for REPEATS rounds,
# for 1 thread (pinned to core 0 with taskset) and 2 threads, each configuration once. Prints the
# median and the range of µs per particle-step per configuration, with the CPU.
#
# usage: scripts/bench-levels.sh [LABEL=BINARY ...]     (from the repository root)
#   e.g. scripts/bench-levels.sh first-version=/tmp/v1/build/grainlab
#   env: STEPS (1000), WARMUP (200), REPEATS (3), BUILD (build)
set -euo pipefail
cd "$(dirname "$0")/.."
STEPS=${STEPS:-1000}
WARMUP=${WARMUP:-200}
REPEATS=${REPEATS:-3}
GRAINLAB="${BUILD:-build}/grainlab"
[[ -x "$GRAINLAB" ]] || { echo "error: $GRAINLAB not built" >&2; exit 1; }
levels=$("$GRAINLAB" bench --steps 1 --warmup 0 --threads 1 | sed -n 's/^simd_level: *[a-z0-9]* (this CPU runs: \(.*\))$/\1/p' | tr -d ',')
configs=()
for level in $levels; do configs+=("level-$level=$GRAINLAB --simd $level"); done
for extra in "$@"; do configs+=("${extra%%=*}=${extra#*=}"); done
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for r in $(seq "$REPEATS"); do
  for threads in 1 2; do
    pin=(); [[ $threads == 1 ]] && pin=(taskset -c 0)
    for c in "${configs[@]}"; do
      label=${c%%=*}; read -r -a cmd <<<"${c#*=}"
      us=$("${pin[@]}" "${cmd[0]}" bench "${cmd[@]:1}" --threads "$threads" --steps "$STEPS" --warmup "$WARMUP" |
           awk '/^us_per_particle_step:/ {print $2}')
      echo "$label $threads $us" | tee -a "$out" >&2
    done
  done
done
echo "CPU: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //'); $STEPS timed + $WARMUP warmup steps, median (range) of $REPEATS"
echo "| configuration | 1 thread | 2 threads |"
echo "| --- | --- | --- |"
for c in "${configs[@]}"; do
  label=${c%%=*}
  row="| $label"
  for threads in 1 2; do
    row+=" | $(awk -v l="$label" -v t="$threads" '$1 == l && $2 == t {print $3}' "$out" | sort -g |
              awk '{v[NR] = $1} END {printf "%.4f (%.4f-%.4f)", v[int((NR + 1) / 2)], v[1], v[NR]}')"
  done
  echo "$row |"
done
