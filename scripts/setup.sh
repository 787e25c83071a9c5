#!/usr/bin/env bash
# Installs every build and run dependency from Debian's packages. Run as root on a fresh machine.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
$SUDO apt-get update -qq
# chromium, paraview, slurm-wlm and munge are for the test suite only: Chromium renders
# `landscape report`'s page (tests/report_browser_test.sh), ParaView's pvpython opens every
# VTK output (tests/paraview_test.sh), and the Slurm test starts its own single-node cluster
# (tests/slurm_test.sh). Their daemons are not started here.
$SUDO apt-get install -y -qq \
  build-essential cmake ninja-build pkg-config git \
  libeigen3-dev libtbb-dev libopenvdb-dev libboost-iostreams-dev libblosc-dev zlib1g-dev \
  libnanoflann-dev libopenmesh-dev libtinyobjloader-dev libassimp-dev \
  clang libclang-rt-dev \
  nlohmann-json3-dev libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev \
  assimp-testmodels \
  python3 python3-dev python3-numpy python3-pytest python3-matplotlib pybind11-dev \
  chromium paraview slurm-wlm munge >/dev/null
echo "setup: dependencies installed"
