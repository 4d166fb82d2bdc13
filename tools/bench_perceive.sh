#!/usr/bin/env bash
# One `legipulate perceive --cloud FILE.pcd` against the obvious PCL program for the same job
# (bench/perception/pcl_pipeline: pcl::io::loadPCDFile, PassThrough, VoxelGrid, SACSegmentation,
# EuclideanClusterExtraction, an octree's radius searches, getMinMax3D), in one run:
#   - both once, untimed (the file in the page cache), and their detections compared;
#   - RUNS runs of each, alternating, timed from process start to the JSON written (wall clock,
#     and the process's CPU time, user + system, which other programs on the machine do not
#     inflate): the medians, the fastest, and the ratio of the medians;
#   - RUNS runs of `perceive --cloud FILE --repeat 20`: the first frame's pipeline time against
#     the median of the 19 after it (the detector's buffers, the caches warm), wall and CPU,
#     medians over the runs, per stage and in all. The first frame's target is judged on CPU
#     time: on a shared machine a 3 ms frame's wall time mostly measures the other programs.
# Usage: tools/bench_perceive.sh [BUILD_DIR [FILE.pcd [POSE [WORKSPACE]]]]
#        (defaults: build, tests/data/real/milk_cartoon_all_small_clorox.pcd with its camera pose
#        "0 0 0.467 -0.35 34.9 0" and workspace "0.4 0.9 -0.45 0.45 -0.1 0.4"; for another file,
#        perceive's defaults unless POSE and WORKSPACE are given). RUNS=11 by default.
# Targets: perceive at least 3x faster end to end; its first frame within 2x of a warm one.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$root/build}
default_file=$root/tests/data/real/milk_cartoon_all_small_clorox.pcd
file=${2:-$default_file}
if [[ $file == "$default_file" ]]; then
  pose=${3:-"0 0 0.467 -0.35 34.9 0"}
  workspace=${4:-"0.4 0.9 -0.45 0.45 -0.1 0.4"}
else
  pose=${3:-}
  workspace=${4:-}
fi
runs=${RUNS:-11}
for f in "$build/legipulate" "$build/bench/perception/pcl_pipeline"; do
  [[ -x $f ]] || { echo "bench_perceive.sh: $f missing (build with benchmarks on)" >&2; exit 2; }
done
[[ -f $file ]] || { echo "bench_perceive.sh: $file: no such file" >&2; exit 2; }
/usr/bin/python3 - "$build" "$file" "$pose" "$workspace" "$runs" <<'PY'
import json, math, os, statistics, subprocess, sys, time

build, pcd, pose, workspace = sys.argv[1:5]
runs = int(sys.argv[5])
options = (["--camera-pose", pose] if pose else []) + (["--workspace", workspace] if workspace else [])
perceive = [os.path.join(build, "legipulate"), "perceive", "--cloud", pcd] + options
pcl = [os.path.join(build, "bench", "perception", "pcl_pipeline"), pcd] + options

def timed(cmd):
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    out = p.stdout.read()
    _, status, usage = os.wait4(p.pid, 0)
    wall = (time.perf_counter() - t0) * 1e3
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit("bench_perceive.sh: %s exited %d" % (cmd[0], os.waitstatus_to_exitcode(status)))
    return wall, (usage.ru_utime + usage.ru_stime) * 1e3, json.loads(out)

# once each, untimed; the same detection?
_, _, a = timed(perceive)
_, _, b = timed(pcl)
print("file                %s (%s)" % (os.path.basename(pcd), ", ".join(
    ["pose \"%s\"" % pose if pose else "Weaver's D435 pose",
     "workspace \"%s\"" % workspace if workspace else "the default workspace"])))
print("machine             %d cores, load average %.1f at start, %s" %
      (os.cpu_count(), os.getloadavg()[0], time.strftime("%Y-%m-%d %H:%M")))
if a["detected"] != b["detected"]:
    sys.exit("bench_perceive.sh: perceive %s, the PCL program %s" %
             ("detected" if a["detected"] else "detected nothing",
              "detected" if b["detected"] else "detected nothing"))
if a["detected"]:
    ca, cb = a["bbox"]["center_m"], b["bbox"]["center_m"]
    sa, sb = a["bbox"]["size_m"], b["bbox"]["size_m"]
    centre = math.dist(ca, cb)
    size = max(abs(x - y) for x, y in zip(sa, sb))
    lo, hi = b["aabb_m"]["min"], b["aabb_m"]["max"]
    print("same detection      box centre %.1f mm apart, sizes within %.1f mm, yaw %.2f vs %.2f deg"
          % (centre * 1e3, size * 1e3, a["bbox"]["yaw_deg"], b["bbox"]["yaw_deg"]))
    print("                    perceive: centre (%.3f, %.3f, %.3f) m, size %.3f x %.3f x %.3f m;"
          " PCL's getMinMax3D: (%.3f..%.3f, %.3f..%.3f, %.3f..%.3f) m" %
          (*ca, *sa, lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]))
    if centre > 0.01 or size > 0.02:
        sys.exit("bench_perceive.sh: the detections differ by more than a voxel")
else:
    print("same detection      neither detected anything (%s)" % a["failure"])

# alternating, timed
walls = {"perceive": [], "pcl": []}
cpus = {"perceive": [], "pcl": []}
inside = {"perceive": [], "pcl": [], "pcl_load": []}
for _ in range(runs):
    for name, cmd in (("perceive", perceive), ("pcl", pcl)):
        w, c, j = timed(cmd)
        walls[name].append(w)
        cpus[name].append(c)
        inside[name].append(j["total_ms"])
        if name == "pcl":
            inside["pcl_load"].append(j["load_ms"])
med = statistics.median
print("end to end, %d runs each, alternating (process start to JSON; median, fastest):" % runs)
print("  legipulate perceive  wall %6.1f ms (%6.1f)  cpu %6.1f ms  (pipeline %.1f ms)" %
      (med(walls["perceive"]), min(walls["perceive"]), med(cpus["perceive"]),
       med(inside["perceive"])))
print("  pcl_pipeline         wall %6.1f ms (%6.1f)  cpu %6.1f ms  (loadPCDFile %.1f ms, "
      "pipeline %.1f ms)" % (med(walls["pcl"]), min(walls["pcl"]), med(cpus["pcl"]),
                             med(inside["pcl_load"]), med(inside["pcl"])))
ratio = med(walls["pcl"]) / med(walls["perceive"])
print("  ratio                wall %6.1fx (fastest %.1fx)  cpu %6.1fx   (target >= 3x: %s)" %
      (ratio, min(walls["pcl"]) / min(walls["perceive"]), med(cpus["pcl"]) / med(cpus["perceive"]),
       "met" if ratio >= 3 else "NOT met"))

# first frame against warm ones
first, warm, first_cpu, warm_cpu, stages = [], [], [], [], {}
for _ in range(runs):
    _, _, j = timed(perceive + ["--repeat", "20"])
    first.append(j["total_ms"])
    warm.append(j["warm"]["total_ms"])
    first_cpu.append(j["total_cpu_ms"])
    warm_cpu.append(j["warm"]["total_cpu_ms"])
    for s, ms in j["stage_ms"].items():
        stages.setdefault(s, ([], []))
        stages[s][0].append(ms)
        stages[s][1].append(j["warm"]["stage_ms"][s])
print("first frame against the 19 after it (perceive --repeat 20, %d runs; medians, ms):" % runs)
print("  %-20s %8s %8s %6s" % ("stage", "first", "warm", "ratio"))
for s, (f, w) in stages.items():
    if med(w) >= 0.01:
        print("  %-20s %8.2f %8.2f %5.1fx" % (s, med(f), med(w), med(f) / med(w)))
r_wall, r_cpu = med(first) / med(warm), med(first_cpu) / med(warm_cpu)
print("  %-20s %8.2f %8.2f %5.1fx" % ("total (wall)", med(first), med(warm), r_wall))
print("  %-20s %8.2f %8.2f %5.1fx   (target <= 2x: %s)" %
      ("total (cpu)", med(first_cpu), med(warm_cpu), r_cpu, "met" if r_cpu <= 2 else "NOT met"))
PY
