#!/usr/bin/env bash
# What a whole trial costs against its physics alone, in one run on this machine:
#   - the physics-only rate of the same world (bench/sim/sim_bench BM_TestbedStandingStep: the
#     standing robot, servos in the loop, no camera), as a real-time factor at the 1 ms step;
#   - the real-time factor of N whole trials of a scenario (`legipulate run`, one at a time;
#     sim_time_s / wall_time_s of each record, the median);
#   - their ratio (1: a trial costs only its physics; the rest of a trial is the gap), and the
#     same ratio against the trial's own physics: its steps' CPU time (result.json
#     cpu_ms.physics) as a real-time factor, the physics-only rate of exactly that world and
#     motion (a push makes contacts the standing robot does not have, so the standing rate is
#     the higher of the two);
#   - where the trials' CPU went, by stage (result.json cpu_ms, medians), and the largest
#     resident memory of a trial process.
# Usage: tools/bench_trial.sh [BUILD_DIR [SCENARIO [N]]]
#        (defaults: build, scenarios/paper/object2_carpet.yaml, 5). Run it on a quiet machine:
#        both rates are wall-clock rates.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$root/build}
scenario=${2:-$root/scenarios/paper/object2_carpet.yaml}
trials=${3:-5}
for f in "$build/legipulate" "$build/bench/sim/sim_bench"; do
  [[ -x $f ]] || { echo "bench_trial.sh: $f missing (build with benchmarks on)" >&2; exit 2; }
done
[[ -f $scenario ]] || { echo "bench_trial.sh: $scenario: no such file" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$build/bench/sim/sim_bench" --benchmark_filter='BM_TestbedStandingStep' \
  --benchmark_format=json > "$work/sim.json" 2> /dev/null
python3 - "$build/legipulate" "$scenario" "$trials" "$work" <<'PY'
import json, os, statistics, subprocess, sys

exe, scenario, trials, work = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
sim = json.load(open(os.path.join(work, "sim.json")))["benchmarks"][0]
physics_rtf = sim["steps_per_s"] * 0.001  # 1 ms steps

rtf, own, rss_kb, cpu = [], [], [], {}
for k in range(trials):
    out = os.path.join(work, str(k))
    p = subprocess.Popen([exe, "run", scenario, "--trial", str(k), "--out", out],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(p.pid, 0)
    code = os.waitstatus_to_exitcode(status)
    if code not in (0, 1):
        sys.exit("bench_trial.sh: trial %d exited %d: %s" % (k, code, p.stderr.read().decode()))
    r = json.load(open(os.path.join(out, "result.json")))
    rtf.append(r["sim_time_s"] / r["wall_time_s"])
    own.append(r["sim_time_s"] / (r["cpu_ms"]["physics"] * 1e-3))
    rss_kb.append(usage.ru_maxrss)
    for stage, ms in r["cpu_ms"].items():
        cpu.setdefault(stage, []).append(ms)

trial_rtf = statistics.median(rtf)
total = statistics.median(cpu["total"])
print("scenario            %s, %d trials one at a time" % (os.path.basename(scenario), trials))
print("physics alone       %6.1fx real time (%.0f steps/s, sim_bench)" %
      (physics_rtf, sim["steps_per_s"]))
print("whole trial         %6.1fx real time (median; %s)" %
      (trial_rtf, ", ".join("%.1f" % x for x in rtf)))
own_rtf = statistics.median(own)
print("ratio               %6.2f  (trial / physics alone)" % (trial_rtf / physics_rtf))
print("the trial's physics %6.1fx real time (median of sim_time_s / cpu_ms.physics)" % own_rtf)
print("ratio               %6.2f  (trial / its own physics, median of the trials; target >= 0.8)" %
      statistics.median([a / b for a, b in zip(rtf, own)]))
print("CPU by stage (median ms of a trial, share of its total):")
for stage in ("setup", "physics", "control", "camera_render", "camera_noise", "camera_other",
              "perception", "recording", "other"):
    ms = statistics.median(cpu.get(stage, [0.0]))
    print("  %-12s %8.1f ms  %5.1f %%" % (stage, ms, 100.0 * ms / total if total else 0.0))
print("  %-12s %8.1f ms" % ("total", total))
print("peak memory         %6.0f MiB resident (largest trial process)" % (max(rss_kb) / 1024.0))
PY
