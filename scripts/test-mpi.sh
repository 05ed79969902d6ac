#!/usr/bin/env bash
# The MPI build (-DFORCESCAPE_MPI=ON: OpenMPI + parallel HDF5, docs/scaling.md) and its
# tests: the pipeline's tests (the serial paths, now over parallel HDF5's library) and
# pipeline_mpi (mpirun -n 1, 2, 3 oversubscribed against the serial run, kills, crash
# points, a bad frame). The crash test (label slow) runs in the serial build only.
# Usage: bash scripts/test-mpi.sh [build-dir]     (default build-mpi)
# Packages: scripts/install-deps.sh (libopenmpi-dev openmpi-bin libhdf5-openmpi-dev).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD="${1:-build-mpi}"
# Objects that do not include hdf5.h are the serial build's compile commands: with the
# same ccache base dir they come from the cache (CMakeLists.txt, forcescape_hdf5_mpi).
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}" CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-1}"
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DFORCESCAPE_MPI=ON -DFORCESCAPE_BUILD_PYTHON=OFF \
  -DFORCESCAPE_BUILD_BENCH=OFF
cmake --build "$BUILD" -j"$(nproc)"
# mpirun as root (CI machines) needs both switches; tests/pipeline/mpi_test.py passes
# --allow-run-as-root --oversubscribe itself.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
ctest --test-dir "$BUILD" --output-on-failure --timeout 900 -j"$(nproc)" -L pipeline -LE slow
