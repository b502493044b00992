#!/usr/bin/env bash
# Regenerates the verification record of Qi & Ye (2017) section 4 (issue 6): every run, table and plot of
# doc/verification.md. Usage (from anywhere, after the README set-up has built build/memdem):
#
#   scripts/reproduce.sh [PART ...]        PART = bend45 dome frame bend45dyn impact doc (default: all);
#                                        frame = frame_modal frame_dem frame_fem
#
# Environment: MEMDEM (program, default build/memdem), REPRO_OUT (default results/reproduce),
# REPRO_FORCE=1 (re-run even when a run's summary.json exists; by default finished runs are reused),
# REPRO_FRAME_DEM_DURATION (seconds of the explicit-damping DEM frame run frame6/dem_explicit, default 5 (past the 4.77 s peak): the
# reference of the implicit scheme; the full 12 s explicit run needs 8.5 M steps at dt 1.41e-6 s, while
# frame6/dem, the model file's implicit damping, runs the full 12 s at 0.8 x the undamped step), REPRO_BEND_DEM_LEVELS (default "11 21 41 81"), REPRO_THREADS (OpenMP threads
# of the DEM runs, default 1: on a loaded 2-core machine a second thread mostly waits at barriers).
# Every run is started with `nice`; progress and the wall time of each run and part are printed and written to
# $REPRO_OUT/timings.csv. Measured on the shared 2-core machine: see the closing table of doc/verification.md.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
MEMDEM="${MEMDEM:-$root/build/memdem}"
OUT="${REPRO_OUT:-$root/results/reproduce}"
FORCE="${REPRO_FORCE:-0}"
FRAME_DEM_DURATION="${REPRO_FRAME_DEM_DURATION:-5}"
BEND_DEM_LEVELS="${REPRO_BEND_DEM_LEVELS:-11 21 41 81}"
THREADS="${REPRO_THREADS:-1}"
IMPACT_SOLVERS="${REPRO_IMPACT_SOLVERS:-fem dem}"
IMPACT_LOADS="${REPRO_IMPACT_LOADS:-4000 5000 6000}"  # P0 [kN] of eq. (30)  # the explicit DEM impact runs are long (stable step with beta)
# The Python with matplotlib (the distribution's python3-matplotlib lives in /usr/bin/python3, not in a pyenv).
if [ -z "${PYTHON:-}" ]; then
  PYTHON=python3
  for p in /usr/bin/python3 python3; do
    if "$p" -c "import matplotlib, numpy" 2>/dev/null; then PYTHON="$p"; break; fi
  done
fi
export MEMDEM_DATA_PATH="$(cd "$root/.." && pwd)/shared/data/ground_motions${MEMDEM_DATA_PATH:+:$MEMDEM_DATA_PATH}"
parts=("$@")
[ ${#parts[@]} -eq 0 ] && parts=(bend45 dome frame bend45dyn impact doc)
mkdir -p "$OUT"
[ -x "$MEMDEM" ] || { echo "reproduce: $MEMDEM not found; run the README set-up (scripts/setup.sh) first" >&2; exit 1; }
timings="$OUT/timings.csv"
[ -f "$timings" ] || echo "kind,name,wall_s,status" > "$timings"
t_all=$(date +%s.%N)

log() { printf '[reproduce %s] %s\n' "$(date +%H:%M:%S)" "$*"; }
elapsed() { python3 -c "import sys; print('%.1f' % (float(sys.argv[2]) - float(sys.argv[1])))" "$1" "$(date +%s.%N)"; }

# run NAME SOLVER MODEL [--set ...]: memdem SOLVER MODEL -o $OUT/NAME, skipped when its summary.json exists.
# The program's own exit status is recorded (3 = numerical failure, e.g. the FEM losing convergence, is a
# result of this record, not a failure of the script).
run() {
  local name="$1" solver="$2" model="$3"; shift 3
  local dir="$OUT/$name" sub="$solver"
  [ "$solver" = modal ] && sub=modal  # memdem modal writes its outputs under modal/
  # A finished run is reused unless its recorded command (cmd.txt; runs without one are reused) differs.
  local cmd="memdem $solver $model $*"
  if [ "$FORCE" != 1 ] && [ -f "$dir/$sub/summary.json" ]; then
    if [ ! -f "$dir/cmd.txt" ] || [ "$(cat "$dir/cmd.txt")" = "$cmd" ]; then
      log "reuse $name ($dir/$sub/summary.json)"; return 0
    fi
    log "rerun $name: its command changed (was: $(cat "$dir/cmd.txt"))"
  fi
  mkdir -p "$dir"
  rm -f "$dir/cmd.txt"
  log "run   $name: memdem $solver $model $*"
  local t0=$(date +%s.%N) rc=0
  nice -n 10 "$MEMDEM" -q "$solver" "$model" -o "$dir" "$@" > "$dir/$solver.log" 2>&1 || rc=$?
  local dt=$(elapsed "$t0")
  echo "run,$name,$dt,$rc" >> "$timings"
  echo "$cmd" > "$dir/cmd.txt"
  log "done  $name in $dt s (exit $rc)"
}

part_begin() { log "=== part $1 ==="; t_part=$(date +%s.%N); }
part_end() { local dt=$(elapsed "$t_part"); echo "part,$1,$dt,0" >> "$timings"; log "=== part $1 done in $dt s ==="; }

for part in "${parts[@]}"; do
  case "$part" in
  bend45)
    part_begin bend45
    m=data/models/bend45_static.json
    for n in 8 16 64; do run "bend45_static/fem_e$n" fem "$m" --set discretization.fem.elements_per_member=$n; done
    for n in $BEND_DEM_LEVELS; do run "bend45_static/dem_p$n" dem "$m" --threads "$THREADS" --set discretization.dem.particles_per_member=$n; done
    part_end bend45 ;;
  dome)
    part_begin dome
    m=data/models/k6_dome_static.json
    run k6_dome_static/fem fem "$m"
    run k6_dome_static/dem dem "$m" --threads "$THREADS"
    part_end dome ;;
  frame|frame_modal|frame_fem|frame_dem)
    part_begin "$part"
    m=data/models/frame6_elcentro.json
    if [ "$part" = frame ] || [ "$part" = frame_modal ]; then
      run frame6/modal_e1 modal "$m"
      run frame6/modal_e1_cons modal "$m" --set discretization.fem.mass=consistent
      run frame6/modal_e1_cons_eb modal "$m" --set discretization.fem.mass=consistent --set discretization.beam_theory=euler_bernoulli
      run frame6/modal_e4_cons modal "$m" --set discretization.fem.elements_per_member=4 --set discretization.fem.mass=consistent
    fi
    if [ "$part" = frame ] || [ "$part" = frame_dem ]; then
      # the model file's damping.integration "implicit" (issue 8), the full 12 s at 0.8 x the undamped step
      run frame6/dem dem "$m" --threads "$THREADS"
      # its reference: the explicit dashpots (stable step with beta, ~100 x smaller) over the first seconds
      run frame6/dem_explicit dem "$m" --threads "$THREADS" --set damping.integration=explicit --set analysis.duration=$FRAME_DEM_DURATION
    fi
    if [ "$part" = frame ] || [ "$part" = frame_fem ]; then
      run frame6/fem_e1 fem "$m"
      run frame6/fem_e4 fem "$m" --set discretization.fem.elements_per_member=4
    fi
    part_end "$part" ;;
  bend45dyn)
    part_begin bend45dyn
    m=data/models/bend45_dynamic.json
    run bend45_dynamic/fem_e8 fem "$m"
    run bend45_dynamic/dem_p11 dem "$m" --threads "$THREADS"
    part_end bend45dyn ;;
  impact)
    part_begin impact
    m=data/models/k6_dome_impact.json
    for p in $IMPACT_LOADS; do
      f=$(python3 -c "print(-$p*1000.0)")
      mp="$m"  # Fig. 13: the 5000 kN case writes its configurations as a ParaView series (VTK every 0.01 s)
      if [ "$p" = 5000 ]; then
        mp="$OUT/k6_dome_impact/k6_dome_impact_vtk.json"
        mkdir -p "$OUT/k6_dome_impact"
        python3 -c "import json,sys; m=json.load(open(sys.argv[1])); m.setdefault('output', {})['vtk_interval']=0.01; json.dump(m, open(sys.argv[2], 'w'), indent=1)" "$m" "$mp"
      fi
      for solver in $IMPACT_SOLVERS; do
        if [ "$solver" = dem ]; then
          run "k6_dome_impact/dem_P$p" dem "$mp" --threads "$THREADS" --set "loads[0].force=[0,0,$f]"
        else
          run "k6_dome_impact/fem_P$p" fem "$mp" --set "loads[0].force=[0,0,$f]"
        fi
      done
    done
    part_end impact ;;
  doc)
    part_begin doc
    nice -n 10 "$PYTHON" scripts/reproduce/make_verification.py "$OUT" "$root/doc/verification.md" "$root/doc/img"
    part_end doc ;;
  *) echo "reproduce: unknown part '$part' (bend45 dome frame frame_modal frame_dem frame_fem bend45dyn impact doc)" >&2; exit 2 ;;
  esac
done
log "all requested parts done in $(elapsed "$t_all") s; record: $OUT, doc/verification.md"
