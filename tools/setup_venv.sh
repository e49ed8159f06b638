#!/usr/bin/env bash
# Creates (or reuses) .venv in the checkout and installs MapRF into it.
#   bash tools/setup_venv.sh           runtime (CPU build of torch)
#   bash tools/setup_venv.sh tests     runtime, the test tools and the
#                                      optional set (the av2 and nuScenes
#                                      devkits, which the real-data tests
#                                      use)
# PYTHON picks the interpreter that makes the venv (default python3).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/bin/python ]; then
    "${PYTHON:-python3}" -m venv .venv
fi
# torch first and pinned: anything unpinned would pull a CUDA build.
reqs=(-r requirements/cpu.txt -r requirements/runtime.txt)
if [ "${1:-}" = "tests" ]; then
    reqs+=(-r requirements/tests.txt -r requirements/optional.txt)
fi
.venv/bin/python -m pip install --quiet --disable-pip-version-check "${reqs[@]}"
if [ "${1:-}" = "tests" ]; then
    # without its pins (numpy<2, Shapely~=2.0.3), which break av2; its own
    # dependencies are in optional.txt (docs/install.md)
    .venv/bin/python -m pip install --quiet --disable-pip-version-check \
        --no-deps nuscenes-devkit==1.2.0
fi
.venv/bin/python -m pip install --quiet --disable-pip-version-check \
    --no-build-isolation --no-deps -e .
