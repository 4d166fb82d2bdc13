#!/usr/bin/env bash
# One sweep run twice on this machine, to compare: locally (`sweep --jobs J`) and as a K-task
# job array (`slurm sweep ... --tasks K --cpus-per-task 1 --submit`) on a single-node Slurm
# started for the purpose (tests/slurm/slurm_cluster.sh, in a scratch folder, stopped after).
# Prints both wall times (the array's from submission to the end of its merge job), whether the
# merged results.json and sweep.json equal the local ones (wall times aside), and
# `legipulate status` of the array's folder half-way through.
# Usage: tools/slurm_sweep.sh [BUILD [OUT [TASKS]]]   (as root; slurm-wlm and munge installed:
#        tools/setup.sh). The sweep: object3_carpet's mass 0.5..3.0 kg by 0.25 on three surfaces,
#        7 trials each (231 trials). OUT (default /tmp/legi_slurm_sweep) keeps both folders;
#        tools/slurm_sweep.sh --compare OUT compares them again.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# the two folders' results.json and sweep.json, the same but for wall times, CPU times and the
# folder each variant's file is in
compare() {
  /usr/bin/python3 - "$1" <<'PY'
import json, sys
out = sys.argv[1]
def load(kind, name):
    text = open(f"{out}/{kind}/{name}").read().replace(f"{out}/{kind}/", "DIR/")
    j = json.loads(text)
    for k in ("wall_time_s", "trial_wall_time_s", "trials_resumed", "trials_run"):
        j.pop(k, None)
    for t in j.get("trials", []):
        for k in ("wall_time_s", "perception_hz", "cpu_ms"):
            t.pop(k, None)
    return j
local, array = load("local", "results.json"), load("array", "results.json")
print(f"trials: {len(local['trials'])} (local) {len(array['trials'])} (array)")
print("results.json the same (wall and CPU times aside):", local == array)
print("sweep.json the same:", load("local", "sweep.json") == load("array", "sweep.json"))
sys.exit(0 if local == array else 1)
PY
}
if [[ ${1:-} == --compare ]]; then compare "${2:?usage: tools/slurm_sweep.sh --compare OUT}"; exit; fi
build=${1:-$root/build}
out=${2:-/tmp/legi_slurm_sweep}
tasks=${3:-4}
bin=$build/legipulate
jobs=$(nproc)
# shellcheck source=tests/slurm/slurm_cluster.sh
source "$root/tests/slurm/slurm_cluster.sh"
if reason=$(slurm_cluster_skip_reason); then echo "slurm_sweep.sh: $reason" >&2; exit 2; fi
rm -rf "$out"
mkdir -p "$out"
trap slurm_cluster_stop EXIT
slurm_cluster_start "$out/cluster"
sweep=("$root/scenarios/paper/object3_carpet.yaml" --vary objects.0.mass_kg=0.5:3.0:0.25
       --vary surface=carpet,concrete,marble --trials 7)
now() { date +%s.%N; }

t0=$(now)
"$bin" sweep "${sweep[@]}" --jobs "$jobs" --out "$out/local" >"$out/local.log" 2>&1 || [ $? -le 1 ]
t1=$(now)

t2=$(now)
submitted=$("$bin" slurm sweep "${sweep[@]}" --tasks "$tasks" --cpus-per-task 1 \
            --out "$out/array" --submit)
array_id=$(sed -n 's/^submitted array job \([0-9]*\) .*/\1/p' <<<"$submitted")
merge_id=$(sed -n 's/.* and merge job \([0-9]*\) .*/\1/p' <<<"$submitted")
while :; do
  # the manifest appears when the first task starts
  if [ -f "$out/array/batch.json" ]; then
    done_now=$("$bin" status "$out/array" --json |
               /usr/bin/python3 -c 'import json,sys; j=json.load(sys.stdin); print(j["done"], j["trials"])')
    read -r d n <<<"$done_now"
    if [ "$d" -ge $(( n / 2 )) ]; then "$bin" status "$out/array" >"$out/status_half_way.txt"; break; fi
  fi
  sleep 2
done
slurm_wait_job "$array_id" 3600 >/dev/null
slurm_wait_job "$merge_id" 600 >/dev/null || true
t3=$(now)

same=0
compare "$out" || same=$?
echo "local sweep --jobs $jobs: $(awk "BEGIN {printf \"%.0f\", $t1 - $t0}") s wall"
echo "$tasks-task array, 1 CPU a task, single node of $jobs CPUs: $(awk "BEGIN {printf \"%.0f\", $t3 - $t2}") s wall from submission to the merge's end ($(awk "BEGIN {printf \"%.2f\", ($t3 - $t2) / ($t1 - $t0)}")x the local)"
echo "status half-way through:"
cat "$out/status_half_way.txt"
exit "$same"
