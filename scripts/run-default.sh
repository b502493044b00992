#!/usr/bin/env bash
# The main job on the embedded default case: set-up (packages + build), then the 45-degree bend of Qi & Ye
# (2017) section 4.1, generated from the program's built-in preset, validated, and compared: DEM against the
# FEM reference and the published values (tip coordinates table, report.json/.md and plots).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --program-only
out=results/default
mkdir -p "$out"
./build/memdem generate arc --preset bend45 --name bend45_static -o "$out/bend45_static.json"
./build/memdem validate "$out/bend45_static.json"
# The published reference tables are found beside the model (data/references/<name>.references.json).
./build/memdem compare "$out/bend45_static.json" -o "$out" --reference data/references/bend45_static.references.json
