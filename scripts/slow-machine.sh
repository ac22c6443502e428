#!/usr/bin/env bash
# Runs a command as if on a slower CPU: competing busy processes share every core with it, so
# that it gets about 1/(1 + LOAD_PER_CORE) of each core (the Linux scheduler shares a core
# fairly between runnable processes of one nice level). With ONE_CORE=1 the command and its
# load are also pinned to the first core (taskset), as on a 1-core machine.
#
# usage: scripts/slow-machine.sh COMMAND [ARGS...]
#   env: LOAD_PER_CORE (1: about half speed), ONE_CORE (0)
# example, the whole suite at about half speed:
#   scripts/slow-machine.sh ctest --test-dir build -j2 --output-on-failure
set -euo pipefail
[[ $# -gt 0 ]] || { echo "usage: $0 COMMAND [ARGS...]" >&2; exit 2; }
LOAD_PER_CORE=${LOAD_PER_CORE:-1}
ONE_CORE=${ONE_CORE:-0}
cores=$(nproc)
pin=()
if [[ "$ONE_CORE" == 1 ]]; then
  cores=1
  pin=(taskset -c 0)
fi
loads=()
cleanup() { [[ ${#loads[@]} -gt 0 ]] && kill "${loads[@]}" 2>/dev/null; wait 2>/dev/null || true; }
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
for _ in $(seq $((cores * LOAD_PER_CORE))); do
  "${pin[@]}" bash -c 'while :; do :; done' &
  loads+=($!)
done
echo "slow-machine: ${#loads[@]} busy processes on $cores core(s) ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //'))" >&2
start=$SECONDS
set +e
"${pin[@]}" "$@"
code=$?
set -e
echo "slow-machine: '$*' exited $code after $((SECONDS - start)) s" >&2
exit "$code"
