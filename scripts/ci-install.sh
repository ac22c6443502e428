#!/usr/bin/env bash
# The three ways to install grainlab (docs/install.md), each followed by the smoke test
# (scripts/install-smoke.sh) run with the checkout renamed away, so that nothing at run time can
# come from the source tree; after the pip install, the Python test suite runs against the
# installed package.
#   scripts/ci-install.sh [prefix|deb|pip ...]    (default: all three)
# BUILD: the CMake build folder of the README's commands (default build/); RENAME=0 keeps the
# checkout where it is (for runs beside other work in it). The deb path installs the package
# with apt-get and removes it again (root).
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
build=$(readlink -f "${BUILD:-$repo/build}")
rename=${RENAME:-1}
modes=("$@")
[ ${#modes[@]} -gt 0 ] || modes=(prefix deb pip)
tmp=$(mktemp -d /tmp/grainlab-install-XXXXXX)
cp "$repo/scripts/install-smoke.sh" "$tmp/"
away="$repo.renamed-by-ci-install"
restore() { if [ -e "$away" ] && [ ! -e "$repo" ]; then mv "$away" "$repo"; fi; }
cleanup() {
  restore
  if [ "${deb_installed:-0}" = 1 ]; then apt-get remove -y grainlab > /dev/null 2>&1 || true; fi
  rm -rf "$tmp"
}
trap cleanup EXIT
python_dir=$(/usr/bin/python3 -c 'import sys; print(f"python{sys.version_info[0]}.{sys.version_info[1]}")')

# smoke GRAINLAB PYTHON [PYTHONPATH]: the smoke test with the checkout out of the way.
smoke() {
  cd "$tmp"
  if [ "$rename" = 1 ]; then mv "$repo" "$away"; fi
  PYTHONPATH="${3:-}" bash "$tmp/install-smoke.sh" "$1" "$2" "$repo"
  restore
}

for mode in "${modes[@]}"; do
  start=$SECONDS
  case "$mode" in
    prefix)
      echo "== install: cmake --install into a temporary prefix"
      cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
      smoke "$tmp/prefix/bin/grainlab" /usr/bin/python3 "$tmp/prefix/lib/$python_dir/dist-packages"
      ;;
    deb)
      echo "== install: cpack -G DEB, apt-get install ./grainlab_*.deb"
      (cd "$build" && rm -f grainlab_*.deb && cpack -G DEB > "$tmp/cpack.log") || { cat "$tmp/cpack.log"; exit 1; }
      deb=$(ls "$build"/grainlab_*_*.deb)
      dpkg-deb -f "$deb" Package Version Architecture Depends
      apt-get install -y "$deb" > "$tmp/apt.log" 2>&1 || { cat "$tmp/apt.log"; exit 1; }
      deb_installed=1
      smoke /usr/bin/grainlab /usr/bin/python3
      apt-get remove -y grainlab > /dev/null
      deb_installed=0
      ;;
    pip)
      echo "== install: pip install --no-build-isolation . in a venv over Debian's python3"
      /usr/bin/python3 -m venv --system-site-packages "$tmp/venv"
      (cd "$repo" && "$tmp/venv/bin/pip" install --no-build-isolation . > "$tmp/pip.log" 2>&1) ||
        { tail -50 "$tmp/pip.log"; exit 1; }
      smoke "$tmp/venv/bin/grainlab" "$tmp/venv/bin/python"
      echo "-- the Python tests against the installed package"
      (cd "$tmp" && env -u PYTHONPATH GRAINLAB_BINARY="$tmp/venv/bin/grainlab" GRAINLAB_SOURCE_DIR="$repo" \
        "$tmp/venv/bin/python" -c 'import grainlab, sys; assert "/venv/" in grainlab.__file__, grainlab.__file__' &&
        env -u PYTHONPATH GRAINLAB_BINARY="$tmp/venv/bin/grainlab" GRAINLAB_SOURCE_DIR="$repo" \
        "$tmp/venv/bin/python" -m pytest -q -p no:cacheprovider "$repo/tests/python")
      ;;
    *)
      echo "ci-install.sh: unknown mode '$mode' (prefix, deb or pip)" >&2
      exit 2
      ;;
  esac
  echo "== install: $mode took $((SECONDS - start)) s"
done
