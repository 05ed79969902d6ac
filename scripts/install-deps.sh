#!/usr/bin/env bash
# Every Debian 12 package forcescape needs to build, test and benchmark. Run as root.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
PKGS=(
  # build
  g++ cmake make ccache pkg-config
  # module dependencies
  libopencv-dev libeigen3-dev libhdf5-dev libcgal-dev libboost-dev zlib1g-dev libdeflate-dev libfftw3-dev
  libtomlplusplus-dev
  # the Python package (python/) and its tests and docs example
  pybind11-dev python3-dev python3-pytest python3-matplotlib
  # tests and oracles
  libgtest-dev libgudhi-dev libhera-dev python3-gudhi python3-pot python3-numpy python3-scipy
  python3-opencv python3-h5py r-base-core liggghts lammps
  # function lengths of the tree (tests/docs/function_length_test.py)
  universal-ctags
  # peak memory of a command (GNU time -f %M: tests/imaging/cli_test CliBudget)
  time
  # timing anchors: bench/topology/bench_dense runs the Debian ripser binary (never built
  # here); bench/imaging/bench_png_encode links libpng; bench/correlate/bench_fft FFTW's
  # long-double transform (libfftw3-dev) for its reference
  ripser libpng-dev
  # the MPI build (-DFORCESCAPE_MPI=ON, docs/scaling.md): OpenMPI and parallel HDF5, beside
  # the serial libhdf5-dev (the default build keeps the serial one)
  libopenmpi-dev openmpi-bin libhdf5-openmpi-dev procps
  # fuzzing (libFuzzer) and the report's headless-browser check; llvm-16 for its
  # llvm-symbolizer (a sanitizer report with function names and lines, in CI's log too)
  clang-16 libclang-rt-16-dev llvm-16 chromium
)
apt-get update -qq
apt-get install -y -q --no-install-recommends "${PKGS[@]}"
