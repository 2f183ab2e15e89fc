#!/usr/bin/env bash
# Sets everything up, then runs all tests: the C++ unit tests (ctest) and the Python
# tests (pytest, including the end-to-end reproduction of the paper's study).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh

echo "== C++ unit tests (ctest)"
cmake -S . -B build/ctest -G Ninja -DCMAKE_BUILD_TYPE=Release -DORTHOGRASP_BUILD_PYTHON=OFF >/dev/null
cmake --build build/ctest -j 2
(cd build/ctest && ctest --output-on-failure -j 2)

echo "== Python tests (pytest)"
set +e
MPLBACKEND=Agg .venv/bin/python -m pytest -q tests/python "$@"
rc=$?
set -e
if [ $rc -eq 5 ]; then
  echo "pytest collected no tests: that is a failure here" >&2
  exit 1
fi
exit $rc
