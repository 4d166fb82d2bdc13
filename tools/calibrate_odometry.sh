#!/usr/bin/env bash
# Calibration of the controller's odometry scale (models/weaver/controller.yaml,
# controller.odometry_scale): the body's travel per metre of leg odometry.
#
# Fit: the 1 m walks with nothing in front (scenarios/walk/walk_nothing_carpet, _concrete,
# _marble) walked straight in one go (walk.around off) with the scale at 1 (the encoders' figure
# as it is). Each trial gives
# the torso's travel along its start heading (walk.distance_m: the tape measure on the robot)
# and the odometry's (walk.odometry_m); the fitted scale is their least-squares ratio through the
# origin over all trials, printed to three decimals.
# Check: scenarios/courses/course_nothing (2 m in five parts, with looks between: walks it was
# not fitted to) run with the file's value, and its trials' goal errors printed.
#
# Usage: tools/calibrate_odometry.sh [--build DIR] [--trials N]   (defaults: build, 10)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$root/build
trials=10
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build) [[ $# -ge 2 ]] || { echo "calibrate_odometry: --build needs a folder" >&2; exit 2; }
             build=$2; shift 2 ;;
    --trials) [[ $# -ge 2 ]] || { echo "calibrate_odometry: --trials needs a number" >&2; exit 2; }
              trials=$2; shift 2 ;;
    *) echo "calibrate_odometry: '$1' is not an option (see the header of $0)" >&2; exit 2 ;;
  esac
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

run() {  # name, then legipulate's arguments
  local name=$1; shift
  set +e
  "$build/legipulate" "$@" --trials "$trials" --jobs 2 --out "$work/$name" > "$work/$name.log" 2>&1
  local code=$?
  set -e
  if [[ $code -ge 2 ]]; then
    cat "$work/$name.log" >&2
    echo "calibrate_odometry: $name failed (exit $code)" >&2
    exit "$code"
  fi
}
for s in carpet concrete marble; do
  run "fit_$s" sweep "$root/scenarios/walk/walk_nothing_$s.yaml" \
    --vary walk.around=false --vary model.controller.odometry_scale=1
done
run check batch "$root/scenarios/courses/course_nothing.yaml"

/usr/bin/python3 - "$work" "$root/models/weaver/controller.yaml" <<'PY'
import json, sys
work, config = sys.argv[1], sys.argv[2]
def walks(name):
    return [t["walk"] for t in json.load(open(f"{work}/{name}/results.json"))["trials"]
            if t.get("walk") and t["walk"]["odometry_m"] > 0.1]
sxy = sxx = 0.0
print("surface | trials | walked m / odometry m (min..max)")
print("---|---|---")
for s in ["carpet", "concrete", "marble"]:
    w = walks(f"fit_{s}")
    r = [x["distance_m"] / x["odometry_m"] for x in w]
    sxy += sum(x["distance_m"] * x["odometry_m"] for x in w)
    sxx += sum(x["odometry_m"] ** 2 for x in w)
    print(f"{s} | {len(w)} | {sum(r) / len(r):.4f} ({min(r):.4f}..{max(r):.4f})")
scale = sxy / sxx
print(f"calibrated: controller.odometry_scale = {scale:.3f} (least squares over every fit trial)")
in_file = [l.split(":")[1].split("#")[0].strip() for l in open(config)
           if l.strip().startswith("odometry_scale:")]
print(f"check with {config}'s {in_file[0] if in_file else '?'} on course_nothing "
      "(2 m in five parts), goal error m:")
w = walks("check")
e = sorted(x["goal_error_m"] for x in w)
print(f"  {len(w)} trials: {e[0]:.3f}..{e[-1]:.3f}, median {e[len(e) // 2]:.3f}, "
      f"within 0.05: {sum(x <= 0.05 for x in e)}/{len(e)}; walked/odometry "
      f"{sum(x['distance_m'] for x in w) / sum(x['odometry_m'] for x in w):.4f}")
PY
