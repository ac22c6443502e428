#!/usr/bin/env bash
# Installs everything grainlab needs to build, test, install (docs/install.md) and draw figures,
# from Debian 12 packages.
# Usage (as root): bash scripts/install-deps.sh
set -euo pipefail
if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; else SUDO=; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends \
  build-essential cmake pkg-config ccache \
  libeigen3-dev libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev \
  libgtest-dev libgmock-dev libbenchmark-dev \
  python3 python3-matplotlib python3-numpy python3-pytest python3-dev pybind11-dev python3-pybind11 \
  python3-venv python3-pip python3-setuptools python3-wheel git \
  clang-14 libclang-rt-14-dev \
  slurm-wlm slurmdbd munge mariadb-server >/dev/null
echo "grainlab: dependencies installed"
