#!/usr/bin/env bash
# Calibration against the paper's published outcomes of the one figure of the world that no
# source pins down and that decides Object 3: the object friction on carpet (ROBOT.md gives
# 0.6-0.8 for cardboard or plastic on carpet; the paper only orders marble < concrete < carpet;
# the calibration may search 0.6-1.0).
#
# The paper's outcomes it fits: Object 2 (0.39 kg) pushed aside on carpet, Object 3 (1.45 kg)
# tripping the overload monitor on carpet. For each friction on a grid it runs both paper
# scenarios with a copy of models/ whose carpet has that object friction (LEGI_ROOT), and prints
# per friction the rate of each scenario's expected outcome. The fitted value is the smallest
# friction at which both scenarios reach their expected outcome in at least 95 % of the trials;
# when none on the grid does, it says so and prints the largest Object 3 trip rate seen, and
# models/surfaces.yaml stays as it is. It never edits models/surfaces.yaml itself.
#
# Usage: tools/calibrate_carpet_friction.sh [build dir] [trials per point] [frictions...]
#        (defaults: build, 10, 0.6 0.7 0.8 0.9 1.0)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$root/build}
trials=${2:-10}
shift $(( $# > 2 ? 2 : $# )) || true
frictions=("$@")
(( ${#frictions[@]} )) || frictions=(0.6 0.7 0.8 0.9 1.0)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

for mu in "${frictions[@]}"; do
  tree="$work/root_$mu"
  mkdir -p "$tree"
  cp -r "$root/models" "$tree/models"
  /usr/bin/python3 - "$tree/models/surfaces.yaml" "$mu" <<'PY'
import re, sys
path, mu = sys.argv[1], sys.argv[2]
text = open(path).read()
# the object_friction line inside the carpet block only
new, n = re.subn(r"(\n  carpet:\n(?:    .*\n)*?    object_friction: )[0-9.]+", r"\g<1>" + mu, text)
if n != 1:
    sys.exit("calibrate: carpet's object_friction not found in " + path)
open(path, "w").write(new)
PY
  set +e
  LEGI_ROOT="$tree" "$build/legipulate" batch "$root/scenarios/paper/object2_carpet.yaml" \
    "$root/scenarios/paper/object3_carpet.yaml" --trials "$trials" --jobs 2 \
    --out "$work/out_$mu" > "$work/log_$mu.txt" 2>&1
  code=$?
  set -e
  if [[ $code -ge 2 ]]; then
    cat "$work/log_$mu.txt" >&2
    echo "calibrate: batch failed at friction $mu (exit $code)" >&2
    exit "$code"
  fi
done

/usr/bin/python3 - "$work" "${frictions[@]}" <<'PY'
import json, sys
work, frictions = sys.argv[1], sys.argv[2:]
print("carpet object friction | Object 2 cleared | Object 3 overload_abort | Object 3 peak (manipulating leg)")
print("---|---|---|---")
fitted, best = None, (-1.0, None)
for mu in frictions:
    res = json.load(open(f"{work}/out_{mu}/results.json"))
    rate = {s["name"]: s["successes"] / s["trials"] for s in res["scenarios"]}
    peaks = []
    for t in res["trials"]:
        if t.get("scenario") != "object3_carpet":
            continue
        leg = t.get("leg") or ""
        peaks.append(max([v for k, v in t.get("peak_abs_effort", {}).items() if k.startswith(leg + "_")] or [0]))
    o2, o3 = rate.get("object2_carpet", 0.0), rate.get("object3_carpet", 0.0)
    print(f"{mu} | {o2:.2f} | {o3:.2f} | {min(peaks):.0f}-{max(peaks):.0f}")
    if o3 > best[0]:
        best = (o3, mu)
    if fitted is None and o2 >= 0.95 and o3 >= 0.95:
        fitted = mu
if fitted is not None:
    print(f"calibrated carpet object friction: {fitted} (the smallest on the grid at which both paper outcomes hold)")
else:
    print(f"no carpet object friction in [{frictions[0]}, {frictions[-1]}] reproduces the paper: "
          f"Object 3 trips the monitor in at most {best[0]:.0%} of its trials (at {best[1]})")
PY
