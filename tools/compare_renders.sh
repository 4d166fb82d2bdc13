#!/usr/bin/env bash
# Records what the offscreen renderer makes with one build, or compares two such recordings
# exactly: a change to the render path that is meant to leave the pixels alone must give the
# same bytes. Per paper scenario: the first depth frame's cloud (`perceive --save-cloud`, binary
# PCD, with the D435 noise) and the noiseless depth and colour pictures (sensor_depth_snapshot);
# per video scenario: a trial's decoded frames (ffmpeg's framemd5) and its result.json.
#
#   tools/compare_renders.sh record DIR [BINARY [SNAPSHOT]]
#       BINARY default build/legipulate, SNAPSHOT default build/bench/sensor/sensor_depth_snapshot;
#       copy both elsewhere first if you are about to rebuild them. VIDEOS: the scenarios
#       filmed (default extra/nothing, and paper/object2_carpet for the overlay: the box, the
#       path, the key points). About 70 s with 2 cores.
#   tools/compare_renders.sh compare DIR_A DIR_B
#       names every file that differs (result.json: its fields, the clock's aside); exits 0 when
#       all are the same, 1 otherwise.
#
# Same machine and GL driver for both recordings: pixels can differ by a bit across back ends.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

usage() {
  sed -n '2,17p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2
  exit 2
}

case ${1:-} in
  record)
    [[ $# -ge 2 ]] || usage
    out=$2
    bin=${3:-$root/build/legipulate}
    snap=${4:-$root/build/bench/sensor/sensor_depth_snapshot}
    for b in "$bin" "$snap"; do
      [[ -x $b ]] || { echo "compare_renders.sh: $b: not an executable" >&2; exit 2; }
    done
    [[ ! -e $out ]] || { echo "compare_renders.sh: $out exists; give a new folder" >&2; exit 2; }
    mkdir -p "$out/cloud" "$out/snapshot" "$out/video"
    for s in "$root"/scenarios/paper/*.yaml; do
      name=$(basename "$s" .yaml)
      "$bin" perceive --scenario "$s" --save-cloud "$out/cloud/$name" \
        --out "$out/cloud/$name/perceive.json" > "$out/cloud/$name.txt" 2>&1
      "$snap" "$s" "$out/snapshot/$name.depth.png" --rgb "$out/snapshot/$name.rgb.png" \
        > "$out/snapshot/$name.txt" 2>&1
    done
    for s in ${VIDEOS:-$root/scenarios/extra/nothing.yaml $root/scenarios/paper/object2_carpet.yaml}; do
      name=$(basename "$s" .yaml)
      # a trial that misses its expectation exits 1; that is a record too
      status=0
      "$bin" run "$s" --trial 0 --out "$out/video/$name" --video "$out/video/$name.mp4" \
        > "$out/video/$name.txt" 2>&1 || status=$?
      [[ $status -le 1 ]] || { echo "compare_renders.sh: run $name exited $status" >&2; exit 1; }
      ffmpeg -v error -i "$out/video/$name.mp4" -f framemd5 - > "$out/video/$name.framemd5"
    done
    echo "recorded into $out"
    ;;
  compare)
    [[ $# -eq 3 ]] || usage
    python3 - "$2" "$3" <<'EOF'
import json, pathlib, sys

a, b = map(pathlib.Path, sys.argv[1:3])
# the clock's fields, the video's costs among them
WALL = {"wall_time_s", "perception_hz", "cpu_ms", "encoder_cpu_s", "render_cpu_ms", "render_wall_ms",
        "waiting_for_encoder_ms"}

def diff(x, y, path=""):
    if isinstance(x, dict) and isinstance(y, dict):
        for k in sorted(set(x) | set(y)):
            if k in WALL:
                continue
            if k not in x or k not in y:
                yield f"{path}{k}: only in {'B' if k not in x else 'A'}"
            else:
                yield from diff(x[k], y[k], f"{path}{k}.")
    elif x != y:
        yield f"{path.rstrip('.')}: {json.dumps(x)} vs {json.dumps(y)}"

files = sorted(p for pattern in ("cloud/*/input.pcd", "snapshot/*.png", "video/*.framemd5",
                                 "video/*/result.json") for p in a.glob(pattern))
bad = 0
for p in files:
    q = b / p.relative_to(a)
    if not q.exists():
        print(f"{p.relative_to(a)}: only in A")
        bad += 1
    elif p.name == "result.json":
        d = list(diff(json.loads(p.read_text()), json.loads(q.read_text())))
        for line in d:
            print(f"{p.relative_to(a)}: {line}")
        bad += bool(d)
    elif p.read_bytes() != q.read_bytes():
        print(f"{p.relative_to(a)}: differs")
        bad += 1
print(f"{len(files)} files compared: " + ("all the same" if bad == 0 else f"{bad} differ"))
sys.exit(1 if bad or not files else 0)
EOF
    ;;
  *) usage ;;
esac
