#!/usr/bin/env bash
# Physics steps per second of the standing robot: the testbed's stepping loop (servos included,
# no rendering) against mujoco-testspeed on the same world model, in the same run.
# Usage: tools/bench_sim.sh [build dir]   (target: ratio >= 0.8)
set -euo pipefail
build=${1:-build}
json=$("$build/bench/sim/sim_bench" --benchmark_format=json 2>/dev/null)
python3 - "$json" <<'PY'
import json, sys
runs = {b["name"]: b for b in json.loads(sys.argv[1])["benchmarks"]}
ours = runs["BM_TestbedStandingStep/min_time:2.000"]
ref = runs["BM_MujocoTestspeed/min_time:2.000"]
ratio = ours["steps_per_s"] / ref["steps_per_s"]
print("testbed loop      %8.0f steps/s  (%.1f contacts/step)" % (ours["steps_per_s"], ours["contacts_per_step"]))
print("mujoco-testspeed  %8.0f steps/s  (%.1f contacts/step)" % (ref["steps_per_s"], ref["contacts_per_step"]))
print("ratio             %8.2f  (target >= 0.8) %s" % (ratio, "PASS" if ratio >= 0.8 else "BELOW TARGET"))
PY
