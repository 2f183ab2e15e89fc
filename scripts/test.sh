#!/usr/bin/env bash
# Sets everything up, then runs all tests: the C++ unit tests (ctest) and the Python
# tests (pytest, including the end-to-end reproduction of the paper's study).
# `--sanitize` (or ORTHOGRASP_SANITIZE=1) adds the sanitizer job (scripts/sanitize.sh)
# after them; every other argument goes to pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
sanitize="${ORTHOGRASP_SANITIZE:-0}"
pytest_args=()
for arg in "$@"; do
  if [ "$arg" = "--sanitize" ]; then sanitize=1; else pytest_args+=("$arg"); fi
done
bash scripts/setup.sh

echo "== C++ unit tests (ctest)"
cmake -S . -B build/ctest -G Ninja -DCMAKE_BUILD_TYPE=Release -DORTHOGRASP_BUILD_PYTHON=OFF >/dev/null
cmake --build build/ctest -j 2
(cd build/ctest && ctest --output-on-failure -j 2)

echo "== Python tests (pytest)"
set +e
MPLBACKEND=Agg .venv/bin/python -m pytest -q tests/python ${pytest_args[@]+"${pytest_args[@]}"}
rc=$?
set -e
if [ $rc -eq 5 ]; then
  echo "pytest collected no tests: that is a failure here" >&2
  exit 1
fi
if [ $rc -ne 0 ]; then exit $rc; fi
if [ "$sanitize" = "1" ]; then
  bash scripts/sanitize.sh
fi
