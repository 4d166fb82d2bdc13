#!/usr/bin/env bash
# The longest functions in src/ (lines from the signature to the closing brace), longest first,
# found by Universal Ctags (Debian package universal-ctags), and the source files in src/ longer
# than FILE_LIMIT lines. Exits 1 when a function is longer than LIMIT lines (default 80) or a
# file longer than FILE_LIMIT (default 500): the project's rule, which tests/ runs.
# Usage: tools/function_lengths.sh [COUNT [LIMIT [FILE_LIMIT]]]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
count=${1:-10}
limit=${2:-80}
file_limit=${3:-500}
# without ctags it cannot measure: exit 77, which the test reads as skipped
command -v ctags > /dev/null || { echo "function_lengths.sh: skipped: needs ctags (apt install universal-ctags)" >&2; exit 77; }
cd "$root"
ctags --languages=C++ --kinds-C++=f --fields=+ne --output-format=json -f - -R src 2> /dev/null | python3 -c '
import json, sys
count, limit = int(sys.argv[1]), int(sys.argv[2])
rows = []
for line in sys.stdin:
    d = json.loads(line)
    if d.get("_type") == "tag" and "end" in d:
        where = "%s:%d" % (d["path"], d["line"])
        rows.append((d["end"] - d["line"] + 1, where, d.get("scope", ""), d["name"]))
rows.sort(key=lambda r: -r[0])
for n, where, scope, name in rows[:count]:
    print("%5d  %-40s %s%s" % (n, where, scope + "::" if scope else "", name))
longest = rows[0][0] if rows else 0
print("%d functions; the longest %d lines (limit %d)" % (len(rows), longest, limit))
sys.exit(1 if longest > limit else 0)
' "$count" "$limit" || status=1
long_files=$(find src -name '*.cc' -o -name '*.h' | sort | xargs wc -l | awk -v n="$file_limit" '$2 != "total" && $1 > n')
if [[ -n $long_files ]]; then
  echo "files over $file_limit lines:"
  echo "$long_files"
  status=1
else
  echo "no file in src/ over $file_limit lines"
fi
exit ${status:-0}
