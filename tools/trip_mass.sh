#!/usr/bin/env bash
# The trip mass: Object 2's box swept over mass on carpet, concrete and marble, and the rate at
# which the overload monitor aborts the push, with the logistic fit's x50 per surface.
#
#   tools/trip_mass.sh [build dir] [trials per variant] [sweep folder]
#   (defaults: build, 10, a temporary folder)
#
# Runs `legipulate sweep scenarios/paper/object2_carpet.yaml --vary objects.0.mass_kg=...
# --vary surface=carpet,concrete,marble` (with --resume, so an interrupted sweep goes on), then
# writes results/trip_mass.md (per surface the x50 and its interval, per variant the outcomes,
# the rate of overload_abort and the efforts) and results/trip_mass_sweep.json (the sweep's
# sweep.json), and draws results/figures/trip_mass.png with tools/plot_results.py.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$root/build}
trials=${2:-10}
out=${3:-$(mktemp -d)}
masses=0.2,0.39,0.6,0.8,1.0,1.2,1.45,1.7,2.0,2.5,3.0,3.5,4.0,5.0
cd "$root"
set +e
"$build/legipulate" sweep scenarios/paper/object2_carpet.yaml \
  --vary "objects.0.mass_kg=$masses" --vary surface=carpet,concrete,marble \
  --trials "$trials" --jobs 2 --out "$out" --resume
code=$?
set -e
# exit 1 is expected: the variants keep Object 2's expectation (cleared), which heavy boxes miss
if [[ $code -ge 2 ]]; then echo "trip_mass: sweep failed (exit $code)" >&2; exit "$code"; fi
# the monitor's protection, for obstacles the leg cannot move: heavier boxes, and the box fixed
# to the floor, on the three surfaces
set +e
"$build/legipulate" sweep scenarios/paper/object2_carpet.yaml \
  --vary objects.0.mass_kg=5,7.5,10 --vary surface=carpet,concrete,marble \
  --trials "$trials" --jobs 2 --out "$out/heavy" --resume
code_heavy=$?
"$build/legipulate" sweep scenarios/extra/fixed_obstacle.yaml --vary surface=carpet,concrete,marble \
  --trials "$trials" --jobs 2 --out "$out/fixed" --resume
code_fixed=$?
set -e
for c in $code_heavy $code_fixed; do
  if [[ $c -ge 2 ]]; then echo "trip_mass: protection sweep failed (exit $c)" >&2; exit "$c"; fi
done
cp "$out/sweep.json" results/trip_mass_sweep.json
/usr/bin/python3 tools/plot_results.py --sweep "$out/sweep.json" --out results/figures
/usr/bin/python3 - "$out" "$masses" "$trials" > results/trip_mass.md <<'PY'
import json, sys
out, masses, trials = sys.argv[1], sys.argv[2], sys.argv[3]
sweep = json.load(open(out + "/sweep.json"))
results = json.load(open(out + "/results.json"))
records = {}
for t in results["trials"]:
    records.setdefault(t["scenario"], []).append(t)

def leg_peak(t):
    leg = t.get("leg") or ""
    legs = ("AL", "AR") if leg == "both" else (leg,)
    return max([v for k, v in t.get("peak_abs_effort", {}).items() if k[:2] in legs] or [0.0])

def fmt_interval(ci):
    if not ci:
        return "-"
    return "[%s, %s]" % tuple("unbounded" if v is None else "%.2f" % v for v in ci)

print("# Trip mass: Object 2's box over mass, per surface\n")
print("Made by `tools/trip_mass.sh build %s` (the sweep: `legipulate sweep "
      "scenarios/paper/object2_carpet.yaml --vary objects.0.mass_kg=%s "
      "--vary surface=carpet,concrete,marble --trials %s --jobs 2`), seed 1 + trial, "
      "so every variant's trial k has the same randomised pose and friction.\n" % (trials, masses, trials))
print("Effort: the servo's current in mA (threshold 3200, protective shutdown at 3500 held "
      "for 30 ms). x50: the mass at which the fitted rate of `overload_abort` is one half "
      "(Firth logistic fit; its 95 % interval, widened to the neighbouring masses where the "
      "rate jumps from 0 to 1).\n")
print("| surface | x50 (kg) | 95 % interval (kg) | rate jumps between (kg) |")
print("|---|---|---|---|")
for f in sweep["fits"]:
    surface = f["given"].get("surface", "")
    x50 = "-" if f["x50"] is None else "%.2f" % f["x50"]
    bracket = "-" if not f.get("x50_bracket") else "%.2f-%.2f" % tuple(f["x50_bracket"])
    note = "" if f["x50"] is not None else " (%s)" % f.get("reason", "")
    print("| %s | %s%s | %s | %s |" % (surface, x50, note, fmt_interval(f.get("x50_ci95")), bracket))
print("\nThe paper: Object 2 (0.39 kg) pushed aside on every surface, Object 3 (1.45 kg, the same "
      "box) tripping the monitor on carpet; so the paper's carpet x50 lies between 0.39 and 1.45 kg.\n")
print("| surface | mass (kg) | outcomes | overload_abort rate [Wilson 95 %] | "
      "manipulating-leg peak | largest peak of any servo | shutdowns |")
print("|---|---|---|---|---|---|---|")
rows = []
for v in sweep["variants"]:
    recs = records.get(v["name"], [])
    peaks = [leg_peak(t) for t in recs]
    anyp = [max(t.get("peak_abs_effort", {}).values() or [0.0]) for t in recs]
    shut = sum(1 for t in recs if t.get("shutdown"))
    oc = ", ".join("%d %s" % (n, k) for k, n in sorted(v["outcomes"].items()))
    lo, hi = v["overload_abort_wilson95"]
    rows.append((v["values"]["surface"], float(v["values"]["objects.0.mass_kg"]),
                 "| %s | %s | %s | %.2f [%.2f, %.2f] | %.0f-%.0f | %.0f | %d |" % (
                     v["values"]["surface"], v["values"]["objects.0.mass_kg"], oc,
                     v["overload_abort_rate"] or 0.0, lo, hi,
                     min(peaks or [0]), max(peaks or [0]), max(anyp or [0]), shut)))
for _, _, line in sorted(rows):
    print(line)
allpeak = max([max(t.get("peak_abs_effort", {}).values() or [0.0]) for t in results["trials"]] or [0])
shutdowns = sum(1 for t in results["trials"] if t.get("shutdown"))
print("\nOver all %d trials: the largest effort any servo reached is %.0f; %d protective "
      "shutdowns." % (len(results["trials"]), allpeak, shutdowns))

print("\n## Obstacles the leg cannot move\n")
print("The same box at 5, 7.5 and 10 kg (`legipulate sweep scenarios/paper/object2_carpet.yaml "
      "--vary objects.0.mass_kg=5,7.5,10 --vary surface=carpet,concrete,marble`) and fixed to "
      "the floor (`legipulate sweep scenarios/extra/fixed_obstacle.yaml --vary "
      "surface=carpet,concrete,marble`), %s trials each. The monitor must abort every push, "
      "with the leg back at stance and no servo, supporting legs included, near its "
      "shutdown.\n" % trials)
print("| obstacle | surface | outcomes | leg at stance | overload joint (reading) | "
      "manipulating-leg peak | largest peak of any servo | shutdowns |")
print("|---|---|---|---|---|---|---|---|")
every = []
for sub, label in (("heavy", None), ("fixed", "fixed")):
    res = json.load(open(out + "/" + sub + "/results.json"))
    sw = json.load(open(out + "/" + sub + "/sweep.json"))
    recs = {}
    for t in res["trials"]:
        recs.setdefault(t["scenario"], []).append(t)
        every.append(t)
    for v in sw["variants"]:
        rs = recs.get(v["name"], [])
        what = label or "%s kg" % v["values"]["objects.0.mass_kg"]
        oc = ", ".join("%d %s" % (n, k) for k, n in sorted(v["outcomes"].items()))
        joints = sorted({(t.get("overload") or {}).get("joint", "-") for t in rs})
        readings = [abs((t.get("overload") or {}).get("effort", 0)) for t in rs if t.get("overload")]
        peaks = [leg_peak(t) for t in rs]
        anyp = [max(t.get("peak_abs_effort", {}).values() or [0.0]) for t in rs]
        print("| %s | %s | %s | %d of %d | %s (%.0f-%.0f) | %.0f-%.0f | %.0f | %d |" % (
            what, v["values"]["surface"], oc, sum(1 for t in rs if t.get("leg_at_stance")),
            len(rs), ", ".join(joints), min(readings or [0]), max(readings or [0]),
            min(peaks or [0]), max(peaks or [0]), max(anyp or [0]),
            sum(1 for t in rs if t.get("shutdown"))))
print("\nOver these %d trials: the largest effort any servo reached is %.0f; %d protective "
      "shutdowns; %d ended overload_abort with the leg at stance." % (
          len(every), max([max(t.get("peak_abs_effort", {}).values() or [0.0]) for t in every] or [0]),
          sum(1 for t in every if t.get("shutdown")),
          sum(1 for t in every if t.get("outcome") == "overload_abort" and t.get("leg_at_stance"))))
PY
echo "trip_mass: wrote results/trip_mass.md, results/trip_mass_sweep.json, results/figures/trip_mass*.png"
