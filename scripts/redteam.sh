#!/usr/bin/env bash
# The red team's whole bad-input table and faults (issue 13), re-run against build/memdem:
#   scripts/redteam.sh                 full run (~15 min on the shared 2-core machine), results in
#                                      results/redteam/results.{md,json}
#   scripts/redteam.sh --quick         the subset of ctest RedTeam.Quick (< 3 min)
#   scripts/redteam.sh --only 'D2[0-9]' ...   any option of tests/redteam/redteam.py (see its --help)
# Environment: MEMDEM (default build/memdem), OUT (default results/redteam). Run as root for the tmpfs faults
# (read-only folder, full disk); otherwise they are reported SKIPPED. Exit 1 if any crash, hang, wrong exit
# status, wrong output or slow answer.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
export MEMDEM_DATA_PATH="$(cd "$ROOT/.." && pwd)/shared/data/ground_motions${MEMDEM_DATA_PATH:+:$MEMDEM_DATA_PATH}"
exec python3 "$ROOT/tests/redteam/redteam.py" --memdem "${MEMDEM:-$ROOT/build/memdem}" \
  --out "${OUT:-$ROOT/results/redteam}" "$@"
