#!/usr/bin/python3
"""The walks of a batch, per scenario: outcomes, how far and how straight, speed, peak current,
cost of transport, and the trials' real-time factor.

Usage: tools/walk_report.py [--obstacles] RESULTS.json   (a `legipulate batch` of scenarios
                                                         that walk, e.g. scenarios/walk/)
Prints a Markdown table. With --obstacles, a table of each obstacle's own course instead (the
record's `obstacles`): in how many trials it was met and where (the torso's travel along the
line), how its first manipulation ended, and how it ended (passed, blocked, touched, not
reached). The speed is the torso's displacement over the walk's duration (ramps
and the last steps included); the cost of transport is the servos' positive mechanical work over
(the robot's weight x the distance); the real-time factor is simulated over wall time of the
whole trial (settle, look, manipulation, walk). Means over the scenario's trials, min..max beside
where they spread.
"""

import json
import sys


def spread(values, fmt):
    if not values:
        return "-"
    lo, hi, mean = min(values), max(values), sum(values) / len(values)
    text = fmt % mean
    if fmt % lo != fmt % hi:
        text += " (" + fmt % lo + ".." + fmt % hi + ")"
    return text


def count(values):
    seen = {}
    for v in values:
        seen[v] = seen.get(v, 0) + 1
    return " ".join("%s:%d" % kv for kv in sorted(seen.items())) or "-"


def obstacles_table(names, trials):
    print("| scenario | obstacle | met | met at m | first manipulation | final |")
    print("|---|---|---|---|---|---|")
    for name in names:
        ts = [t for t in trials if t.get("scenario") == name and t.get("obstacles")]
        if not ts:
            continue
        for i, first in enumerate(ts[0]["obstacles"]):
            os_ = [t["obstacles"][i] for t in ts]
            met = [o["met_at_m"] for o in os_ if o["met_at_m"] is not None]
            print("| %s | %s | %d/%d | %s | %s | %s |" % (
                name, first["name"], len(met), len(os_), spread(met, "%.2f"),
                count([o["first_attempt"]["end"] for o in os_ if o["first_attempt"]]),
                count([o["final"] for o in os_])))


def main(argv):
    args = argv[1:]
    per_obstacle = "--obstacles" in args
    args = [a for a in args if a != "--obstacles"]
    if len(args) != 1:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    path = args[0]
    try:
        with open(path) as f:
            results = json.load(f)
        trials = results["trials"]
    except (OSError, ValueError, KeyError, TypeError) as e:
        print("walk_report: %s: not a batch's results.json (%s)" % (path, e), file=sys.stderr)
        return 2
    names = [s["name"] for s in results.get("scenarios", [])]
    if per_obstacle:
        obstacles_table(names, trials)
        return 0
    print("| scenario | trials | outcomes | walked m | lateral mm | heading deg | tilt deg "
          "| peak mA | speed m/s | cost of transport | contacts | real time x |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name in names:
        ts = [t for t in trials if t.get("scenario") == name]
        ws = [t["walk"] for t in ts if isinstance(t.get("walk"), dict)]
        if not ws:
            continue
        outcomes = {}
        for t in ts:
            outcomes[t.get("outcome", "error")] = outcomes.get(t.get("outcome", "error"), 0) + 1
        complete = [w for w in ws if w["stopped_reason"] == "completed"]
        print("| %s | %d | %s | %s | %s | %s | %s | %s | %s | %s | %d | %s |" % (
            name, len(ts), " ".join("%s:%d" % kv for kv in sorted(outcomes.items())),
            spread([w["distance_m"] for w in ws], "%.3f"),
            spread([1000 * w["lateral_drift_m"] for w in ws], "%.0f"),
            spread([w["heading_drift_deg"] for w in ws], "%.1f"),
            spread([w["max_tilt_deg"] for w in ws], "%.1f"),
            spread([w["peak_abs_effort_max"] for w in ws], "%.0f"),
            spread([w["distance_m"] / w["duration_s"] for w in complete if w["duration_s"] > 0],
                   "%.3f"),
            spread([w["cost_of_transport"] for w in complete], "%.2f"),
            sum(1 for w in ws if w["obstacle_contact"]),
            spread([t["sim_time_s"] / t["wall_time_s"] for t in ts if t.get("wall_time_s")],
                   "%.1f")))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
