#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, clang with ASan and UBSan, -DLEGI_FUZZ=ON) into
# build-fuzz/ and runs each for SECONDS (default 600) on its committed corpus
# (tests/fuzz/corpus/<target>/), one after the other at nice 19. New inputs go to a scratch
# corpus out/fuzz/<target>/, crashes to out/fuzz/<target>-crash-* (-oom-, -timeout-) and the
# log to out/fuzz/<target>.log. With --merge the scratch inputs that add coverage are then
# merged into the committed corpus (-merge=1). See tests/fuzz/README.md.
# Usage: tools/fuzz.sh [SECONDS] [--merge] [TARGET...]   (TARGET: scenario, pcd; default both)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
seconds=600 merge=0 targets=()
for a in "$@"; do
  case "$a" in
    --merge) merge=1 ;;
    scenario|pcd) targets+=("$a") ;;
    ''|*[!0-9]*) echo "fuzz.sh: unknown argument $a" >&2; exit 2 ;;
    *) seconds=$a ;;
  esac
done
(( ${#targets[@]} )) || targets=(scenario pcd)
build=$root/build-fuzz out=$root/out/fuzz

CC=clang CXX=clang++ cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" -DLEGI_FUZZ=ON -DLEGI_SANITIZE=address,undefined -DLEGI_BUILD_TESTS=OFF \
  -DLEGI_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build" -j"${JOBS:-2}" --target "${targets[@]/%/_fuzz}"

status=0
for t in "${targets[@]}"; do
  corpus=$root/tests/fuzz/corpus/$t
  mkdir -p "$out/$t"
  echo "fuzz.sh: $t for $seconds s (log: $out/$t.log)"
  nice -n 19 "$build/fuzz/${t}_fuzz" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 \
    -print_final_stats=1 -artifact_prefix="$out/$t-" "$out/$t" "$corpus" >"$out/$t.log" 2>&1 ||
    { status=1; echo "fuzz.sh: $t found a crash:"; ls "$out/$t"-* 2>/dev/null; }
  grep -E '^stat::|^Done' "$out/$t.log" || true
  if (( merge )); then
    "$build/fuzz/${t}_fuzz" -merge=1 "$corpus" "$out/$t" 2>&1 | grep -E 'MERGE-OUTER: [0-9]+ new files'
  fi
done
exit $status
