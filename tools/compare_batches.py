#!/usr/bin/python3
"""Two or more batch folders side by side, as a markdown table.

  tools/compare_batches.py LABEL=DIR [LABEL=DIR ...]

reads each DIR/results.json and prints, per folder: trials, `cleared` (count,
rate and Wilson 95 % interval), the outcomes, protective shutdowns, falls, and
the manipulating leg's peak effort (mean and largest, over the trials in which
a leg moved; trials.csv's manipulating_leg_peak_effort).
"""
import json
import math
import os
import sys


def wilson(k, n, z=1.959963984540054):
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (max(0.0, c - h), min(1.0, c + h))


def peak(r):
    leg = r.get("leg")
    if not leg:
        return None
    legs = ("AL", "AR") if leg == "both" else (leg,)
    vals = [v for j, v in r.get("peak_abs_effort", {}).items() if j[:2] in legs]
    return max(vals) if vals else None


def main(args):
    if not args:
        print(__doc__, file=sys.stderr)
        return 2
    print("| behaviour | trials | cleared | rate [Wilson 95 %] | outcomes | shutdowns | falls "
          "| peak effort, mean / max |")
    print("|---|---|---|---|---|---|---|---|")
    for a in args:
        label, _, folder = a.partition("=")
        path = os.path.join(folder, "results.json")
        try:
            with open(path) as f:
                trials = json.load(f)["trials"]
        except (OSError, ValueError, KeyError) as e:
            print(f"compare_batches.py: {path}: {e}", file=sys.stderr)
            return 2
        n = len(trials)
        k = sum(1 for r in trials if r.get("outcome") == "cleared")
        lo, hi = wilson(k, n)
        outcomes = {}
        for r in trials:
            outcomes[r.get("outcome")] = outcomes.get(r.get("outcome"), 0) + 1
        shut = sum(1 for r in trials if r.get("shutdown"))
        fell = sum(1 for r in trials if r.get("robot_fell"))
        peaks = [p for p in (peak(r) for r in trials) if p is not None]
        mean = sum(peaks) / len(peaks) if peaks else float("nan")
        oc = ", ".join(f"{o} {c}" for o, c in sorted(outcomes.items()))
        print(f"| {label} | {n} | {k} | {k / n:.2f} [{lo:.2f}, {hi:.2f}] | {oc} | {shut} | {fell} "
              f"| {mean:.0f} / {max(peaks) if peaks else float('nan'):.0f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
