#!/usr/bin/env bash
# The paper's figures (8, 9, 12) and the success-rate table, from fresh runs.
#
#   tools/make_figures.sh            # 5 trials each of Objects 1-3 on carpet, 10 per paper scenario
#   TRIALS=10 TABLE_TRIALS=20 JOBS=2 tools/make_figures.sh
#   tools/make_figures.sh --out DIR  # everything into DIR instead of results/figures
#
# In a checkout it builds legipulate in build-plots/ (Release) unless LEGIPULATE names a binary;
# installed (P/share/legipulate/tools/make_figures.sh) it runs P/bin/legipulate and writes into
# ./legipulate-figures of the folder it is called from unless --out says otherwise (a relative
# --out is taken from the calling folder either way). It runs
#   legipulate run scenarios/paper/<scenario>.yaml --trial K --out D --log D
# with D = OUT/runs/<scenario>/<K> (result.json and timeseries.csv side by side), runs
# `legipulate batch scenarios/paper --trials TABLE_TRIALS` into OUT/batch/ for the table, and
# runs one walking trial (scenarios/walk/walk_nothing_carpet.yaml) into OUT/walk_run/ for the gait
# figure, and calls tools/plot_results.py to write OUT/*.png (each with a .pdf and an .svg beside it),
# success_table.md and summary.md. OUT is results/figures unless --out says otherwise; there the
# runs, the batch folder and the SVGs are not committed (results/figures/.gitignore).
set -euo pipefail
caller=$PWD
cd "$(dirname "$0")/.."
installed=false
if [[ ! -f CMakeLists.txt && -x ../../bin/legipulate ]]; then installed=true; fi

TRIALS=${TRIALS:-5}
TABLE_TRIALS=${TABLE_TRIALS:-10}
JOBS=${JOBS:-2}
SCENARIOS=${SCENARIOS:-"object1_carpet object2_carpet object3_carpet"}
OUT=results/figures
$installed && OUT=$caller/legipulate-figures
while [[ $# -gt 0 ]]; do
  case $1 in
    --out) [[ $# -ge 2 ]] || { echo "make_figures.sh: --out needs a folder" >&2; exit 2; }
           OUT=$2; [[ $OUT == /* ]] || OUT=$caller/$OUT; shift 2 ;;
    *) echo "make_figures.sh: unknown argument '$1' (only --out DIR)" >&2; exit 2 ;;
  esac
done
PYTHON=${PYTHON:-/usr/bin/python3}

if [[ -z "${LEGIPULATE:-}" ]] && $installed; then
  LEGIPULATE=$(cd ../../bin && pwd)/legipulate
elif [[ -z "${LEGIPULATE:-}" ]]; then
  [[ -f CMakeLists.txt ]] || { echo "make_figures.sh: $PWD is neither a checkout nor an installed" \
    "share/legipulate; set LEGIPULATE to the program" >&2; exit 2; }
  cmake -S . -B build-plots -DCMAKE_BUILD_TYPE=Release > /dev/null
  cmake --build build-plots -j"$JOBS" --target legipulate
  LEGIPULATE=build-plots/legipulate
fi

mkdir -p "$OUT/runs"
jobs_file=$(mktemp)
trap 'rm -f "$jobs_file"' EXIT
for s in $SCENARIOS; do
  rm -rf "${OUT:?}/runs/$s"
  for ((k = 0; k < TRIALS; ++k)); do
    echo "$s $k" >> "$jobs_file"
  done
done
echo "running $(wc -l < "$jobs_file") trials, $JOBS at a time"
export LEGIPULATE OUT
# shellcheck disable=SC2016
xargs -P "$JOBS" -L 1 sh -c '
  d="$OUT/runs/$0/$1"; mkdir -p "$d"
  if "$LEGIPULATE" run "scenarios/paper/$0.yaml" --trial "$1" --out "$d" --log "$d" \
       > "$d.log" 2>&1 || [ -s "$d/result.json" ]; then
    echo "  $0 trial $1: $(sed -n "s/.*\"outcome\": *\"\([a-z_]*\)\".*/\1/p" "$d/result.json")"
  else
    echo "  $0 trial $1 FAILED, see $d.log" >&2; exit 255
  fi' < "$jobs_file"

rm -rf "$OUT/batch"
"$LEGIPULATE" batch scenarios/paper --trials "$TABLE_TRIALS" --jobs "$JOBS" --out "$OUT/batch" ||
  echo "batch exited $? (a scenario missed its expectation); plotting the table anyway" >&2

# the gait: one walking trial with nothing in front, its walk.csv
rm -rf "$OUT/walk_run"
# (walked straight in one go: its looks every 0.4 m off)
sed 's/, around: true//' scenarios/walk/walk_nothing_carpet.yaml > "$OUT/walk_straight.yaml"
"$LEGIPULATE" run "$OUT/walk_straight.yaml" --out "$OUT/walk_run" --log "$OUT/walk_run" > /dev/null
"$PYTHON" tools/plot_results.py --runs "$OUT/runs" --results "$OUT/batch/results.json" \
  --walk "$OUT/walk_run" --out "$OUT"
