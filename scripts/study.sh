#!/usr/bin/env bash
# Sets everything up, then runs the main job: the paper's 3x3 study with the static and
# dynamic models (results in results/study: results.csv, fig4.png/.svg, configurations_<series>.png, REPORT.md).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
MPLBACKEND=Agg .venv/bin/orthograsp study --out results/study "$@"
