#!/usr/bin/env bash
# Fresh Debian 12 machine, as root: install dependencies, build, run the demo.
# Usage: bash scripts/demo.sh [out-dir]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)" --target forcescape forcescape_python
# The Python package for Debian's /usr/bin/python3 (docs/python.md): import forcescape
cmake --install build --component python
./build/cli/forcescape demo --out "${1:-forcescape-demo}"
