#!/usr/bin/env bash
# Whether a cheaper physics setting (or another build) moves the results: the paper, extra and
# fault scenarios run with two settings on the same seeds, compared trial by trial.
#
#   tools/compare_physics.sh [--trials N] [--jobs J] [--out DIR] [--binary EXE] A B
#
# A and B are each either
#   - a legipulate binary (a path), run with this checkout's models/ and scenarios, or
#   - `option:ATTR=VALUE[,ATTR=VALUE...]`: EXE (default build/legipulate) with those attributes
#     of the robot model's <option> changed (models/weaver/weaver.xml, in a scratch copy of
#     models/ that LEGI_ROOT points at), for example `option:noslip_iterations=0,tolerance=1e-6`;
#     `option:` alone is the model as it is.
# It runs `batch` on scenarios/{paper,extra,faults} with N trials each (default 20) and J jobs
# (default 2) for A, then for B, each into a folder of DIR (default: a new folder under /tmp)
# named after the binary's hash, the models' and scenarios' hash, the setting and N (copies of
# all four are what runs); a setting already run there is not run again,
# so that several candidates B can be compared with one A. It prints, per scenario: the outcomes
# of A and B, the trials whose outcome differs, the mean over trials of the manipulating leg's
# peak effort (the largest peak_abs_effort of its five joints)
# and its relative change, the largest such change of one trial, the same mean for the supporting
# legs (the largest peak_abs_effort of the other legs' joints: feet creeping under load shows
# there), the torso's mean drift (torso_drift_m), and the physics' CPU time (cpu_ms.physics).
# A setting is kept when every scenario has the same outcome counts and no scenario's mean peak,
# of the manipulating leg or of the supporting legs, moves by 3 % or more: then it exits 0, else
# 1 (2: bad arguments or a failed run). A trial that ends in an error counts as its outcome.
# Over 20 trials of 24 scenarios, about 15 minutes a setting with 2 cores.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
trials=20
jobs=2
out=""
binary=$root/build/legipulate
usage() { sed -n '2,26p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2; exit 2; }
while [[ $# -gt 0 ]]; do
  case $1 in
    --trials|--jobs|--out|--binary)
      [[ $# -ge 2 ]] || { echo "compare_physics.sh: $1 needs a value" >&2; exit 2; } ;;&
    --trials) trials=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --binary) binary=$2; shift 2 ;;
    -h|--help) usage ;;
    -*) echo "compare_physics.sh: unknown option $1" >&2; exit 2 ;;
    *) break ;;
  esac
done
[[ $# -eq 2 ]] || usage
[[ $trials =~ ^[1-9][0-9]*$ ]] || { echo "compare_physics.sh: --trials: not a count: $trials" >&2; exit 2; }
[[ $jobs =~ ^[1-9][0-9]*$ ]] || { echo "compare_physics.sh: --jobs: not a count: $jobs" >&2; exit 2; }
if [[ -z $out ]]; then out=$(mktemp -d /tmp/legi_physics.XXXXXX); fi
mkdir -p "$out"

# what the runs read besides the binary: the models and the scenarios, by content
sets=(scenarios/paper scenarios/extra scenarios/faults)
inputs=$(cd "$root" && find models "${sets[@]}" -type f -print0 | sort -z | xargs -0 sha256sum |
         sha256sum | cut -c1-8)

# the batch of one setting, unless DIR holds it already (the same binary, setting, trial count,
# models and scenarios); prints the folder of its results
run_setting() {
  local setting=$1 bin root_dir=$root opt=""
  if [[ $setting == option:* ]]; then
    bin=$binary
    opt=${setting#option:}
  else
    bin=$setting
  fi
  [[ -x $bin ]] || { echo "compare_physics.sh: $bin: not an executable (build first)" >&2; return 2; }
  local hash name dir
  hash=$(sha256sum "$bin" | cut -c1-12)
  name=$(printf '%s' "${opt:-model}" | tr -c 'A-Za-z0-9_.=-' '_')
  dir=$out/$hash-$inputs-$name-$trials
  if [[ -f $dir/results.json ]]; then
    echo "compare_physics.sh: $setting: reusing $dir" >&2
    echo "$dir"
    return 0
  fi
  rm -rf "$dir" "$dir.root"
  mkdir -p "$dir.root"
  # copies: a rebuild or an edit of models/ or scenarios/ meanwhile must not change the run
  cp "$bin" "$dir.root/legipulate"
  cp -r "$root/models" "$dir.root/models"
  mkdir -p "$dir.root/scenarios"
  local set
  for set in "${sets[@]}"; do cp -r "$root/$set" "$dir.root/scenarios/"; done
  root_dir=$dir.root
  if [[ $setting == option:* ]]; then
    /usr/bin/python3 - "$dir.root/models/weaver/weaver.xml" "$opt" <<'PY' || return 2
import re, sys
path, attrs = sys.argv[1], sys.argv[2]
xml = open(path).read()
m = re.search(r"<option\b[^>]*/>", xml)
if not m:
    sys.exit("compare_physics.sh: %s has no <option/>" % path)
opt = m.group(0)
for pair in filter(None, attrs.split(",")):
    key, _, value = pair.partition("=")
    if not re.fullmatch(r"[a-z_]+", key) or not value:
        sys.exit("compare_physics.sh: option: expected ATTR=VALUE, got %r" % pair)
    if re.search(r'\b%s="[^"]*"' % key, opt):
        opt = re.sub(r'\b%s="[^"]*"' % key, '%s="%s"' % (key, value), opt)
    else:
        opt = opt.replace("/>", ' %s="%s"/>' % (key, value))
open(path, "w").write(xml[:m.start()] + opt + xml[m.end():])
print("compare_physics.sh: the model's " + opt, file=sys.stderr)
PY
  fi
  local scenarios=()
  for set in "${sets[@]}"; do scenarios+=("$dir.root/$set"/*.yaml); done
  echo "compare_physics.sh: $setting: ${#scenarios[@]} scenarios x $trials trials into $dir" >&2
  # a scenario missing its expectation makes the batch exit 1: that is a result too
  local rc=0
  LEGI_ROOT=$root_dir "$dir.root/legipulate" batch "${scenarios[@]}" --trials "$trials" \
    --jobs "$jobs" --out "$dir" > "$dir.log" 2>&1 || rc=$?
  if [[ $rc -gt 1 ]]; then
    echo "compare_physics.sh: the batch of $setting failed (exit $rc), see $dir.log" >&2
    return 2
  fi
  echo "$dir"
}

dir_a=$(run_setting "$1") || exit 2
dir_b=$(run_setting "$2") || exit 2

/usr/bin/python3 - "$dir_a" "$dir_b" "$1" "$2" <<'PY'
import json, os, statistics, sys

dir_a, dir_b, name_a, name_b = sys.argv[1:5]


def die(why):
    print("compare_physics.sh: " + why, file=sys.stderr)
    sys.exit(2)


runs = [json.load(open(os.path.join(d, "results.json"))) for d in (dir_a, dir_b)]
LEGS = ("AL", "AR", "BL", "BR", "CL", "CR")


def legs_of(record):
    leg = record.get("leg") or ""
    return ["AL", "AR"] if leg == "both" else ([leg] if leg else [])


def peak(record, legs):
    # a trial that ended in an error has no efforts
    values = [v for joint, v in record.get("peak_abs_effort", {}).items() if joint[:2] in legs]
    return max(values) if values else None


by = [{(r["scenario"], r["trial"]): r for r in run["trials"]} for run in runs]
names = [s["name"] for s in runs[0]["scenarios"]]
if names != [s["name"] for s in runs[1]["scenarios"]]:
    die("A and B ran different scenarios")
same_outcomes, worst_mean, worst_trial, worst_stance = True, 0.0, 0.0, 0.0
phys = [[], []]


def change(a, b):
    return abs(b - a) / a if a else 0.0


print("A: %s\nB: %s\n" % (name_a, name_b))
print("%-20s %-28s %-28s %4s %6s %6s %6s %6s %6s %6s %6s %5s %5s" % (
    "scenario", "outcomes A", "outcomes B", "diff", "peak A", "peak B", "mean%", "max%",
    "supp A", "supp B", "supp%", "drA", "drB"))
for name in names:
    keys = sorted(k for k in by[0] if k[0] == name)
    count = [{}, {}]
    differ, rel, pa, pb, sa, sb, da, db = 0, [], [], [], [], [], [], []
    for k in keys:
        ra, rb = by[0][k], by[1].get(k)
        if rb is None:
            die("%s trial %d missing in B" % k)
        for i, r in enumerate((ra, rb)):
            count[i][r["outcome"]] = count[i].get(r["outcome"], 0) + 1
            if "cpu_ms" in r:
                phys[i].append(r["cpu_ms"]["physics"])
        differ += ra["outcome"] != rb["outcome"]
        legs = legs_of(ra)
        if "error" in (ra["outcome"], rb["outcome"]):
            continue  # counted above; no efforts to compare
        if legs and legs == legs_of(rb):
            a, b = peak(ra, legs), peak(rb, legs)
            pa.append(a)
            pb.append(b)
            rel.append(change(a, b))
        sa.append(peak(ra, [l for l in LEGS if l not in legs_of(ra)]))
        sb.append(peak(rb, [l for l in LEGS if l not in legs_of(rb)]))
        da.append(1e3 * ra["torso_drift_m"])
        db.append(1e3 * rb["torso_drift_m"])
    fmt = lambda c: " ".join("%s:%d" % kv for kv in sorted(c.items()))
    same = count[0] == count[1]
    same_outcomes &= same
    mean = lambda v: statistics.mean(v) if v else 0.0
    mean_d = change(mean(pa), mean(pb))
    stance_d = change(mean(sa), mean(sb))
    worst_mean = max(worst_mean, mean_d)
    worst_stance = max(worst_stance, stance_d)
    worst_trial = max([worst_trial] + rel)
    print("%-20s %-28s %-28s %4d %6.0f %6.0f %6.2f %6.2f %6.0f %6.0f %6.2f %5.1f %5.1f%s" % (
        name, fmt(count[0]), fmt(count[1]), differ, mean(pa), mean(pb), 100 * mean_d,
        100 * max(rel, default=0.0), mean(sa), mean(sb), 100 * stance_d, mean(da), mean(db),
        "" if same else "  <- outcomes differ"))
if not phys[0] or not phys[1]:
    die("no trial of A or of B ran to its end")
speed = statistics.median(phys[0]) / statistics.median(phys[1])
print("\n(peaks: means over the trials, mA; mean% and supp%: their change; max%: the largest change "
      "of one trial's manipulating-leg peak; drA, drB: mean torso drift, mm)")
print("physics CPU of a trial, median: A %.0f ms, B %.0f ms (B %.2fx as fast)" % (
    statistics.median(phys[0]), statistics.median(phys[1]), speed))
print("same outcome counts in every scenario: %s" % ("yes" if same_outcomes else "no"))
print("largest change of a scenario's mean peak: manipulating leg %.2f %%, supporting legs "
      "%.2f %% (limit 3 %%); of one trial's manipulating-leg peak: %.2f %%" % (
          100 * worst_mean, 100 * worst_stance, 100 * worst_trial))
kept = same_outcomes and worst_mean < 0.03 and worst_stance < 0.03
print("verdict: %s" % ("B keeps the results" if kept else "B moves the results"))
sys.exit(0 if kept else 1)
PY
