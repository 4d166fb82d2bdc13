#!/usr/bin/env bash
# Calibration against the paper's published outcomes, of one figure of the model that no source
# pins down and that decides Object 3. Two candidates, one at a time (never both, never a
# per-scenario figure):
#   friction    the object friction on carpet (docs/robot.md gives 0.6-0.8 for cardboard or plastic
#               on carpet; the paper only orders marble < concrete < carpet): a grid over
#               0.6-1.0;
#   coxa_model  which Dynamixel drives the coxa and coxat joints (not public; docs/robot.md): the
#               MX-106 of every other joint, or the MX-64 (servo.models in servos.yaml).
#
# The paper's outcomes it fits: Object 2 (0.39 kg) pushed aside on carpet, Object 3 (1.45 kg)
# tripping the overload monitor on carpet. For each value it runs both paper scenarios with a
# copy of models/ that has that value (LEGI_ROOT) and prints per value the rate of each
# scenario's expected outcome. The fitted value is the first (in the order tried) at which both
# reach their expected outcome in at least 95 % of the trials; when none does, it says so and
# prints the largest Object 3 trip rate seen. It never edits models/ itself.
#
# Usage: tools/calibrate_against_paper.sh friction|coxa_model [build dir] [trials per value]
#        (defaults: build, 10)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
figure=${1:-}
build=${2:-$root/build}
trials=${3:-10}
case "$figure" in
  friction) values=(0.6 0.7 0.8 0.9 1.0) ;;
  coxa_model) values=(MX-106 MX-64) ;;
  *) echo "usage: tools/calibrate_against_paper.sh friction|coxa_model [build dir] [trials]" >&2
     exit 2 ;;
esac
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

for mu in "${values[@]}"; do
  tree="$work/root_$mu"
  mkdir -p "$tree"
  cp -r "$root/models" "$tree/models"
  /usr/bin/python3 - "$tree/models" "$figure" "$mu" <<'PY'
import re, sys
models, figure, value = sys.argv[1], sys.argv[2], sys.argv[3]
if figure == "friction":
    path = models + "/surfaces.yaml"
    text = open(path).read()
    # the object_friction line inside the carpet block only
    new, n = re.subn(r"(\n  carpet:\n(?:    .*\n)*?    object_friction: )[0-9.]+",
                     r"\g<1>" + value, text)
else:
    path = models + "/weaver/servos.yaml"
    text = open(path).read()
    new, n = re.subn(r"\n  joint_models: .*\n", "\n  joint_models: {coxa: %s, coxat: %s}\n"
                     % (value, value), text)
if n != 1:
    sys.exit("calibrate: the %s line not found in %s" % (figure, path))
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
    echo "calibrate: batch failed at $figure $mu (exit $code)" >&2
    exit "$code"
  fi
done

/usr/bin/python3 - "$work" "$figure" "${values[@]}" <<'PY'
import json, sys
work, figure, frictions = sys.argv[1], sys.argv[2], sys.argv[3:]
name = {"friction": "carpet object friction", "coxa_model": "coxa and coxat servo"}[figure]
print(name + " | Object 2 cleared | Object 3 overload_abort | Object 3 peak (manipulating leg)")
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
    print(f"calibrated {name}: {fitted} (the first value tried at which both paper outcomes hold)")
else:
    where = f" (at {best[1]})" if best[0] > 0 else ""
    print(f"no {name} of {', '.join(frictions)} reproduces the paper: "
          f"Object 3 trips the monitor in at most {best[0]:.0%} of its trials{where}")
PY
