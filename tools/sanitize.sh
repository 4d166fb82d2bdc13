#!/usr/bin/env bash
# Builds the project with AddressSanitizer and UndefinedBehaviorSanitizer (-DLEGI_SANITIZE,
# RelWithDebInfo, no benchmarks) and runs the test suite under them; the tests get the
# sanitizers' options and the third-party suppressions of tools/sanitizers/ from CTest
# (tests/CMakeLists.txt). Any report fails its test. Prints the time of each step.
# The tests labelled "long" (two CLI batch tests of a dozen whole trials, over 10 min each under
# the sanitizers: tests/cli/CMakeLists.txt) and "slurm" (a real Slurm running three dozen trials;
# the batch code it drives is under the sanitizers in tests/batch) are left out unless --all is
# given. On the shared
# 2-core machine (load 4-6): a fresh build 24 min (no ccache), the tests 6-7 min.
# Usage: tools/sanitize.sh [--all] [BUILD_DIR [CTEST_ARGS...]]   (default build-asan/; JOBS=N
#        for -jN; CC/CXX pick the compiler, gcc by default; e.g. tools/sanitize.sh build-asan
#        -R scenario/)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
subset=(-LE "long|slurm")
if [[ ${1:-} == --all ]]; then
  subset=()
  shift
fi
build=${1:-$root/build-asan}
shift $(( $# > 0 ? 1 : 0 ))
jobs=${JOBS:-$(nproc)}

t0=$SECONDS
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DLEGI_SANITIZE=address,undefined -DLEGI_BUILD_BENCHMARKS=OFF
cmake --build "$build" -j"$jobs"
t1=$SECONDS
status=0
ctest --test-dir "$build" --output-on-failure -j"$jobs" ${subset[@]+"${subset[@]}"} "$@" ||
  status=$?
t2=$SECONDS
echo "sanitize.sh: build $(( t1 - t0 )) s, tests $(( t2 - t1 )) s, exit $status"
exit $status
